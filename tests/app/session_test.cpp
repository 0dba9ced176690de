// Sessions (docs/GUI.md): the workbench's RenderService image equals `focal render`'s and
// `focal compare`'s bit for bit, label objects included (session.label_volume); no volume path;
// other volume / label file: warnings, missing: error; loading a session loads its labels.
#include "app/core/session.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "app/cli/cli_common.h"
#include "app/cli/commands.h"
#include "app/core/load_task.h"
#include "app/core/preset_scene.h"
#include "app/core/render_service.h"
#include "app/core/tf_edit.h"
#include "io/image_io.h"
#include "io/preset_io.h"
#include "io/volume_loader.h"
#include "renderer/cpu/cpu_renderer.h"
#include "tests/app/full_frame.h"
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
    r.labels = state.data.labels.volume;
    r.scene = state.edit.scene;
    r.camera = state.orbit.pose().toCamera();
    r.width = w;
    r.height = h;
    r.background = bg;
    return test::waitForFullFrame(service, std::move(r));
}

// `focal render`'s path on a preset text: parse, PresetScene, CpuRenderer, PNG bytes.
std::vector<std::uint8_t> renderLikeFocalRender(const std::string& json, const VolumePtr& volume) {
    const io::PresetLoad loaded = io::parsePreset(json, "sidecar.json");
    EXPECT_TRUE(loaded.warnings.empty()) << loaded.warnings.front();
    const io::Preset& p = loaded.preset;
    const app::PresetScene scene(p, volume, nullptr, p.image.width, p.image.height);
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

    // The facts: program, hash; no path or name.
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

// `focal NAME ARGS` in-process (as the binary runs it); its stderr in `err`, its stdout dropped.
int runSubcommand(const char* name, const std::vector<std::string>& args, std::string& err) {
    std::vector<std::string> all{name};
    all.insert(all.end(), args.begin(), args.end());
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    int exitCode = -1;
    try {
        exitCode = cli::runHeadless(all);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        exitCode = -2;
    }
    err = testing::internal::GetCapturedStderr();
    testing::internal::GetCapturedStdout();
    return exitCode;
}

int runRender(const std::vector<std::string>& args, std::string& err) {
    return runSubcommand("render", args, err);
}

TEST(Session, RenderingASidecarOnAnotherVolumeWarnsWithBothHashes) {
    test::TempDir dir;
    AppState state;
    LoadedVolume loaded;
    loaded.volume = io::loadVolume("phantom:16x16x4");
    installVolume(state, std::move(loaded));
    const std::string sidecar = (dir / "shot.session.json").string();
    io::savePreset(sidecar, sessionPreset(state, 12, 10, vec3(0.0f)));
    const std::string saved = io::hashToHex(state.data.volume->contentHash());
    const std::string other = io::hashToHex(io::loadVolume("phantom:16x16x6")->contentHash());
    ASSERT_NE(saved, other);

    std::string err;
    const std::string out = (dir / "other.png").string();
    ASSERT_EQ(runRender({"phantom:16x16x6", "--preset", sidecar, "--out", out, "--stats",
                         (dir / "s.json").string()},
                        err),
              0)
        << err;
    EXPECT_TRUE(std::filesystem::exists(out));  // the render still happens
    const auto line = err.find("focal: warning: " + sidecar + ": session.volume_hash");
    ASSERT_NE(line, std::string::npos) << err;
    const std::string warning = err.substr(line, err.find('\n', line) - line);
    EXPECT_NE(warning.find(saved + " (expected)"), std::string::npos) << warning;
    EXPECT_NE(warning.find(other + " (actual)"), std::string::npos) << warning;
    EXPECT_NE(warning.find("phantom:16x16x6"), std::string::npos) << warning;

    // On the volume it was saved on: no warning.
    ASSERT_EQ(runRender({"phantom:16x16x4", "--preset", sidecar, "--out", out, "--stats",
                         (dir / "s.json").string()},
                        err),
              0)
        << err;
    EXPECT_EQ(err.find("volume_hash"), std::string::npos) << err;
}

// ---- The label volume in the sidecar ----

constexpr int kLiverLabel = 2;  // synthetic::PhantomLabel::Liver

// The phantom as the workbench loads it (builtInLabels: its labels come with it), a green label
// object for the liver in the focal TF, the focal region over the whole volume, context off: the
// liver is green only where the labels reach the renderer.
AppState phantomWithLiverObject(const std::string& spec) {
    AppState state;
    LoadedVolume loaded;
    loaded.volume = io::loadVolume(spec);
    loaded.name = spec;
    loaded.path = spec;
    loaded.labels = builtInLabels(spec, loaded.volume);
    installVolume(state, std::move(loaded));
    RenderScene& scene = state.edit.scene;
    scene.settings.context.mode = ContextMode::Off;
    scene.settings.focal.enabled = true;
    Pose pose = scene.focal.pose();
    pose.centreMm = state.data.volume->centreWorld();
    pose.sizeMm = dvec3(400.0);
    scene.focal = FocalShape(pose, Sphere{});
    scene.focalTf = tfPresetContrastVessels();
    addObject(scene.focalTf, makeLabelObject("liver", kLiverLabel, vec3(0.1f, 0.9f, 0.2f), 1.0f));
    state.orbit.orbit(25.0, -15.0);
    return state;
}

std::size_t greenPixels(const std::vector<std::uint8_t>& rgba) {
    std::size_t n = 0;
    for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) {
        n += rgba[i + 1] > rgba[i] + 60 && rgba[i + 1] > rgba[i + 2] + 60 ? 1 : 0;
    }
    return n;
}

