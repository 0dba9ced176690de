// Rulers: a length placed on a slice view between two voxel centres equals their world distance
// (anisotropic spacing, flipped direction), the two-click placement, and session.measurements in
// the sidecar JSON (round trip, older files without it, bad entries). METHOD §0.
#include "app/core/measurement.h"

#include <gtest/gtest.h>

#include <string>

#include "app/core/app_state.h"
#include "app/core/script.h"
#include "app/core/session.h"
#include "app/core/slice_view_math.h"
#include "io/io_error.h"
#include "io/preset_io.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/renderer.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "renderer/synthetic/phantom.h"

namespace focal::app {
namespace {

// The phantom's voxels on a grid with anisotropic spacing, an origin and a direction matrix that
// flips the first two index axes.
VolumePtr flippedAnisotropicPhantom() {
    synthetic::PhantomOptions options;
    options.dims = ivec3(32, 28, 10);
    options.spacingMm = dvec3(0.7, 0.9, 2.5);
    const auto phantom = synthetic::makeAbdominalPhantom(options);
    VolumeGeometry g = phantom.ct->geometry();
    g.direction = dmat3(dvec3(-1, 0, 0), dvec3(0, -1, 0), dvec3(0, 0, 1));
    g.originMm = dvec3(12.5, -40.25, 101.0);
    return Volume::fromInt16(g, phantom.ct->int16Voxels());
}

// The world distance written out from the geometry, not through Volume: |D diag(s) (b - a)|.
double expectedDistanceMm(const VolumeGeometry& g, const ivec3& a, const ivec3& b) {
    const dvec3 d = dvec3(b - a) * g.spacingMm;
    return glm::length(g.direction * d);
}

TEST(Measurement, SliceViewLengthBetweenVoxelCentresIsTheWorldDistance) {
    const VolumePtr volume = flippedAnisotropicPhantom();
    const VolumeGeometry& g = volume->geometry();
    const ScreenRect panel{10.0, 20.0, 320.0, 240.0};
    for (SliceView view : kSliceViews) {
        const SliceAxes axes = sliceAxes(g, view);
        const SliceLayout layout = fitSlice(axes, panel, 1.3, dvec2(7.0, -4.0));
        const int slice = axes.sliceCount / 2;
        // Two voxels on this slice, far apart in both image directions.
        ivec3 a(3, 4, 2);
        ivec3 b(27, 21, 8);
        a[axes.sliceAxis] = slice;
        b[axes.sliceAxis] = slice;
        RulerPlacement placing;
        std::vector<Measurement> list;
        for (const ivec3& v : {a, b}) {
            const dvec2 click = screenFromWorld(*volume, axes, layout, voxelCentreMm(*volume, v));
            placeRulerPoint(placing, list, worldFromScreen(*volume, axes, layout, slice, click));
        }
        ASSERT_EQ(list.size(), 1u) << toString(view);
        EXPECT_NEAR(lengthMm(list[0]), expectedDistanceMm(g, a, b), 1e-6) << toString(view);
        // The spacing matters: the same index step along another axis has another length.
        EXPECT_GT(std::abs(lengthMm(list[0]) - glm::length(dvec3(b - a))), 1.0) << toString(view);
    }
}

TEST(Measurement, TheSecondClickAddsANamedRulerAndStartsOver) {
    RulerPlacement placing;
    std::vector<Measurement> list;
    EXPECT_FALSE(placeRulerPoint(placing, list, dvec3(1, 2, 3)));
    EXPECT_TRUE(list.empty());
    EXPECT_EQ(placeRulerPoint(placing, list, dvec3(4, 6, 3)), std::optional<std::size_t>(0));
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0].name, "ruler 1");
    EXPECT_EQ(list[0].aMm, dvec3(1, 2, 3));
    EXPECT_DOUBLE_EQ(lengthMm(list[0]), 5.0);
    EXPECT_FALSE(placing.firstMm);
    placeRulerPoint(placing, list, dvec3(0.0));
    placeRulerPoint(placing, list, dvec3(1.0));
    ASSERT_EQ(list.size(), 2u);
    EXPECT_EQ(list[1].name, "ruler 2");
    list.erase(list.begin());  // deleting ruler 1 frees its name
    EXPECT_EQ(nextMeasurementName(list), "ruler 1");
}

TEST(Measurement, LengthLabelHasOneDecimalBelow100Mm) {
    EXPECT_EQ(lengthLabel(12.345), "12.3 mm");
    EXPECT_EQ(lengthLabel(123.45), "123 mm");
}

AppState phantomState() {
    AppState state;
    LoadedVolume loaded;
    loaded.volume =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(24, 20, 8))).ct;
    loaded.name = "phantom";
    loaded.path = "phantom:24x20x8";
    installVolume(state, std::move(loaded));
    return state;
}

