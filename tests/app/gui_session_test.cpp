// Real workbench window under xvfb-run (label gui): exported view + session sidecar equal
// `focal render` bit for bit, label objects and a loaded session's label file included (another
// volume's sidecar warns); A/B metrics equal `focal compare`; turntable; --ui-scale; xdotool input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "io/preset_io.h"
#include "io/volume_loader.h"
#include "tests/app/screenshot.h"
#include "tests/test_util.h"

namespace {

using focal::test::Footprint;
using focal::test::footprint;
using focal::test::isLit;
using focal::test::Png;
using focal::test::readPng;
using focal::test::Rect;

// The 3D view's panel, the focal bound and the named widgets of a screenshot's layout file.
struct Layout {
    Rect view3d;
    Rect focal;
    std::map<std::string, Rect> widgets;
};

Layout readLayout(const std::string& path) {
    Layout out;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream w(line);
        std::string kind, name, tag;
        w >> kind;
        if (kind == "view") {
            int slice = 0;
            Rect r;
            w >> name >> tag >> slice >> tag >> r.x >> r.y >> r.w >> r.h;
            if (name == "3d") {
                out.view3d = r;
            }
        } else if (kind == "focal-bounds") {
            w >> out.focal.x >> out.focal.y >> out.focal.w >> out.focal.h;
        } else if (kind == "widget") {
            Rect r;
            w >> name >> r.x >> r.y >> r.w >> r.h;
            out.widgets[name] = r;
        }
    }
    return out;
}

