// Test scenes for the ray caster tests: a volume with its features, bricks, TFs and camera held
// together so that RenderInputs can point into them. METHOD §8 (the scenes its tests name).
// Small by design (<= 64^3 voxels, <= 128^2 pixels) so the suite stays fast under ASan.
#pragma once

#include <cstring>
#include <memory>

#include "renderer/classify/transfer_function.h"
#include "renderer/core/camera.h"
#include "renderer/core/image.h"
#include "renderer/core/render_settings.h"
#include "renderer/core/volume.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/render_inputs.h"
#include "renderer/synthetic/phantom.h"

namespace focal::test {

struct Scene {
    VolumePtr volume;
    VolumePtr labels;
    FeatureVolumesPtr features;
    BrickGrid bricks;
    TransferFunction contextTf;
    TransferFunction focalTf;
    Camera camera;

    // Builds features (as the settings need, plus the mask and gradient when `all`) and bricks.
    void prepare(const RenderSettings& s, bool all = false) {
        FeatureRequest r = requiredFeatures(s);
        if (all) {
            r.mask = true;
            r.gradient = true;
        }
        features = FeatureVolumes::build(volume, FeatureSettings{}, r);
        bricks = BrickGrid::build(*volume, features.get(), s.skip.brickSize);
    }
    RenderInputs inputs() const {
        RenderInputs in;
        in.volume = volume.get();
        in.camera = &camera;
        in.features = features.get();
        in.bricks = bricks.empty() ? nullptr : &bricks;
        in.contextTf = &contextTf;
        in.focalTf = &focalTf;
        in.labels = labels.get();
        return in;
    }
    Image render(const RenderSettings& s, int w, int h, FrameStats* statsOut = nullptr,
                 const CpuRendererOptions& options = {}) const {
        Image img(w, h);
        FrameStats st;
        CpuRenderer r(options);
        r.render(inputs(), s, img, st);
        if (statsOut != nullptr) {
            *statsOut = st;
        }
        return img;
    }
};

// The abdominal phantom with its labels, the soft-tissue context and vessel focal TFs, every
// feature part, bricks and the anchor camera: the scene most renderer tests start from.
inline Scene makePhantomScene(ivec3 dims) {
    Scene sc;
    const auto ph = synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(dims));
    sc.volume = ph.ct;
    sc.labels = ph.labels;
    sc.contextTf = tfPresetSoftTissue();
    sc.focalTf = tfPresetContrastVessels();
    sc.prepare(RenderSettings{}, true);
    sc.camera = anchorCamera(sc.volume->centreWorld(), sc.volume->boundingRadiusMm());
    return sc;
}

// A TF with the same colour and per-h_ref opacity at every value.
inline TransferFunction constantTf(vec3 colour, float alpha, float hRefMm = 1.0f) {
    TransferFunction tf;
    tf.points = {TfPoint{-1e6f, colour, alpha}, TfPoint{1e6f, colour, alpha}};
    tf.hRefMm = hRefMm;
    return tf;
}

// 0 below lo, ramping linearly to alpha at hi, alpha above; one colour.
inline TransferFunction rampTf(float lo, float hi, vec3 colour, float alpha) {
    TransferFunction tf;
    tf.points = {TfPoint{lo, colour, 0.0f}, TfPoint{hi, colour, alpha}};
    return tf;
}

// Orthographic camera looking along `dir` at the origin, covering `heightMm`.
inline Camera orthoCamera(dvec3 dir, double heightMm, dvec3 up = dvec3(0, 0, 1)) {
    Camera c;
    c.projection = Projection::Orthographic;
    c.targetMm = dvec3(0.0);
    c.eyeMm = -200.0 * glm::normalize(dir);
    c.up = up;
    c.orthoHeightMm = heightMm;
    return c;
}

inline bool bitIdentical(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height()) {
        return false;
    }
    for (std::size_t i = 0; i < a.pixels().size(); ++i) {
        for (int c = 0; c < 4; ++c) {
            const float x = a.pixels()[i][c];
            const float y = b.pixels()[i][c];
            if (std::memcmp(&x, &y, sizeof x) != 0) {
                return false;
            }
        }
    }
    return true;
}

// Every pixel finite and 0 <= r, g, b <= alpha <= 1 (METHOD §4 invariant, premultiplied).
inline ::testing::AssertionResult invariantHolds(const Image& img) {
    for (int y = 0; y < img.height(); ++y) {
        for (int x = 0; x < img.width(); ++x) {
            const vec4 p = img.at(x, y);
            for (int c = 0; c < 4; ++c) {
                if (!std::isfinite(p[c])) {
                    return ::testing::AssertionFailure() << "non-finite at " << x << "," << y;
                }
            }
            if (!(p.w >= 0.0f && p.w <= 1.0f) || !(p.x >= 0.0f && p.x <= p.w) ||
                !(p.y >= 0.0f && p.y <= p.w) || !(p.z >= 0.0f && p.z <= p.w)) {
                return ::testing::AssertionFailure()
                       << "invariant broken at " << x << "," << y << ": " << p.x << " " << p.y
                       << " " << p.z << " " << p.w;
            }
        }
    }
    return ::testing::AssertionSuccess();
}

inline double imageAlphaSum(const Image& img) {
    double s = 0.0;
    for (const vec4& p : img.pixels()) {
        s += p.w;
    }
    return s;
}

}  // namespace focal::test
