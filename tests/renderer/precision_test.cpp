// Float against double (METHOD §4): the interactive float path and the double path
// (CpuRenderer::traceRay with doublePrecision: the exact TF, no skipping) at the same h with jitter
// off must agree to max |error| <= 0.5/255 per channel on every context mode and every paper-figure
// preset. Discrete decisions are made alike on both paths (docs/RENDERING.md "Float against
// double"): float samples sit at the double path's positions rounded once (RayKernel::at), so the
// nearest mask voxel is the same; iso re-decides f >= v in double near v (modes/iso.cpp); LUT cells
// holding a TF breakpoint are evaluated exactly. What remains is the continuous float rounding.
// Before those fixes: boundary 2.9/255, liver-iso settings 255/255, paper-fig2 4.0/255 here.
// With FOCAL_PRECISION_DATA (target precision_data_tests, label data) the same check runs on the
// liver CT presets and the paper-figure presets over ../shared/data, skipped loudly without it.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "app/core/preset_scene.h"
#include "io/preset_io.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/eval/image_metrics.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/render_scene.h"
#include "tests/test_util.h"
#if FOCAL_PRECISION_DATA
#include "io/volume_loader.h"
#endif

namespace focal {
namespace {

constexpr double kMaxError = 0.5 / 255.0;

struct Comparison {
    double maxAbs = 0.0;
    double rmse = 0.0;
    int worstX = -1, worstY = -1;
    vec4 worstFloat{0.0f}, worstDouble{0.0f};
};

// The bench's precision rows (app/cli/bench_command.cpp): the float frame by render(), the double
// one pixel by pixel through traceRay(doublePrecision), both with jitter off at the same h.
// The focal outline is a 2-D overlay that only render() draws (traceRay has no image), so it is
// off for both.
Comparison floatVsDouble(const RenderInputs& in, RenderSettings s, int w, int h) {
    s.sampling.jitter = false;
    s.focal.outlineWidthPx = 0.0f;
    Image fimg(w, h), dimg(w, h);
    FrameStats st;
    CpuRenderer r;
    r.render(in, s, fimg, st);
    const CameraFrame cf = cameraFrame(*in.camera, w, h);
    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const auto res = r.traceRay(in, s, cf.rayD(x, y), 0.0, true);
            dimg.at(x, y) =
                vec4(static_cast<float>(res.colour.r), static_cast<float>(res.colour.g),
                     static_cast<float>(res.colour.b), static_cast<float>(res.colour.a));
        }
    });
    Comparison c;
    const ImageMetrics m = compareImages(fimg, dimg);
    c.maxAbs = m.maxAbs;
    c.rmse = m.rmse;
    double worst = -1.0;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            for (int ch = 0; ch < 4; ++ch) {
                const double d = std::fabs(static_cast<double>(fimg.at(x, y)[ch]) -
                                           static_cast<double>(dimg.at(x, y)[ch]));
                if (d > worst) {
                    worst = d;
                    c.worstX = x;
                    c.worstY = y;
                    c.worstFloat = fimg.at(x, y);
                    c.worstDouble = dimg.at(x, y);
                }
            }
        }
    }
    return c;
}

std::string describe(const std::string& name, const Comparison& c) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%s: float vs double max %.4f/255, rmse %.5f/255, worst pixel (%d, %d) float "
                  "(%.4f %.4f %.4f %.4f) double (%.4f %.4f %.4f %.4f)",
                  name.c_str(), c.maxAbs * 255.0, c.rmse * 255.0, c.worstX, c.worstY,
                  c.worstFloat.x, c.worstFloat.y, c.worstFloat.z, c.worstFloat.w, c.worstDouble.x,
                  c.worstDouble.y, c.worstDouble.z, c.worstDouble.w);
    return buf;
}

// A preset on a volume, as `focal render VOLUME --preset P --size WxH` renders it.
Comparison presetFloatVsDouble(const std::string& name, const VolumePtr& volume,
                               const Volume* labels, int size) {
    const io::PresetLoad load =
        io::loadPreset(std::string(FOCAL_SOURCE_DIR) + "/presets/" + name + ".json");
    const app::PresetScene scene(load.preset, volume, labels, size, size);
    const Comparison c = floatVsDouble(scene.inputs(), load.preset.settings, size, size);
    std::printf("%s\n", describe(name, c).c_str());
    return c;
}

const std::vector<std::string>& paperFigures() {
    static const std::vector<std::string> names = {"paper-fig2", "paper-fig4", "paper-fig5",
                                                   "paper-fig6", "paper-fig7"};
    return names;
}

#if !FOCAL_PRECISION_DATA