std::string readText(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

int run(const std::string& command) {
    return std::system(command.c_str());
}

// Pixels of the 3D view that differ between two screenshots.
long changedPixels(const Png& a, const Png& b, const Rect& view) {
    long n = 0;
    for (int y = int(view.y); y < int(view.y + view.h); ++y) {
        for (int x = int(view.x); x < int(view.x + view.w); ++x) {
            const unsigned char* p = a.at(x, y);
            const unsigned char* q = b.at(x, y);
            n += std::abs(int(p[0]) - int(q[0])) + std::abs(int(p[1]) - int(q[1])) +
                             std::abs(int(p[2]) - int(q[2])) >
                         30
                     ? 1
                     : 0;
        }
    }
    return n;
}

TEST(GuiSession, ExportedSidecarRendersTheSameImageBitForBit) {
    focal::test::TempDir dir;
    const std::string d = dir.path().string();
    std::ofstream(dir / "s.focal")
        << "load phantom:48x48x12\n"
           "set camera.yaw 35\n"
           "set camera.pitch 20\n"
           "set focal.shape ellipsoid\n"
           "set context.mode dmip\n"
           "export "
        << d << "/view.png\n"
        << "move-focal 25 -10\n"
           "export "
        << d << "/moved.png\n"
        << "compare " << FOCAL_SOURCE_DIR << "/presets/liver-off.json " << d << "/ab\n"
        << "turntable 3 " << d << "/turn\n";
    const int rc = run(std::string("cd ") + d + " && xvfb-run -a -s \"-screen 0 1280x800x24\" " +
                       FOCAL_BINARY + " phantom:16x16x4 --script s.focal > log.txt 2>&1");
    ASSERT_EQ(rc, 0) << readText(d + "/log.txt");
    for (const char* name : {"view", "moved"}) {
        const std::string png = d + "/" + name + ".png";
        const std::string sidecar = d + "/" + name + ".session.json";
        // The sidecar names the program and the volume's content hash, and nothing of the path.
        const focal::io::Preset p = focal::io::loadPreset(sidecar).preset;
        ASSERT_TRUE(p.session.has_value());
        EXPECT_EQ(p.session->program.rfind("focal ", 0), 0u);
        EXPECT_NE(p.session->volumeHash, 0u);
        EXPECT_EQ(p.positions, focal::io::PositionFrame::World);
        // What was asked for (the View panel's default) and what drew the exported image.
        ASSERT_TRUE(p.session->render.has_value());
        EXPECT_EQ(p.session->render->backend, "auto");
        EXPECT_TRUE(p.session->render->drawnBy.rfind("cpu", 0) == 0 ||
                    p.session->render->drawnBy.rfind("gl (", 0) == 0)
            << p.session->render->drawnBy;
        const std::string again = d + "/" + name + "-render.png";
        ASSERT_EQ(run(std::string(FOCAL_BINARY) + " render phantom:48x48x12 --preset " + sidecar +
                      " --out " + again + " --stats " + d + "/stats.json"),
                  0);
        const Png a = readPng(png);
        const Png b = readPng(again);
        ASSERT_GT(a.w, 100);
        ASSERT_EQ(a.w, b.w);
        ASSERT_EQ(a.h, b.h);
        EXPECT_EQ(a.rgb, b.rgb) << name << ": `focal render` of the sidecar differs";
    }
    // A/B: the workbench's numbers are `focal compare`'s on the two sessions it wrote.
    const std::string log = readText(d + "/log.txt");
    const auto at = log.find("rmse ");
    ASSERT_NE(at, std::string::npos) << log;
    const double guiRmse = std::atof(log.c_str() + at + 5);
    ASSERT_EQ(run(std::string(FOCAL_BINARY) + " compare " + d + "/ab-a.session.json " + d +
                  "/ab-b.session.json --volume phantom:48x48x12 --repeat 1 --out " + d + "/cmp > " +
                  d + "/cmp.txt 2>&1"),
              0);
    const std::string metrics = readText(d + "/cmp/metrics.json");
    const auto r = metrics.find("\"rmse\": ");
    ASSERT_NE(r, std::string::npos);
    EXPECT_GT(guiRmse, 0.0);
    EXPECT_DOUBLE_EQ(std::atof(metrics.c_str() + r + 8), guiRmse);
    // Turntable: 3 frames, each a different view.
    const Png t0 = readPng(d + "/turn/frame_0000.png");
    const Png t1 = readPng(d + "/turn/frame_0001.png");
    const Png t2 = readPng(d + "/turn/frame_0002.png");
    ASSERT_GT(t0.w, 0);
    ASSERT_EQ(t2.w, t0.w);
    EXPECT_NE(t0.rgb, t1.rgb);
    EXPECT_NE(t1.rgb, t2.rgb);
}

// The built binary: `focal render` of a sidecar saved on another volume prints one warning naming
// the sidecar, the expected and the actual hash, and still renders (exit 0). No window needed.
TEST(RenderCli, SidecarOfAnotherVolumeWarnsWithBothHashesAndRenders) {
    focal::test::TempDir dir;
    const std::string d = dir.path().string();
    focal::io::Preset p;
    p.image.width = 8;
    p.image.height = 8;
    focal::io::SessionInfo info;
    info.program = "focal test";
    const auto saved = focal::io::loadVolume("phantom:16x16x4");
    info.volumeHash = saved->contentHash();
    info.volumeDims = {16, 16, 4};
    info.volumeSpacingMm = saved->spacingMm();
    p.session = info;
    const std::string sidecar = d + "/shot.session.json";
    focal::io::savePreset(sidecar, p);
    const std::string expected = focal::io::hashToHex(info.volumeHash);
    const std::string actual =
        focal::io::hashToHex(focal::io::loadVolume("phantom:16x16x6")->contentHash());
    ASSERT_NE(expected, actual);
    const std::string render = std::string(FOCAL_BINARY) + " render phantom:16x16x6 --preset " +
                               sidecar + " --out " + d + "/x.png --stats " + d + "/s.json";
    ASSERT_EQ(run(render + " 2> " + d + "/err.txt"), 0) << readText(d + "/err.txt");
    const std::string err = readText(d + "/err.txt");
    const auto at = err.find("focal: warning: " + sidecar + ": ");
    ASSERT_NE(at, std::string::npos) << err;
    const std::string line = err.substr(at, err.find('\n', at) - at);
    EXPECT_NE(line.find(expected), std::string::npos) << line;
    EXPECT_NE(line.find(actual), std::string::npos) << line;
    EXPECT_LT(line.find(expected), line.find(actual)) << line;  // expected first, then actual
    EXPECT_GT(readPng(d + "/x.png").w, 0);
    // The volume the sidecar was saved on: no warning.
    const std::string same = std::string(FOCAL_BINARY) + " render phantom:16x16x4 --preset " +
                             sidecar + " --out " + d + "/y.png --stats " + d + "/s.json";
    ASSERT_EQ(run(same + " 2> " + d + "/err2.txt"), 0);
    EXPECT_EQ(readText(d + "/err2.txt").find("volume_hash"), std::string::npos);
}

// A view with a label object: the phantom comes with its labels, a preset loaded by the script
// puts a green liver label object into the focal TF (no script step adds one); the export's sidecar
// names the phantom's labels, so `focal render` makes the same image without --labels.
TEST(GuiSession, ALabelObjectViewRendersTheSameImageFromItsSidecar) {
    focal::test::TempDir dir;
    const std::string d = dir.path().string();
    focal::io::Preset preset;
    preset.settings.context.mode = focal::ContextMode::Off;  // only the focal region: its TF
    preset.settings.focal.enabled = true;
    focal::Pose pose;  // at the volume centre (presets are relative to it), over the whole volume
    pose.sizeMm = focal::dvec3(400.0);
    preset.focalShape = focal::FocalShape(pose, focal::Sphere{});
    preset.focalTf = focal::tfPresetContrastVessels();
    focal::TfObject liver;
    liver.name = "liver";
    liver.kind = focal::TfObjectKind::Label;
    liver.label = 2;  // synthetic::PhantomLabel::Liver
    liver.colour = focal::vec3(0.1f, 0.9f, 0.2f);
    liver.opacity = 1.0f;
    liver.enabled = true;
    preset.focalTf.objects.push_back(liver);
    focal::io::savePreset(dir / "liver.json", preset);
    std::ofstream(dir / "s.focal") << "load phantom:48x48x12\n"
                                      "load-preset liver.json\n"
                                      "set camera.yaw 30\n"
                                      "export view.png\n"
                                      "set ui.overlays off\n"
                                      "screenshot shot.png\n";
    const int rc = run(std::string("cd ") + d + " && xvfb-run -a -s \"-screen 0 1280x800x24\" " +
                       FOCAL_BINARY + " phantom:16x16x4 --script s.focal > log.txt 2>&1");
    ASSERT_EQ(rc, 0) << readText(d + "/log.txt");
    const Png a = readPng(d + "/view.png");
    ASSERT_GT(a.w, 100);
    long green = 0;  // the label object is in the picture: the test means something
    for (std::size_t i = 0; i + 2 < a.rgb.size(); i += 3) {
        green += a.rgb[i + 1] > a.rgb[i] + 60 && a.rgb[i + 1] > a.rgb[i + 2] + 60 ? 1 : 0;
    }
    EXPECT_GT(green, long(a.w) * long(a.h) / 50);
    for (const char* sidecar : {"view.session.json", "shot.session.json"}) {
        const focal::io::Preset p = focal::io::loadPreset(d + "/" + sidecar).preset;
        ASSERT_TRUE(p.session && p.session->labels) << sidecar << ":\n"
                                                    << readText(d + "/" + sidecar);
        EXPECT_EQ(p.session->labels->source, focal::io::SessionLabels::Source::Phantom) << sidecar;
    }
    const std::string render = std::string(FOCAL_BINARY) + " render phantom:48x48x12 --preset " +
                               d + "/view.session.json --out " + d + "/again.png --stats " + d +
                               "/stats.json 2> " + d + "/err.txt";
    ASSERT_EQ(run(render), 0) << readText(d + "/err.txt");
    EXPECT_EQ(readText(d + "/err.txt").find("warning"), std::string::npos)
        << readText(d + "/err.txt");
    const Png b = readPng(d + "/again.png");
    ASSERT_EQ(a.w, b.w);
    ASSERT_EQ(a.h, b.h);
    EXPECT_EQ(a.rgb, b.rgb) << "`focal render` of the label object view's sidecar differs";
}

// Loading a session loads the label volume it records: a session (in a folder of its own) names a
// label file by a path relative to that folder, holding no liver; the phantom comes with its own
// labels, in which the session's green liver label object would show. After `load-preset` the
// export shows no green, its sidecar records the file (absolute) and its hash, and `focal render`
// of it gives the same pixels. A second session with another hash warns with both hashes.
TEST(GuiSession, LoadingASessionLoadsTheLabelFileItRecords) {
    focal::test::TempDir dir;
    const std::string d = dir.path().string();
    std::filesystem::create_directories(dir / "sessions");
    const auto ct = focal::io::loadVolume("phantom:48x48x12");
    const auto zeros = focal::Volume::fromInt16(
        ct->geometry(), std::vector<std::int16_t>(std::size_t(ct->voxelCount()), 0));
    const std::string labelFile = d + "/sessions/zeros.nrrd";
    focal::io::writeNrrd(*zeros, labelFile);
    const std::uint64_t hash = focal::io::loadLabelVolume(labelFile, *ct)->contentHash();
    focal::io::Preset preset;
    preset.settings.context.mode = focal::ContextMode::Off;
    preset.settings.focal.enabled = true;
    focal::Pose pose;
    pose.sizeMm = focal::dvec3(400.0);
    preset.focalShape = focal::FocalShape(pose, focal::Sphere{});
    preset.focalTf = focal::tfPresetContrastVessels();
    focal::TfObject liver;
    liver.name = "liver";
    liver.kind = focal::TfObjectKind::Label;
    liver.label = 2;  // synthetic::PhantomLabel::Liver
    liver.colour = focal::vec3(0.1f, 0.9f, 0.2f);
    liver.opacity = 1.0f;
    preset.focalTf.objects.push_back(liver);
    focal::io::SessionInfo info;
    info.program = "focal test";
    info.volumeHash = ct->contentHash();
    info.volumeDims = {ct->dims().x, ct->dims().y, ct->dims().z};
    info.volumeSpacingMm = ct->spacingMm();
    info.labels =
        focal::io::SessionLabels{focal::io::SessionLabels::Source::File, "zeros.nrrd", hash};
    preset.session = info;
    focal::io::savePreset(dir / "sessions" / "zeros.session.json", preset);
    preset.session->labels->contentHash = hash ^ 1u;
    focal::io::savePreset(dir / "sessions" / "other-hash.session.json", preset);
    std::ofstream(dir / "s.focal") << "load phantom:48x48x12\n"
                                      "load-preset sessions/zeros.session.json\n"
                                      "set camera.yaw 30\n"
                                      "export view.png\n"
                                      "load-preset sessions/other-hash.session.json\n"
                                      "set camera.yaw 30\n"
                                      "export again.png\n";
    const int rc = run(std::string("cd ") + d + " && xvfb-run -a -s \"-screen 0 1280x800x24\" " +
                       FOCAL_BINARY + " phantom:16x16x4 --script s.focal > log.txt 2>&1");
    const std::string log = readText(d + "/log.txt");
    ASSERT_EQ(rc, 0) << log;
    const Png a = readPng(d + "/view.png");
    ASSERT_GT(a.w, 100);
    long lit = 0;
    long green = 0;
    for (std::size_t i = 0; i + 2 < a.rgb.size(); i += 3) {
        lit += isLit(&a.rgb[i]) ? 1 : 0;
        green += a.rgb[i + 1] > a.rgb[i] + 60 && a.rgb[i + 1] > a.rgb[i + 2] + 60 ? 1 : 0;
    }
    EXPECT_GT(lit, long(a.w) * long(a.h) / 20);  // the focal region shows (its base TF)
    EXPECT_EQ(green, 0) << "the phantom's own labels were rendered, not the session's";
    const focal::io::PresetLoad sidecar = focal::io::loadPreset(d + "/view.session.json");
    EXPECT_TRUE(sidecar.warnings.empty()) << sidecar.warnings.front();
    ASSERT_TRUE(sidecar.preset.session && sidecar.preset.session->labels);
    const focal::io::SessionLabels& record = *sidecar.preset.session->labels;
    EXPECT_EQ(record.source, focal::io::SessionLabels::Source::File);
    EXPECT_EQ(record.path, "");  // sidecars record no paths: the hash only
    EXPECT_EQ(record.contentHash, hash);
    std::size_t warnings = 0;  // one: the second session's hash (below)
    for (auto at = log.find("warning"); at != std::string::npos; at = log.find("warning", at + 1)) {
        ++warnings;
    }
    EXPECT_EQ(warnings, 1u) << log;
    const std::string render = std::string(FOCAL_BINARY) + " render phantom:48x48x12 --preset " +
                               d + "/view.session.json --labels " + labelFile + " --out " + d +
                               "/render.png --stats " + d + "/stats.json 2> " + d + "/err.txt";
    ASSERT_EQ(run(render), 0) << readText(d + "/err.txt");
    EXPECT_EQ(readText(d + "/err.txt").find("warning"), std::string::npos)
        << readText(d + "/err.txt");
    const Png b = readPng(d + "/render.png");
    ASSERT_EQ(a.w, b.w);
    ASSERT_EQ(a.h, b.h);
    EXPECT_EQ(a.rgb, b.rgb) << "`focal render` of the sidecar differs from the export";
    // The second session's hash is not the file's: one warning naming both, expected first.
    const auto at = log.find(
        "focal: warning: sessions/other-hash.session.json: "
        "session.label_volume.content_hash");
    ASSERT_NE(at, std::string::npos) << log;
    const std::string line = log.substr(at, log.find('\n', at) - at);
    EXPECT_LT(line.find(focal::io::hashToHex(hash ^ 1u) + " (expected)"),
              line.find(focal::io::hashToHex(hash) + " (actual)"))
        << line;
    EXPECT_NE(line.find(focal::io::hashToHex(hash) + " (actual)"), std::string::npos) << line;
    EXPECT_EQ(readPng(d + "/again.png").rgb, a.rgb);  // the same file's labels: the same view
}

// --ui-scale: a bad value is an error naming the flag and the range (before any window opens);
// a good one wins over FOCAL_UI_SCALE: at 1.5 the 1280 x 800 window becomes 1920 x 1200 where
// FOCAL_UI_SCALE=2 alone would give 2560 x 1600 (X11: points are pixels, the window grows).
TEST(GuiCli, UiScaleFlagIsCheckedAndWinsOverTheVariable) {
    focal::test::TempDir dir;
    const std::string d = dir.path().string();
    for (const char* bad : {"7", "0.2", "abc", "nan"}) {
        const int rc = run(std::string(FOCAL_BINARY) + " phantom:16x16x4 --ui-scale " + bad +
                           " --frames 1 > " + d + "/bad.txt 2>&1");
        const std::string out = readText(d + "/bad.txt");
        EXPECT_NE(rc, 0) << bad;
        EXPECT_NE(
            out.find(std::string("--ui-scale: expected a number in [0.5, 4], got '") + bad + "'"),
            std::string::npos)
            << out;
    }
    const int rc =
        run(std::string("cd ") + d +
            " && FOCAL_UI_SCALE=2 xvfb-run -a -s \"-screen 0 2600x1700x24\" " + FOCAL_BINARY +
            " phantom:16x16x4 --ui-scale 1.5 --frames 2 --screenshot s.png > log.txt "
            "2>&1");
    ASSERT_EQ(rc, 0) << readText(d + "/log.txt");
    const Png png = readPng(d + "/s.png");
    EXPECT_EQ(png.w, 1920);
    EXPECT_EQ(png.h, 1200);
}

// Real input: xdotool drives the mouse and keyboard of the window while the script waits.
TEST(GuiInput, XdotoolOrbitClickAndFocalDrag) {
    if (run("command -v xdotool > /dev/null") != 0) {
        GTEST_SKIP() << "xdotool is not installed (scripts/setup.sh installs it)";
    }
    focal::test::TempDir dir;
    const std::string d = dir.path().string();
    std::ofstream(dir / "s.focal") << "load phantom:64x64x16\n"
                                      "set ui.overlays off\n"
                                      "set focal.size_mm 50\n"
                                      "set focal.tf soft-tissue\n"
                                      "screenshot s0.png\n"
                                      "wait-for go1\nframes 3\nscreenshot s1.png\n"
                                      "wait-for go2\nframes 3\nscreenshot s2.png\n"
                                      "wait-for go3\nframes 3\nscreenshot s3.png\n"
                                      "wait-for go4\nframes 3\nscreenshot s4.png\n";
    // The driver: waits for each screenshot, reads where to act from its layout file, acts.
    std::ofstream(dir / "drive.sh")
        << "set -e\ncd " << d << "\n"
        << "waitfile() { for i in $(seq 1 600); do [ -f \"$1\" ] && return 0; sleep 0.1; done; "
           "echo \"timeout waiting for $1\"; return 1; }\n"
           "centre() { awk -v k=\"$2\" 'k==\"x\" && $1==\"view\" && $2==\"3d\" {printf \"%d %d\", "
           "$6+$8/2, "
           "$7+$9/2} $1==\"widget\" && $2==k {printf \"%d %d\", $3+$5/2, $4+$6/2}' \"$1\"; }\n"
           "drag() { xdotool mousemove $1 $2; sleep 0.2; xdotool mousedown 1; sleep 0.2; "
           "for s in 1 2 3 4 5 6 7 8; do xdotool mousemove $(($1+$3*s/8)) $(($2+$4*s/8)); sleep "
           "0.05; done; sleep 0.3; xdotool mouseup 1; sleep 0.2; }\n"
           "click() { xdotool mousemove $1 $2; sleep 0.2; xdotool click 1; sleep 0.3; }\n"
           "waitfile s0.png.layout.txt; xdotool search --name Focal getwindowname > title.txt\n"
           "set -- $(centre s0.png.layout.txt x)\n"
           "drag $1 $2 80 0; touch go1\n"
           "waitfile s1.png.layout.txt; set -- $(centre s1.png.layout.txt header:Context)\n"
           "click $1 $2; touch go2\n"
           "waitfile s2.png.layout.txt; set -- $(centre s2.png.layout.txt context-off)\n"
           "click $1 $2; touch go3\n"
           "waitfile s3.png.layout.txt; set -- $(centre s3.png.layout.txt x)\n"
           "xdotool mousemove $1 $2; sleep 0.2; xdotool keydown shift; sleep 0.2\n"
           "drag $1 $2 40 0; xdotool keyup shift; touch go4\n"
           "waitfile s4.png.layout.txt\n";
    const std::string command = std::string("cd ") + d +
                                " && xvfb-run -a -s \"-screen 0 1280x800x24\" sh -c '" +
                                FOCAL_BINARY +
                                " phantom:16x16x4 --script s.focal > log.txt 2>&1 & f=$!; "
                                "sh drive.sh > drive.txt 2>&1; d=$?; wait $f; r=$?; "
                                "[ $d -eq 0 ] && exit $r; exit 9'";
    const int rc = run(command);
    ASSERT_EQ(rc, 0) << readText(d + "/log.txt") << readText(d + "/drive.txt");
    const Layout l0 = readLayout(d + "/s0.png.layout.txt");
    const Layout l3 = readLayout(d + "/s3.png.layout.txt");
    const Layout l4 = readLayout(d + "/s4.png.layout.txt");
    const Png s0 = readPng(d + "/s0.png");
    const Png s1 = readPng(d + "/s1.png");
    const Png s2 = readPng(d + "/s2.png");
    const Png s3 = readPng(d + "/s3.png");
    const Png s4 = readPng(d + "/s4.png");
    ASSERT_GT(l0.view3d.w, 100);
    // The title names the program only (no file, folder or patient name).
    EXPECT_EQ(readText(d + "/title.txt"), "Focal workbench\n");
    // 1. The drag in the 3D view orbited the camera: the picture changed, and the sidecar's
    //    camera moved.
    EXPECT_GT(changedPixels(s0, s1, l0.view3d), 500);
    const auto eye0 = focal::io::loadPreset(d + "/s0.session.json").preset.camera.eyeMm;
    const auto eye1 = focal::io::loadPreset(d + "/s1.session.json").preset.camera.eyeMm;
    EXPECT_GT(std::abs(eye0.x - eye1.x) + std::abs(eye0.y - eye1.y), 10.0);
    // 2. The click on the context-off checkbox turned the context off: nothing lit outside the
    //    focal footprint (it was before), and the session says so.
    const Footprint before = footprint(s2, l3.view3d, l3.focal);
    const Footprint off = footprint(s3, l3.view3d, l3.focal);
    EXPECT_GT(before.outside, 100);
    EXPECT_GT(off.count, 200);
    EXPECT_EQ(off.outside, 0);
    EXPECT_EQ(focal::io::loadPreset(d + "/s3.session.json").preset.settings.context.mode,
              focal::ContextMode::Off);
    // 3. Shift+drag moved the focal region: the lit footprint's centroid moved right by about
    //    the drag (the first motion event may be absorbed by ImGui's drag start).
    const Footprint moved = footprint(s4, l4.view3d, l4.focal);
    EXPECT_EQ(moved.outside, 0);
    EXPECT_GT(moved.cx - off.cx, 25.0);
    EXPECT_LT(moved.cx - off.cx, 45.0);
    EXPECT_NEAR(moved.cy - off.cy, 0.0, 3.0);
}

// Pixels in `png` of the ruler overlay's colour (app/gui/imgui_helpers.h kRulerColour).
long rulerPixels(const Png& png) {
    long n = 0;
    for (int y = 0; y < png.h; ++y) {
        for (int x = 0; x < png.w; ++x) {
            const unsigned char* p = png.at(x, y);
            n += (p[0] > 60 && p[0] < 120 && p[1] > 225 && p[2] > 140 && p[2] < 200) ? 1 : 0;
        }
    }
    return n;
}

// Two ruler-point steps on the axial view make a ruler: it is drawn, the exported sidecar lists
// it with the world distance of its points, and loading that session brings it back unchanged.
TEST(GuiSession, ARulerPlacedOnASliceIsDrawnAndExportedWithItsLengthInMm) {
    focal::test::TempDir dir;
    const std::string d = dir.path().string();
    std::ofstream(dir / "r.focal") << "load phantom:48x48x12\n"
                                      "slice axial 6\n"
                                      "screenshot "
                                   << d << "/before.png\n"
                                   << "ruler-point axial 0.25 0.5\n"
                                      "ruler-point axial 0.75 0.5\n"
                                      "screenshot "
                                   << d << "/after.png\n"
                                   << "export " << d << "/r.png\n";
    ASSERT_EQ(run(std::string("cd ") + d + " && xvfb-run -a -s \"-screen 0 1280x800x24\" " +
                  FOCAL_BINARY + " phantom:16x16x4 --script r.focal > log.txt 2>&1"),
              0)
        << readText(d + "/log.txt");
    EXPECT_GT(rulerPixels(readPng(d + "/after.png")), rulerPixels(readPng(d + "/before.png")) + 40);
    const focal::io::Preset p = focal::io::loadPreset(d + "/r.session.json").preset;
    ASSERT_TRUE(p.session.has_value());
    ASSERT_EQ(p.session->measurements.size(), 1u);
    const focal::io::SessionMeasurement& m = p.session->measurements[0];
    EXPECT_EQ(m.name, "ruler 1");
    // Half the axial image's width (24 columns along index x) at the phantom's x spacing, on one
    // row of one slice.
    const auto volume = focal::io::loadVolume("phantom:48x48x12");
    EXPECT_NEAR(glm::distance(m.aMm, m.bMm), 24.0 * volume->spacingMm().x, 1e-9);
    EXPECT_DOUBLE_EQ(m.aMm.y, m.bMm.y);
    EXPECT_DOUBLE_EQ(m.aMm.z, m.bMm.z);
    EXPECT_NE(readText(d + "/r.session.json").find("\"length_mm\""), std::string::npos);

    // The session brings its ruler back into a new run; the next export lists it again.
    std::ofstream(dir / "back.focal") << "load phantom:48x48x12\n"
                                         "load-preset "
                                      << d << "/r.session.json\n"
                                      << "export " << d << "/back.png\n";
    ASSERT_EQ(run(std::string("cd ") + d + " && xvfb-run -a -s \"-screen 0 1280x800x24\" " +
                  FOCAL_BINARY + " phantom:16x16x4 --script back.focal > log2.txt 2>&1"),
              0)
        << readText(d + "/log2.txt");
    const focal::io::Preset back = focal::io::loadPreset(d + "/back.session.json").preset;
    ASSERT_TRUE(back.session.has_value());
    EXPECT_EQ(back.session->measurements, p.session->measurements);
}

// Autosave end to end: edit, kill -9 once the autosave is written, restart, click Restore in the
// recovery prompt: the exported session has the edits back, and a clean exit leaves no autosave.
TEST(GuiAutosave, EditKillRestartRestore) {
    if (run("command -v xdotool > /dev/null") != 0) {
        GTEST_SKIP() << "xdotool is not installed (scripts/setup.sh installs it)";
    }
    focal::test::TempDir dir;
    const std::string d = dir.path().string();
    std::filesystem::create_directory(dir / "state");
    std::ofstream(dir / "edit.focal") << "load phantom:16x16x4\n"
                                         "set context.mode dmip\n"
                                         "set camera.yaw 33\n"
                                         "wait-for never\n";
    // The first run is killed (SIGKILL: no exit code of its own) once its autosave exists.
    const std::string first = std::string("cd ") + d + " && FOCAL_STATE_DIR=" + d +
                              "/state xvfb-run -a -s \"-screen 0 1280x800x24\" sh -c '" +
                              FOCAL_BINARY +
                              " phantom:16x16x4 --script edit.focal > log1.txt 2>&1 & f=$!; "
                              "for i in $(seq 1 600); do ls state/session-*.json > /dev/null "
                              "2>&1 && break; sleep 0.1; done; kill -9 $f; wait $f; "
                              "ls state/session-*.json > saved.txt'";
    ASSERT_EQ(run(first), 0) << readText(d + "/log1.txt");
    ASSERT_NE(readText(d + "/saved.txt").find("session-"), std::string::npos);
    std::ofstream(dir / "restore.focal") << "screenshot prompt.png\n"
                                            "wait-for clicked\n"
                                            "frames 5\n"
                                            "export after.png\n";
    std::ofstream(dir / "drive.sh")
        << "set -e\ncd " << d << "\n"
        << "waitfile() { for i in $(seq 1 600); do [ -f \"$1\" ] && return 0; sleep 0.1; done; "
           "echo \"timeout waiting for $1\"; return 1; }\n"
           "centre() { awk -v k=\"$2\" '$1==\"widget\" && $2==k {printf \"%d %d\", $3+$5/2, "
           "$4+$6/2}' \"$1\"; }\n"
           "waitfile prompt.png.layout.txt\n"
           "set -- $(centre prompt.png.layout.txt recovery-restore)\n"
           "xdotool mousemove $1 $2; sleep 0.2; xdotool click 1; sleep 0.5; touch clicked\n";
    const std::string second = std::string("cd ") + d + " && FOCAL_STATE_DIR=" + d +
                               "/state xvfb-run -a -s \"-screen 0 1280x800x24\" sh -c '" +
                               FOCAL_BINARY +
                               " phantom:16x16x4 --script restore.focal > log2.txt 2>&1 & f=$!; "
                               "sh drive.sh > drive.txt 2>&1; d=$?; wait $f; r=$?; "
                               "[ $d -eq 0 ] && exit $r; exit 9'";
    ASSERT_EQ(run(second), 0) << readText(d + "/log2.txt") << readText(d + "/drive.txt");
    EXPECT_NE(readText(d + "/prompt.png.layout.txt").find("widget recovery-restore"),
              std::string::npos);
    const focal::io::Preset restored = focal::io::loadPreset(d + "/after.session.json").preset;
    EXPECT_EQ(restored.settings.context.mode, focal::ContextMode::Dmip);
    // Yaw 33 deg: the eye left the default anterior view (-y) towards +x.
    const focal::dvec3 dir3 = restored.camera.eyeMm - restored.camera.targetMm;
    EXPECT_NEAR(std::atan2(dir3.x, -dir3.y) * 180.0 / 3.14159265358979323846, 33.0, 1e-6);
    EXPECT_TRUE(std::filesystem::is_empty(dir / "state")) << "a clean exit leaves no autosave";
}

}  // namespace