TEST(Measurement, SessionsKeepTheRulersExactly) {
    AppState a = phantomState();
    a.measurements.push_back({"liver", dvec3(-10.125, 3.0, 7.5), dvec3(0.1, 1.0 / 3.0, -2.0)});
    a.measurements.push_back({"ruler 2", dvec3(1.0), dvec3(2.0)});
    const std::string json = io::presetToJson(sessionPreset(a, 64, 64, vec3(0.0f)));
    EXPECT_NE(json.find("\"measurements\""), std::string::npos);
    EXPECT_NE(json.find("\"length_mm\""), std::string::npos);
    const io::PresetLoad loaded = io::parsePreset(json, "s.session.json");
    EXPECT_TRUE(loaded.warnings.empty());
    AppState b = phantomState();
    applyPreset(b, loaded.preset, 1.0);
    EXPECT_EQ(b.measurements, a.measurements);
}

TEST(Measurement, ASessionWithoutMeasurementsLoadsWithNone) {
    AppState a = phantomState();
    io::Preset p = sessionPreset(a, 32, 32, vec3(0.0f));
    const std::string json = io::presetToJson(p);
    EXPECT_EQ(json.find("measurements"), std::string::npos);  // none: nothing written
    AppState b = phantomState();
    b.measurements.push_back({"old", dvec3(0.0), dvec3(1.0)});
    applyPreset(b, io::parsePreset(json, "old.session.json").preset, 1.0);
    EXPECT_TRUE(b.measurements.empty());
}

TEST(Measurement, APresetWithoutASessionKeepsTheRulers) {
    AppState a = phantomState();
    a.measurements.push_back({"kept", dvec3(0.0), dvec3(1.0)});
    io::Preset plain;  // no session block: a preset, not a sidecar
    applyPreset(a, plain, 1.0);
    ASSERT_EQ(a.measurements.size(), 1u);
    EXPECT_EQ(a.measurements[0].name, "kept");
}

TEST(Measurement, ABadEntryNamesItsField) {
    AppState a = phantomState();
    a.measurements.push_back({"m", dvec3(0.0), dvec3(1.0)});
    std::string json = io::presetToJson(sessionPreset(a, 32, 32, vec3(0.0f)));
    const std::string key = "\"b_mm\"";
    const auto at = json.find(key);
    ASSERT_NE(at, std::string::npos);
    json.replace(at, key.size(), "\"c_mm\"");
    try {
        io::parsePreset(json, "bad.session.json");
        FAIL() << "a measurement without b_mm must not load";
    } catch (const io::IoError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.session.json"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("session.measurements[0].b_mm"), std::string::npos)
            << e.what();
    }
}

TEST(Measurement, ScriptRulerPointTakesAViewAndImageFractions) {
    const auto steps = parseScript("ruler-point coronal 0.25 0.75\n", "r.focal");
    ASSERT_EQ(steps.size(), 1u);
    EXPECT_EQ(steps[0].op, ScriptOp::RulerPoint);
    EXPECT_EQ(steps[0].view, SliceView::Coronal);
    EXPECT_DOUBLE_EQ(steps[0].a, 0.25);
    EXPECT_DOUBLE_EQ(steps[0].b, 0.75);
    EXPECT_THROW(parseScript("ruler-point axial 1.5 0.5\n", "r.focal"), ScriptError);
    EXPECT_THROW(parseScript("ruler-point axial 0.5\n", "r.focal"), ScriptError);
}

// The 3D view's pick is the renderer's own first hit: the depth render() writes for that pixel.
TEST(Measurement, FirstHitIsTheRenderersDepthAtThatPixel) {
    const VolumePtr volume =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(32, 32, 12))).ct;
    RenderScene scene;  // the workbench's defaults: boundary context (it reads the mask)
    scene.settings.sampling.jitter = false;
    scene.focal = FocalShape(Pose{volume->centreWorld(), {1, 0, 0, 0}, dvec3(40.0)}, Sphere{});
    RenderSettings settings = scene.settings;
    settings.validate();
    const FeatureVolumesPtr features =
        FeatureVolumes::build(volume, scene.features, requiredFeatures(settings));
    Camera camera;
    camera.targetMm = volume->centreWorld();
    camera.eyeMm = camera.targetMm + dvec3(60.0, -450.0, 80.0);
    camera.up = dvec3(0, 0, 1);
    const int size = 24;
    RenderInputs in;
    in.volume = volume.get();
    in.camera = &camera;
    in.features = features.get();
    in.contextTf = &scene.contextTf;
    in.focalTf = &scene.focalTf;
    in.focalShape = &scene.focal;
    Image image(size, size, true);
    FrameStats stats;
    CpuRenderer().render(in, settings, image, stats);
    int hits = 0;
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const auto hit = firstHitMm(*volume, nullptr, scene, features.get(), camera, x + 0.5,
                                        y + 0.5, size, size);
            const float depth = image.depthAt(x, y);
            ASSERT_EQ(hit.has_value(), std::isfinite(depth)) << x << "," << y;
            if (hit) {
                const DRay ray = camera.generateRay(double(x), double(y), size, size);
                EXPECT_NEAR(glm::distance(*hit, ray.origin + double(depth) * ray.direction), 0.0,
                            1e-3)
                    << x << "," << y;
                ++hits;
            }
        }
    }
    EXPECT_GT(hits, 20);  // the focal sphere and the body in the middle of the view
    EXPECT_NE(probeText(*volume, volume->centreWorld()).find(" HU"), std::string::npos);
    EXPECT_EQ(probeText(*volume, volume->centreWorld() + dvec3(1e4)), "");
}

}  // namespace
}  // namespace focal::app