// The phantom of the golden and paper-figure tests (128 x 128 x 40, 179.2 x 179.2 x 150 mm).
const synthetic::Phantom& phantom() {
    static const synthetic::Phantom ph =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(128, 128, 40)));
    return ph;
}

// Every context mode on the phantom, anchor camera, 128 x 128, with and without a focal sphere.
TEST(Precision, FloatMatchesDoubleInEveryContextModeOnThePhantom) {
    test::Scene sc;
    sc.volume = phantom().ct;
    sc.labels = phantom().labels;
    sc.contextTf = tfPresetSoftTissue();
    sc.focalTf = tfPresetContrastVessels();
    sc.prepare(RenderSettings{}, true);
    sc.camera = anchorCamera(sc.volume->centreWorld(), sc.volume->boundingRadiusMm());
    const TfLut contextLut(sc.contextTf);
    const TfLut focalLut(sc.focalTf);
    const FocalShape sphere(
        Pose{sc.volume->centreWorld() + dvec3(-25.0, 0.0, 10.0), {1, 0, 0, 0}, dvec3(50.0)},
        Sphere{});
    for (const bool focal : {false, true}) {
        for (ContextMode mode :
             {ContextMode::Boundary, ContextMode::Dmip, ContextMode::Iso, ContextMode::Dvr}) {
            RenderSettings s;
            s.context.mode = mode;
            s.context.iso.valueHu = 150.0f;
            s.context.iso.opacity = focal ? 0.6f : 1.0f;
            s.focal.mode = FocalMode::Iso;
            s.focal.iso.valueHu = 200.0f;
            s.focal.enabled = focal;
            RenderInputs in = sc.inputs();
            in.contextLut = &contextLut;
            in.focalLut = &focalLut;
            in.focalShape = focal ? &sphere : nullptr;
            const std::string name =
                std::string(toString(mode)) + (focal ? " + focal iso" : " (no focal)");
            const Comparison c = floatVsDouble(in, s, 128, 128);
            std::printf("%s\n", describe(name, c).c_str());
            EXPECT_LE(c.maxAbs, kMaxError) << describe(name, c);
        }
    }
}

// Each paper-figure preset on the phantom at 128 x 128 (as paper_figure_tests renders them).
TEST(Precision, FloatMatchesDoubleForEveryPaperFigurePresetOnThePhantom) {
    for (const std::string& name : paperFigures()) {
        const Comparison c = presetFloatVsDouble(name, phantom().ct, phantom().labels.get(), 128);
        EXPECT_LE(c.maxAbs, kMaxError) << describe(name, c);
    }
}

// The liver presets' settings on the phantom (iso at 180 HU, boundary with the silhouette).
TEST(Precision, FloatMatchesDoubleForTheLiverPresetsOnThePhantom) {
    for (const char* name : {"liver-boundary", "liver-iso", "liver-dmip", "liver-dvr"}) {
        const Comparison c = presetFloatVsDouble(name, phantom().ct, phantom().labels.get(), 128);
        EXPECT_LE(c.maxAbs, kMaxError) << describe(name, c);
    }
}

#else  // FOCAL_PRECISION_DATA

#ifndef FOCAL_PRECISION_DEFAULT_SIZE
#define FOCAL_PRECISION_DEFAULT_SIZE 256  // the sanitizer build's is 128 (tests/CMakeLists.txt)
#endif

// The liver CT (3D-IRCADb 1.17) with the liver presets and the paper-figure presets.
// FOCAL_PRECISION_SIZE sets the image size (default FOCAL_PRECISION_DEFAULT_SIZE).
TEST(PrecisionData, FloatMatchesDoubleOnTheLiverCt) {
    FOCAL_REQUIRE_DATA(data);
    const VolumePtr volume = io::loadVolume((data / "liver_ct_3dircadb1_17").string());
    const char* sizeEnv = std::getenv("FOCAL_PRECISION_SIZE");
    const int size =
        sizeEnv != nullptr ? std::max(16, std::atoi(sizeEnv)) : FOCAL_PRECISION_DEFAULT_SIZE;
    std::vector<std::string> names = {"liver-boundary", "liver-iso", "liver-dmip", "liver-dvr"};
    names.insert(names.end(), paperFigures().begin(), paperFigures().end());
    if (const char* only = std::getenv("FOCAL_PRECISION_ONLY")) {
        names = {only};
    }
    for (const std::string& name : names) {
        const Comparison c = presetFloatVsDouble(name, volume, nullptr, size);
        EXPECT_LE(c.maxAbs, kMaxError) << describe(name, c);
    }
}

#endif

}  // namespace
}  // namespace focal