std::string readText(const std::filesystem::path& path) {
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(SessionLabels, PhantomLabelObjectsThroughTheSidecarRenderTheSameBits) {
    const std::string spec = "phantom:48x40x16";
    AppState state = phantomWithLiverObject(spec);
    ASSERT_TRUE(state.data.labels.volume);
    const int w = 90;
    const int h = 70;
    const vec3 bg(0.03f, 0.03f, 0.05f);
    const RenderedFrame gui = renderLikeTheWorkbench(state, w, h, bg);
    ASSERT_EQ(gui.width, w);
    // The labels decide the picture: green liver with them, none without (so a sidecar that
    // loses them cannot pass).
    EXPECT_GT(greenPixels(gui.rgba), std::size_t(w * h / 50));
    AppState unlabelled = state;
    clearLabels(unlabelled);
    EXPECT_EQ(greenPixels(renderLikeTheWorkbench(unlabelled, w, h, bg).rgba), 0u);

    test::TempDir dir;
    const std::string sidecar = sidecarPath(dir / "shot.png").string();
    io::savePreset(sidecar, sessionPreset(state, w, h, bg));  // records sessionLabels(state)
    const io::PresetLoad saved = io::loadPreset(sidecar);
    EXPECT_TRUE(saved.warnings.empty()) << saved.warnings.front();
    ASSERT_TRUE(saved.preset.session && saved.preset.session->labels) << readText(sidecar);
    EXPECT_EQ(saved.preset.session->labels->source, io::SessionLabels::Source::Phantom);
    const std::string png = (dir / "render.png").string();
    const std::string stats = (dir / "stats.json").string();
    std::string err;
    ASSERT_EQ(runRender({spec, "--preset", sidecar, "--out", png, "--stats", stats}, err), 0)
        << err;
    EXPECT_EQ(err.find("warning"), std::string::npos) << err;  // no unknown key, no mismatch
    expectSameBytes(io::readPng(png).pixels, gui.rgba);

    // A sidecar without labels, and `--labels phantom` on the command line: the same picture.
    const std::string bare = (dir / "bare.session.json").string();
    io::savePreset(bare, sessionPreset(unlabelled, w, h, bg));
    EXPECT_EQ(io::loadPreset(bare).preset.session->labels->source, io::SessionLabels::Source::None);
    const std::string png2 = (dir / "render2.png").string();
    ASSERT_EQ(
        runRender({spec, "--preset", bare, "--labels", "phantom", "--out", png2, "--stats", stats},
                  err),
        0)
        << err;
    expectSameBytes(io::readPng(png2).pixels, gui.rgba);
    // Phantom labels need the phantom: on any other volume it is an error naming the field.
    const std::string nrrd = (dir / "ct.nrrd").string();
    io::writeNrrd(*state.data.volume, nrrd);
    EXPECT_NE(runRender({nrrd, "--preset", sidecar, "--out", png2, "--stats", stats}, err), 0);
    EXPECT_NE(err.find(sidecar + ": session.label_volume.source \"phantom\""), std::string::npos)
        << err;
}

TEST(SessionLabels, ALabelFileIsRecordedByItsHashOnlyAndGivenWithLabels) {
    const std::string spec = "phantom:48x40x16";
    AppState state = phantomWithLiverObject(spec);
    test::TempDir dir;
    // The phantom's labels as a file, loaded as the Data panel loads one (io::loadLabelVolume).
    const std::filesystem::path file = dir / "organs.nrrd";
    io::writeNrrd(*state.data.labels.volume, file.string());
    LoadedLabels labels;
    labels.volume = io::loadLabelVolume(file.string(), *state.data.volume);
    labels.path = file.string();
    labels.name = "organs.nrrd";
    labels.present = labelsPresent(*labels.volume);
    installLabels(state, std::move(labels));
    const int w = 64;
    const int h = 48;
    const vec3 bg(0.0f);
    const RenderedFrame gui = renderLikeTheWorkbench(state, w, h, bg);
    EXPECT_GT(greenPixels(gui.rgba), std::size_t(w * h / 50));

    // The record: source file and its content hash, no path (a path can carry patient
    // identifiers); the sidecar's text holds no trace of the file's name.
    const io::SessionLabels record = sessionLabels(state);
    EXPECT_EQ(record.source, io::SessionLabels::Source::File);
    EXPECT_EQ(record.path, "");
    EXPECT_EQ(record.contentHash, state.data.labels.volume->contentHash());
    const std::string sidecar = (dir / "shot.session.json").string();
    io::savePreset(sidecar, sessionPreset(state, w, h, bg));
    EXPECT_EQ(readText(sidecar).find("organs"), std::string::npos);
    const io::Preset saved = io::loadPreset(sidecar).preset;
    ASSERT_TRUE(saved.session && saved.session->labels);
    EXPECT_EQ(saved.session->labels->source, io::SessionLabels::Source::File);
    EXPECT_EQ(saved.session->labels->contentHash, record.contentHash);
    const std::string stats = (dir / "stats.json").string();
    std::string err;

    // Without --labels: an error naming the sidecar, the field and the hash; nothing rendered.
    const std::string png0 = (dir / "none.png").string();
    EXPECT_NE(runRender({spec, "--preset", sidecar, "--out", png0, "--stats", stats}, err), 0);
    EXPECT_NE(err.find(sidecar +
                       ": session.label_volume: the session used the label volume "
                       "with content hash " +
                       io::hashToHex(record.contentHash) +
                       "; sessions record no paths: pass it with --labels FILE"),
              std::string::npos)
        << err;
    EXPECT_FALSE(std::filesystem::exists(png0));

    // With the file: the same picture, no warning.
    const std::string png = (dir / "same.png").string();
    ASSERT_EQ(runRender({spec, "--preset", sidecar, "--labels", file.string(), "--out", png,
                         "--stats", stats},
                        err),
              0)
        << err;
    EXPECT_EQ(err.find("warning"), std::string::npos) << err;
    expectSameBytes(io::readPng(png).pixels, gui.rgba);

    // Other labels in the file: a warning with both hashes (expected first), and it renders.
    std::vector<std::int16_t> voxels = state.data.labels.volume->int16Voxels();
    for (std::int16_t& v : voxels) {
        v = v == kLiverLabel ? std::int16_t(1) : v;  // the liver becomes body
    }
    const VolumePtr changed = Volume::fromInt16(state.data.labels.volume->geometry(), voxels);
    io::writeNrrd(*changed, file.string());
    const std::string expected = io::hashToHex(record.contentHash);
    const std::string actual =
        io::hashToHex(io::loadLabelVolume(file.string(), *state.data.volume)->contentHash());
    ASSERT_NE(expected, actual);
    const std::string png2 = (dir / "changed.png").string();
    ASSERT_EQ(runRender({spec, "--preset", sidecar, "--labels", file.string(), "--out", png2,
                         "--stats", stats},
                        err),
              0)
        << err;
    const auto at = err.find("focal: warning: " + sidecar + ": session.label_volume.content_hash");
    EXPECT_NE(at, std::string::npos) << err;
    if (at != std::string::npos) {
        const std::string line = err.substr(at, err.find('\n', at) - at);
        EXPECT_NE(line.find(expected + " (expected)"), std::string::npos) << line;
        EXPECT_NE(line.find(actual + " (actual)"), std::string::npos) << line;
        EXPECT_NE(line.find(file.string()), std::string::npos) << line;
    }
    EXPECT_EQ(greenPixels(io::readPng(png2).pixels), 0u);  // rendered, with the file's labels
}

// `focal compare A B ARGS` in-process; its stderr in `err` (its stdout, the metrics, dropped).
int runCompare(const std::vector<std::string>& args, std::string& err) {
    return runSubcommand("compare", args, err);
}

TEST(SessionLabels, FocalCompareRendersEachSessionWithItsRecordedLabels) {
    const std::string spec = "phantom:48x40x16";
    const AppState state = phantomWithLiverObject(spec);
    const int w = 72;
    const int h = 56;
    const vec3 bg(0.03f, 0.03f, 0.05f);
    const RenderedFrame gui = renderLikeTheWorkbench(state, w, h, bg);
    ASSERT_GT(greenPixels(gui.rgba), std::size_t(w * h / 50));
    test::TempDir dir;
    const std::string sidecar = (dir / "a.session.json").string();
    io::savePreset(sidecar, sessionPreset(state, w, h, bg));
    const std::string out = (dir / "cmp").string();
    std::string err;
    // B: the same session with its record set to none (--set-b): only the labels differ.
    ASSERT_EQ(runCompare({sidecar, sidecar, "--volume", spec, "--out", out, "--repeat", "1",
                          "--set-b", "session.label_volume.source=none"},
                         err),
              0)
        << err;
    EXPECT_EQ(err.find("warning"), std::string::npos) << err;
    expectSameBytes(io::readPng(dir / "cmp" / "a.png").pixels, gui.rgba);
    EXPECT_EQ(greenPixels(io::readPng(dir / "cmp" / "b.png").pixels), 0u);
    const std::string metrics = readText(dir / "cmp" / "metrics.json");
    const auto at = metrics.find("\"rmse\": ");
    ASSERT_NE(at, std::string::npos) << metrics;
    EXPECT_GT(std::atof(metrics.c_str() + at + 9), 0.0) << metrics;
    // --labels replaces both records: the same labels, the same picture.
    ASSERT_EQ(runCompare({sidecar, sidecar, "--volume", spec, "--out", out, "--repeat", "1",
                          "--set-b", "session.label_volume.source=none", "--labels", "phantom"},
                         err),
              0)
        << err;
    expectSameBytes(io::readPng(dir / "cmp" / "b.png").pixels, gui.rgba);
    // A recorded file that is missing: an error naming the session and the field.
    EXPECT_NE(runCompare({sidecar, sidecar, "--volume", spec, "--out", out, "--set-b",
                          "session.label_volume.source=file", "--set-b",
                          "session.label_volume.path=gone.nrrd"},
                         err),
              0);
    EXPECT_NE(err.find(sidecar + ": session.label_volume.path: the label file " +
                       (dir / "gone.nrrd").string() + " does not exist"),
              std::string::npos)
        << err;
}

// What the workbench does when it loads a session (the Presets panel, `load-preset`): the
// recorded labels become current as the Data panel would make them, or volume and labels stay
// and the error says why.
TEST(SessionLabels, LoadingASessionLoadsItsLabelsAsTheDataPanelDoes) {
    const std::string spec = "phantom:48x40x16";
    const AppState saved = phantomWithLiverObject(spec);
    test::TempDir dir;
    const std::filesystem::path sidecar = dir / "shot.session.json";
    const io::Preset phantomSession = sessionPreset(saved, 32, 32, vec3(0.0f));
    ASSERT_EQ(phantomSession.session->labels->source, io::SessionLabels::Source::Phantom);

    // "phantom" on the phantom without labels: the built-in labels, named, as loading it gives.
    AppState b = saved;
    clearLabels(b);
    EXPECT_EQ(applySessionLabels(b, phantomSession, sidecar), "");
    ASSERT_TRUE(b.data.labels.volume);
    EXPECT_EQ(b.data.labels.volume->contentHash(), saved.data.labels.volume->contentHash());
    EXPECT_EQ(b.data.labels.path, "");
    EXPECT_EQ(b.data.labels.name, saved.data.labels.name);
    EXPECT_EQ(b.data.labels.present.size(), saved.data.labels.present.size());
    EXPECT_FALSE(b.labelRequest.has_value());
    EXPECT_EQ(sessionLabels(b).source, io::SessionLabels::Source::Phantom);

    // "none": the labels go (the session was rendered without them). No record: nothing changes.
    io::Preset noneSession = phantomSession;
    noneSession.session->labels->source = io::SessionLabels::Source::None;
    EXPECT_EQ(applySessionLabels(b, noneSession, sidecar), "");
    EXPECT_FALSE(b.data.labels.volume);
    io::Preset plain = phantomSession;
    plain.session.reset();
    AppState c = saved;
    EXPECT_EQ(applySessionLabels(c, plain, sidecar), "");
    EXPECT_EQ(c.data.labels.volume, saved.data.labels.volume);

    // "phantom" on a volume that is not the phantom: an error naming the session and the field;
    // volume and labels stay.
    const std::filesystem::path nrrd = dir / "ct.nrrd";
    io::writeNrrd(*saved.data.volume, nrrd.string());
    AppState other;
    LoadedVolume loaded;
    loaded.volume = io::loadVolume(nrrd.string());
    loaded.path = nrrd.string();
    loaded.name = "ct.nrrd";
    installVolume(other, std::move(loaded));
    const std::filesystem::path organs = dir / "organs.nrrd";
    io::writeNrrd(*saved.data.labels.volume, organs.string());
    const LoadedLabels fileLabels = [&] {
        LoadedLabels l;
        l.volume = io::loadLabelVolume(organs.string(), *other.data.volume);
        l.path = organs.string();
        l.name = "organs.nrrd";
        l.present = labelsPresent(*l.volume);
        return l;
    }();
    installLabels(other, fileLabels);
    const std::string error = applySessionLabels(other, phantomSession, sidecar);
    EXPECT_EQ(error.rfind("labels not loaded: " + sidecar.string() +
                              ": session.label_volume.source \"phantom\": the built-in labels "
                              "belong to the built-in volume",
                          0),
              0u)
        << error;
    EXPECT_EQ(other.lastError, error);
    EXPECT_EQ(other.data.labels.volume, fileLabels.volume);
    EXPECT_FALSE(other.labelRequest.has_value());

    // A file (relative: from the session's folder): requested, then loaded in the background as
    // the Data panel's "Load labels" (labelVolumeLoader + applyLabelLoad).
    io::Preset fileSession = phantomSession;
    fileSession.session->labels = io::SessionLabels{io::SessionLabels::Source::File, "organs.nrrd",
                                                    fileLabels.volume->contentHash()};
    AppState d = saved;  // the phantom with its built-in labels
    EXPECT_EQ(applySessionLabels(d, fileSession, sidecar), "");
    ASSERT_TRUE(d.labelRequest.has_value());
    EXPECT_EQ(d.labelRequest->path, organs.string());
    EXPECT_EQ(d.labelRequest->expectedHash, fileLabels.volume->contentHash());
    EXPECT_EQ(d.labelRequest->sessionPath, sidecar.string());
    EXPECT_EQ(d.data.labels.volume,
              saved.data.labels.volume);  // not yet: it loads in the background
    LoadTask task;
    task.start(d.labelRequest->path, labelVolumeLoader(d.data.volume));
    std::optional<LoadResult> result;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!(result = task.poll()) && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(result.has_value());
    EXPECT_EQ(applyLabelLoad(d, std::move(*result), d.data.volume.get()), "");
    ASSERT_TRUE(d.data.labels.volume);
    EXPECT_EQ(d.data.labels.volume->contentHash(), fileLabels.volume->contentHash());
    EXPECT_EQ(sessionLabels(d).source, io::SessionLabels::Source::File);
    // Loading the same session again: these labels are current, nothing to load.
    d.labelRequest.reset();
    EXPECT_EQ(applySessionLabels(d, fileSession, sidecar), "");
    EXPECT_FALSE(d.labelRequest.has_value());
    // A new volume drops a request made for the previous one.
    AppState e = saved;
    EXPECT_EQ(applySessionLabels(e, fileSession, sidecar), "");
    ASSERT_TRUE(e.labelRequest.has_value());
    LoadedVolume next;
    next.volume = io::loadVolume("phantom:16x16x4");
    installVolume(e, std::move(next));
    EXPECT_FALSE(e.labelRequest.has_value());

    // What the workbench writes (the hash, no path): the current labels when they have that
    // hash; else an error naming the hash, and the labels stay.
    io::Preset hashSession = phantomSession;
    hashSession.session->labels =
        io::SessionLabels{io::SessionLabels::Source::File, "", fileLabels.volume->contentHash()};
    EXPECT_EQ(applySessionLabels(d, hashSession, sidecar), "");
    EXPECT_EQ(d.data.labels.volume->contentHash(), fileLabels.volume->contentHash());
    EXPECT_FALSE(d.labelRequest.has_value());
    AppState g = saved;
    const std::string unknown = applySessionLabels(g, hashSession, sidecar);
    EXPECT_EQ(unknown, "labels not loaded: " + sidecar.string() +
                           ": session.label_volume: the session used the label volume with "
                           "content hash " +
                           io::hashToHex(fileLabels.volume->contentHash()) +
                           "; load that file in the Data panel (sessions record no paths)");
    EXPECT_EQ(g.data.labels.volume, saved.data.labels.volume);

    // The file gone: an error naming the session, the field and the file; labels stay.
    std::filesystem::remove(organs);
    AppState f = saved;
    const std::string missing = applySessionLabels(f, fileSession, sidecar);
    EXPECT_EQ(missing, "labels not loaded: " + sidecar.string() +
                           ": session.label_volume.path: the label file " + organs.string() +
                           " does not exist (the session was saved with it)");
    EXPECT_EQ(f.lastError, missing);
    EXPECT_EQ(f.data.labels.volume, saved.data.labels.volume);
    EXPECT_FALSE(f.labelRequest.has_value());
}

TEST(SessionRender, ASidecarRecordsTheBackendAskedAndWhatDrewTheFrame) {
    AppState state = phantomState();
    state.ui.renderBackend = RenderBackend::Gl;
    io::Preset p = sessionPreset(state, 64, 48, vec3(0.0f));
    p.session->render = sessionRender(state.ui.renderBackend, "gl", "llvmpipe, Mesa 22.3.6");
    test::TempDir dir;
    const std::filesystem::path sidecar = dir / "shot.session.json";
    io::savePreset(sidecar, p);
    const std::string text = readText(sidecar);
    EXPECT_NE(text.find("\"drawn_by\": \"gl (llvmpipe, Mesa 22.3.6)\""), std::string::npos) << text;
    const io::PresetLoad loaded = io::loadPreset(sidecar);
    EXPECT_TRUE(loaded.warnings.empty()) << loaded.warnings.front();
    ASSERT_TRUE(loaded.preset.session && loaded.preset.session->render) << text;
    EXPECT_EQ(loaded.preset.session->render->backend, "gl");
    EXPECT_EQ(loaded.preset.session->render->drawnBy, "gl (llvmpipe, Mesa 22.3.6)");
}

TEST(SessionRender, TheCpuFrameIsRecordedWithoutAGlRenderer) {
    const io::SessionInfo::Render r =
        sessionRender(RenderBackend::Auto, "cpu (llvmpipe is a software rasteriser)", "");
    EXPECT_EQ(r.backend, "auto");
    EXPECT_EQ(r.drawnBy, "cpu (llvmpipe is a software rasteriser)");
}

TEST(SessionRender, ASidecarWithoutTheRecordStillLoads) {
    const io::Preset p = sessionPreset(phantomState(), 64, 48, vec3(0.0f));
    test::TempDir dir;
    const std::filesystem::path sidecar = dir / "old.session.json";
    io::savePreset(sidecar, p);
    EXPECT_EQ(readText(sidecar).find("drawn_by"), std::string::npos);
    const io::PresetLoad loaded = io::loadPreset(sidecar);
    EXPECT_TRUE(loaded.warnings.empty()) << loaded.warnings.front();
    ASSERT_TRUE(loaded.preset.session.has_value());
    EXPECT_FALSE(loaded.preset.session->render.has_value());
}

}  // namespace
}  // namespace focal::app
