// Sessions (issue 6 item 7 test): the workbench renders a scene through its RenderService, writes
// the session sidecar, and the same code path as `focal render` (parsePreset -> PresetScene ->
// CpuRenderer -> toRgba8) gives the same image bit for bit; no path or name in the sidecar.
#include "app/core/session.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "app/cli/preset_scene.h"
#include "app/core/render_service.h"
#include "io/preset_io.h"
#include "io/volume_loader.h"
#include "renderer/cpu_renderer.h"
#include "tests/test_util.h"

namespace focal::app {
namespace {

AppState phantomState() {
    AppState state;
    LoadedVolume loaded;
    loaded.volume = io::loadVolume("phantom:48x40x16");
    loaded.name = "DOE_JANE_0042";  // a folder named after a patient must not leak
    loaded.path = "/data/patients/DOE_JANE_0042";
    installVolume(state, std::move(loaded));
    return state;
}

// The first full-quality frame of `r` from the workbench's render service.
RenderedFrame renderLikeTheWorkbench(const AppState& state, int w, int h, const vec3& bg) {
    RenderService service;
    RenderRequest r;
    r.volume = state.data.volume;
    r.scene = state.edit.scene;
    r.camera = state.orbit.pose().toCamera();
    r.width = w;
    r.height = h;
    r.background = bg;
    const std::uint64_t serial = service.request(std::move(r));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        if (std::optional<RenderedFrame> f = service.takeFrame()) {
            if (f->serial == serial && f->downscale == 1) {
                return *f;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ADD_FAILURE() << "no full-quality frame within 60 s: " << service.lastError();
    return {};
}

// `focal render`'s path on a preset text: parse, PresetScene, CpuRenderer, PNG bytes.
std::vector<std::uint8_t> renderLikeFocalRender(const std::string& json, const VolumePtr& volume) {
    const io::PresetLoad loaded = io::parsePreset(json, "sidecar.json");
    EXPECT_TRUE(loaded.warnings.empty()) << loaded.warnings.front();
    const io::Preset& p = loaded.preset;
    const cli::PresetScene scene(p, volume, nullptr, p.image.width, p.image.height);
    CpuRenderer renderer;
    Image image(p.image.width, p.image.height);
    FrameStats stats;
    RenderSettings s = p.settings;
    renderer.render(scene.inputs(), s, image, stats);
    return image.toRgba8(p.image.background);
}

void expectSameBytes(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
    ASSERT_EQ(a.size(), b.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        differing += a[i] != b[i] ? 1 : 0;
    }
    EXPECT_EQ(differing, 0u) << "of " << a.size() << " bytes";
}

TEST(Session, SidecarReproducesTheWorkbenchImageBitForBit) {
    AppState state = phantomState();
    RenderScene& scene = state.edit.scene;
    scene.settings.context.mode = ContextMode::Boundary;  // needs gradient + mask: features used
    scene.settings.context.shading = true;
    scene.features.gradientOperator = GradientOperator::Sobel;
    scene.features.sigmaMm = 0.8;
    scene.features.tau = 5.0;
    scene.contextTf = tfPresetSoftTissue();
    scene.focalTf = tfPresetBone();
    Pose pose = scene.focal.pose();
    pose.centreMm += dvec3(3.3, -2.1, 1.7);
    pose.sizeMm = dvec3(21.7, 14.3, 9.1);
    pose.rotation = rotationFromEulerDeg(dvec3(17.0, -33.0, 71.0));
    scene.focal = FocalShape(pose, Ellipsoid{});
    state.orbit.orbit(37.0, -21.0);  // an arbitrary yaw and pitch
    state.orbit.zoom(1.3);
    const int w = 97;
    const int h = 71;
    const vec3 bg(0.03f, 0.03f, 0.05f);
    const RenderedFrame gui = renderLikeTheWorkbench(state, w, h, bg);
    ASSERT_EQ(gui.width, w);
    std::size_t lit = 0;  // the comparison means something only if the picture is not empty
    for (std::size_t i = 0; i + 3 < gui.rgba.size(); i += 4) {
        lit += gui.rgba[i] > 40 || gui.rgba[i + 1] > 40 ? 1 : 0;
    }
    EXPECT_GT(lit, std::size_t(w * h / 20));

    test::TempDir dir;
    const std::filesystem::path png = dir / "shot.png";
    io::savePreset(sidecarPath(png), sessionPreset(state, w, h, bg));
    std::ifstream in(sidecarPath(png));
    const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    expectSameBytes(renderLikeFocalRender(json, state.data.volume), gui.rgba);

    // The facts: program, hash; no path or name (issue 6 item 8).
    EXPECT_NE(json.find(programVersion()), std::string::npos);
    EXPECT_NE(json.find(io::hashToHex(state.data.volume->contentHash())), std::string::npos);
    EXPECT_EQ(json.find("DOE"), std::string::npos);
    EXPECT_EQ(json.find("JANE"), std::string::npos);
    EXPECT_EQ(json.find("patients"), std::string::npos);
}

TEST(Session, SidecarOfAWedgeInOrthographicDmipAlsoMatches) {
    AppState state = phantomState();
    RenderScene& scene = state.edit.scene;
    scene.settings.context.mode = ContextMode::Dmip;
    scene.features.tauMode = TauMode::Percentile;
    scene.features.tau = 40.0;
    Pose pose = scene.focal.pose();
    pose.rotation = rotationFromEulerDeg(dvec3(0.0, 45.0, 10.0));
    scene.focal = FocalShape(pose, Wedge{100.0, WedgeProfile::Sector});
    state.orbit.pose().orthographic = true;
    state.orbit.orbit(-80.0, 30.0);
    const vec3 bg(0.0f);
    const RenderedFrame gui = renderLikeTheWorkbench(state, 64, 64, bg);
    const std::string json = io::presetToJson(sessionPreset(state, 64, 64, bg));
    expectSameBytes(renderLikeFocalRender(json, state.data.volume), gui.rgba);
}

TEST(Session, ApplyPresetRestoresSceneAndCamera) {
    AppState a = phantomState();
    a.edit.scene.settings.context.mode = ContextMode::Iso;
    a.edit.scene.features.sigmaMm = 1.25;
    a.orbit.orbit(50.0, 20.0);
    const io::Preset p = sessionPreset(a, 100, 80, vec3(0.0f));
    AppState b = phantomState();
    const auto warnings = applyPreset(b, p, 100.0 / 80.0);
    EXPECT_TRUE(warnings.empty());
    EXPECT_EQ(b.edit.scene.settings.context.mode, ContextMode::Iso);
    EXPECT_EQ(b.edit.scene.features.sigmaMm, 1.25);
    EXPECT_NEAR(b.orbit.pose().yawRad, a.orbit.pose().yawRad, 1e-9);
    EXPECT_NEAR(b.orbit.pose().pitchRad, a.orbit.pose().pitchRad, 1e-9);
    EXPECT_NEAR(b.orbit.pose().distanceMm, a.orbit.pose().distanceMm, 1e-9);
}

TEST(Session, ApplyPresetWarnsAboutAnotherVolume) {
    AppState a = phantomState();
    io::Preset p = sessionPreset(a, 10, 10, vec3(0.0f));
    p.session->volumeHash ^= 1u;
    const auto warnings = applyPreset(a, p, 1.0);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("session.volume_hash"), std::string::npos);
}

TEST(Session, TurntableCoversOneTurnAndSidecarNames) {
    EXPECT_DOUBLE_EQ(turntableYawRad(0.5, 0, 36), 0.5);
    EXPECT_NEAR(turntableYawRad(0.5, 18, 36), 0.5 + 3.141592653589793, 1e-12);
    EXPECT_EQ(sidecarPath("/x/shot.png"), std::filesystem::path("/x/shot.session.json"));
}

TEST(Session, ListPresetFilesSortsJsonOnly) {
    test::TempDir dir;
    for (const char* n : {"b.json", "a.json", "c.txt"}) {
        std::ofstream(dir / n) << "{}";
    }
    const auto files = listPresetFiles(dir.path());
    ASSERT_EQ(files.size(), 2u);
    EXPECT_EQ(files[0].filename(), "a.json");
    EXPECT_EQ(files[1].filename(), "b.json");
    EXPECT_TRUE(listPresetFiles(dir / "missing").empty());
}

}  // namespace
}  // namespace focal::app
