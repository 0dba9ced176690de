// The GL self-test: its scene (phantom 32 x 32 x 16, CPU-built features, boundary context with the
// silhouette term, focal dvr sphere of 0.3 x the bounding radius, step 1 mm, jitter on) and the
// frame comparison. METHOD §8 "Backends" (the parity tolerances); the scene is our choice.
#include "app/core/gl_self_test.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "renderer/core/camera.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/focal/focal_shape.h"
#include "renderer/synthetic/phantom.h"

namespace focal::app {

FrameDifference frameDifference(const Image& reference, const Image& candidate) {
    FrameDifference d;
    if (reference.width() != candidate.width() || reference.height() != candidate.height()) {
        d.maxAbs255 = 1e9;
        d.worstX = 0;
        d.worstY = 0;
        return d;
    }
    double sum = 0.0;
    for (int y = 0; y < reference.height(); ++y) {
        for (int x = 0; x < reference.width(); ++x) {
            const vec4 a = reference.at(x, y);
            const vec4 b = candidate.at(x, y);
            if (!(a.w > 1.0f / 255.0f) && !(b.w > 1.0f / 255.0f)) {
                continue;
            }
            ++d.coveredPixels;
            for (int c = 0; c < 4; ++c) {
                double diff =
                    std::fabs(static_cast<double>(a[c]) - static_cast<double>(b[c])) * 255.0;
                if (!std::isfinite(diff)) {
                    diff = 1e9;
                }
                sum += diff;
                if (diff > d.maxAbs255 || d.worstX < 0) {
                    d.maxAbs255 = std::max(d.maxAbs255, diff);
                    d.worstX = x;
                    d.worstY = y;
                }
            }
        }
    }
    d.meanAbs255 = d.coveredPixels > 0 ? sum / (4.0 * d.coveredPixels) : 0.0;
    return d;
}

bool withinSelfTestTolerance(const FrameDifference& d) {
    return d.maxAbs255 <= kSelfTestMaxAbs255 && d.meanAbs255 <= kSelfTestMeanAbs255;
}

std::string selfTestFailure(const FrameDifference& d) {
    char line[160];
    if (d.maxAbs255 > kSelfTestMaxAbs255) {
        std::snprintf(line, sizeof line,
                      "GL self-test failed: max difference %.1f/255 at pixel (%d,%d)", d.maxAbs255,
                      d.worstX, d.worstY);
    } else {
        std::snprintf(line, sizeof line,
                      "GL self-test failed: mean difference %.2f/255 over %d pixels", d.meanAbs255,
                      d.coveredPixels);
    }
    return line;
}

std::optional<std::string> runSelfTest(Renderer& candidate) {
    const VolumePtr volume =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(32, 32, 16))).ct;
    RenderSettings settings;
    settings.context.mode = ContextMode::Boundary;
    settings.context.boundary.ks = 1.0f;
    settings.sampling.stepAuto = false;
    settings.sampling.stepMm = 1.0f;
    settings.focal.enabled = true;
    settings.focal.mode = FocalMode::Dvr;
    const FeatureSettings featureSettings;
    const FeatureVolumesPtr features =
        FeatureVolumes::build(volume, featureSettings, requiredFeatures(settings));
    const BrickGrid bricks = BrickGrid::build(*volume, features.get(), settings.skip.brickSize);
    const Camera camera = anchorCamera(volume->centreWorld(), volume->boundingRadiusMm());
    const TransferFunction contextTf = tfPresetSoftTissue();
    const TransferFunction focalTf = tfPresetContrastVessels();
    const FocalShape shape(
        Pose{volume->centreWorld(), {1, 0, 0, 0}, dvec3(0.3 * volume->boundingRadiusMm())},
        Sphere{});
    RenderInputs in;
    in.volume = volume.get();
    in.camera = &camera;
    in.features = features.get();
    in.bricks = &bricks;
    in.contextTf = &contextTf;
    in.focalTf = &focalTf;
    in.focalShape = &shape;

    Image reference(kSelfTestSizePx, kSelfTestSizePx);
    Image drawn(kSelfTestSizePx, kSelfTestSizePx);
    FrameStats stats;
    CpuRenderer().render(in, settings, PixelRegion::whole(), reference, stats);
    candidate.render(in, settings, PixelRegion::whole(), drawn, stats);
    if (const char* fail = std::getenv("FOCAL_GL_FAIL");
        fail != nullptr && std::strcmp(fail, "selftest") == 0) {
        // The test hook: a wrong pixel, as a miscompiled shader would draw it.
        for (int y = 0; y < drawn.height(); ++y) {
            for (int x = 0; x < drawn.width(); ++x) {
                vec4& p = drawn.at(x, y);
                if (p.w > 1.0f / 255.0f) {
                    p.x += p.x > 0.5f ? -8.0f / 255.0f : 8.0f / 255.0f;
                    y = drawn.height();
                    break;
                }
            }
        }
    }
    const FrameDifference d = frameDifference(reference, drawn);
    if (d.coveredPixels == 0) {
        return std::string("GL self-test failed: the scene covers no pixel");
    }
    if (!withinSelfTestTolerance(d)) {
        return selfTestFailure(d);
    }
    return std::nullopt;
}

}  // namespace focal::app
