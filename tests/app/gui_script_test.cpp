// Scripted run of the real workbench window under xvfb-run (docs/GUI.md, label gui): runs
// `focal --script`, then checks pixels of its screenshots: the cross cursor where the click put it,
// the window/level preset changing the grey levels, focal drags, high-DPI scale 2 (FOCAL_UI_SCALE).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "tests/app/screenshot.h"
#include "tests/test_util.h"

namespace {

using focal::test::Footprint;
using focal::test::footprint;
using focal::test::Png;
using focal::test::readPng;
using focal::test::Rect;

struct ViewLayout {
    int slice = 0;
    Rect panel, image;
    double cursorX = 0, cursorY = 0;
};

// "view NAME slice K panel x y w h image x y w h cursor x y" lines, "focal-bounds x y w h"
// (stored as the view "focal-bounds", its rect in .panel) and "widget NAME x y w h" (stored as
// "widget NAME", its rect in .panel).
std::map<std::string, ViewLayout> readLayout(const std::string& path) {
    std::map<std::string, ViewLayout> views;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string word, name, tag;
        words >> word;
        ViewLayout v;
        if (word == "focal-bounds") {
            words >> v.panel.x >> v.panel.y >> v.panel.w >> v.panel.h;
            views[word] = v;
            continue;
        }
        if (word == "widget") {
            words >> name >> v.panel.x >> v.panel.y >> v.panel.w >> v.panel.h;
            views["widget " + name] = v;
            continue;
        }
        words >> name >> tag >> v.slice >> tag >> v.panel.x >> v.panel.y >> v.panel.w >>
            v.panel.h >> tag >> v.image.x >> v.image.y >> v.image.w >> v.image.h >> tag >>
            v.cursorX >> v.cursorY;
        views[name] = v;
    }
    return views;
}

bool isCursor(const unsigned char* p) {
    return p[0] > 200 && p[1] > 180 && p[2] < 80;
}

// The column (x) inside `r` with the most cursor-coloured pixels, and the row likewise.
std::pair<int, int> cursorLines(const Png& png, const Rect& r) {
    int bestX = -1, bestXCount = 0, bestY = -1, bestYCount = 0;
    for (int x = int(r.x); x < int(r.x + r.w); ++x) {
        int count = 0;
        for (int y = int(r.y); y < int(r.y + r.h); ++y) {
            count += isCursor(png.at(x, y)) ? 1 : 0;
        }
        if (count > bestXCount) {
            bestXCount = count;
            bestX = x;
        }
    }
    for (int y = int(r.y); y < int(r.y + r.h); ++y) {
        int count = 0;
        for (int x = int(r.x); x < int(r.x + r.w); ++x) {
            count += isCursor(png.at(x, y)) ? 1 : 0;
        }
        if (count > bestYCount) {
            bestYCount = count;
            bestY = y;
        }
    }
    return {bestX, bestY};
}

double meanGrey(const Png& png, const Rect& r) {
    double sum = 0;
    int n = 0;
    for (int y = int(r.y) + 20; y < int(r.y + r.h) - 20; ++y) {
        for (int x = int(r.x) + 4; x < int(r.x + r.w) - 4; ++x) {
            const unsigned char* p = png.at(x, y);
            if (!isCursor(p) && p[0] == p[1] && p[1] == p[2]) {
                sum += p[0];
                ++n;
            }
        }
    }
    return n > 0 ? sum / n : 0.0;
}

TEST(GuiScript, ClickSliceMovesTheCrossCursorAndWindowChangesGrey) {
    focal::test::TempDir dir;
    const std::string a = (dir / "a.png").string();
    const std::string b = (dir / "b.png").string();
    const std::string script = (dir / "run.focal").string();
    {
        std::ofstream s(script);
        s << "load phantom:96x96x24\n"
             "set window abdomen\n"
             "slice axial 12\n"
             "click-slice axial 0.3 0.45\n"
             "frames 2\n"
             "screenshot "
          << a
          << "\n"
             "set window bone\n"
             "click-slice axial 0.75 0.4\n"
             "screenshot "
          << b << "\n";
    }
    const std::string command = std::string("xvfb-run -a -s \"-screen 0 1280x800x24\" ") +
                                FOCAL_BINARY + " phantom:32x32x8 --script " + script + " > " +
                                (dir / "log.txt").string() + " 2>&1";
    const int rc = std::system(command.c_str());
    std::ifstream logFile(dir / "log.txt");
    std::stringstream log;
    log << logFile.rdbuf();
    ASSERT_EQ(rc, 0) << log.str();

    const Png shotA = readPng(a);
    const Png shotB = readPng(b);
    ASSERT_EQ(shotA.w, 1280);
    ASSERT_EQ(shotA.h, 800);
    const auto layoutA = readLayout(a + ".layout.txt");
    const auto layoutB = readLayout(b + ".layout.txt");
    ASSERT_EQ(layoutA.count("axial"), 1u);
    const ViewLayout& axA = layoutA.at("axial");
    const ViewLayout& axB = layoutB.at("axial");
    EXPECT_EQ(axA.slice, 12);

    // The cross cursor's lines are where the clicks were, in pixels of the screenshot.
    const auto [ax, ay] = cursorLines(shotA, axA.panel);
    EXPECT_NEAR(ax, axA.image.x + 0.3 * axA.image.w, 2.0);
    EXPECT_NEAR(ay, axA.image.y + 0.45 * axA.image.h, 2.0);
    const auto [bx, by] = cursorLines(shotB, axB.panel);
    EXPECT_NEAR(bx, axB.image.x + 0.75 * axB.image.w, 2.0);
    EXPECT_NEAR(by, axB.image.y + 0.4 * axB.image.h, 2.0);
    // The click set the 3D cursor: the sagittal view moved to the clicked column (96 voxels,
    // u = 0.3 -> index 28.3 -> 28 with identity direction) and the coronal view to the row
    // (v = 0.45 -> 42.7 -> 43).
    EXPECT_EQ(layoutA.at("sagittal").slice, 28);
    EXPECT_EQ(layoutA.at("coronal").slice, 43);

    // The phantom is visible (soft tissue at abdomen window is mid grey), and the bone window
    // darkens it.
    const double greyA = meanGrey(shotA, axA.image);
    const double greyB = meanGrey(shotB, axB.image);
    EXPECT_GT(greyA, 40.0);
    EXPECT_LT(greyB, greyA - 20.0);
}

std::string runFocal(const focal::test::TempDir& dir, const std::string& scriptText, int& rc) {
    const std::string script = (dir / "run.focal").string();
    std::ofstream(script) << scriptText;
    const std::string logPath = (dir / "log.txt").string();
    const std::string command = std::string("xvfb-run -a -s \"-screen 0 1280x800x24\" ") +
                                FOCAL_BINARY + " phantom:16x16x4 --script " + script + " > " +
                                logPath + " 2>&1";
    rc = std::system(command.c_str());
    std::ifstream logFile(logPath);
    std::stringstream log;
    log << logFile.rdbuf();
    return log.str();
}

TEST(GuiScript, FocalDragMovesTheFootprintAndContextOffLightsOnlyIt) {
    focal::test::TempDir dir;
    const std::string on = (dir / "on.png").string();
    const std::string a = (dir / "a.png").string();
    const std::string b = (dir / "b.png").string();
    int rc = 0;
    const std::string log = runFocal(dir,
                                     "load phantom:64x64x16\n"
                                     "set ui.overlays off\n"
                                     "set focal.size_mm 50\n"
                                     "set focal.tf soft-tissue\n"
                                     "screenshot " +
                                         on +
                                         "\n"
                                         "context-off\n"
                                         "screenshot " +
                                         a +
                                         "\n"
                                         "move-focal 40 0\n"
                                         "screenshot " +
                                         b + "\n",
                                     rc);
    ASSERT_EQ(rc, 0) << log;
    const auto layoutOn = readLayout(on + ".layout.txt");
    const auto layoutA = readLayout(a + ".layout.txt");
    const auto layoutB = readLayout(b + ".layout.txt");
    ASSERT_EQ(layoutA.count("3d"), 1u);
    ASSERT_EQ(layoutA.count("focal-bounds"), 1u);
    const Rect view = layoutA.at("3d").panel;
    const Footprint withContext =
        footprint(readPng(on), layoutOn.at("3d").panel, layoutOn.at("focal-bounds").panel);
    const Footprint fa = footprint(readPng(a), view, layoutA.at("focal-bounds").panel);
    const Footprint fb = footprint(readPng(b), view, layoutB.at("focal-bounds").panel);
    // With the context on, the context lights pixels outside the focal footprint; with it off,
    // none is lit outside, and the footprint is not empty.
    EXPECT_GT(withContext.outside, 100);
    EXPECT_GT(fa.count, 200);
    EXPECT_EQ(fa.outside, 0);
    EXPECT_EQ(fb.outside, 0);
    // A 40-pixel drag moves the lit footprint's centroid by 40 +- 2 px.
    EXPECT_NEAR(fb.cx - fa.cx, 40.0, 2.0);
    EXPECT_NEAR(fb.cy - fa.cy, 0.0, 2.0);
}

// The same script at UI scale 1 (1280 x 800) and, through FOCAL_UI_SCALE=2, at scale 2 on a
// 2560 x 1600 screen: the window, the panels and the widgets are twice as large, the 3D view
// renders at its doubled pixel size, and a 40-pixel focal drag still moves the footprint 40 px.
TEST(GuiScript, UiScaleTwoDoublesTheLayoutAndAFocalDragStillFollows) {
    focal::test::TempDir dir;
    const std::string script = (dir / "dpi.focal").string();
    auto run = [&](const std::string& env, const std::string& screen, const std::string& tag,
                   bool drag) {
        std::ofstream(script) << "load phantom:64x64x16\n"
                                 "set ui.overlays off\n"
                                 "set focal.size_mm 50\n"
                                 "set focal.tf soft-tissue\n"
                                 "context-off\n"
                                 "screenshot "
                              << (dir / (tag + "a.png")).string() << "\n"
                              << (drag ? "move-focal 40 0\nscreenshot " +
                                             (dir / (tag + "b.png")).string() + "\n"
                                       : std::string());
        const std::string logPath = (dir / (tag + "log.txt")).string();
        const std::string command = env + " xvfb-run -a -s \"-screen 0 " + screen + "x24\" " +
                                    FOCAL_BINARY + " phantom:16x16x4 --script " + script + " > " +
                                    logPath + " 2>&1";
        const int rc = std::system(command.c_str());
        std::ifstream logFile(logPath);
        std::stringstream log;
        log << logFile.rdbuf();
        EXPECT_EQ(rc, 0) << log.str();
        return rc == 0;
    };
    ASSERT_TRUE(run("", "1280x800", "s1", false));
    ASSERT_TRUE(run("FOCAL_UI_SCALE=2", "2560x1600", "s2", true));
    const auto l1 = readLayout((dir / "s1a.png.layout.txt").string());
    const auto l2 = readLayout((dir / "s2a.png.layout.txt").string());
    const auto l2b = readLayout((dir / "s2b.png.layout.txt").string());
    const Png one = readPng((dir / "s1a.png").string());
    const Png two = readPng((dir / "s2a.png").string());
    const Png moved = readPng((dir / "s2b.png").string());
    ASSERT_EQ(one.w, 1280);
    ASSERT_EQ(two.w, 2560);  // the window grew with the scale (points are pixels on X11)
    ASSERT_EQ(two.h, 1600);
    for (const char* name :
         {"widget panel:controls", "widget header:Data", "widget load-button", "3d"}) {
        ASSERT_EQ(l1.count(name), 1u) << name;
        ASSERT_EQ(l2.count(name), 1u) << name;
        const Rect& a = l1.at(name).panel;
        const Rect& b = l2.at(name).panel;
        // Fonts are rasterised at 26 px instead of 13: text widths double within a few pixels.
        EXPECT_NEAR(b.w / a.w, 2.0, 0.1) << name << ": " << a.w << " -> " << b.w;
        EXPECT_NEAR(b.h / a.h, 2.0, 0.1) << name << ": " << a.h << " -> " << b.h;
    }
    EXPECT_NEAR(l2.at("widget panel:controls").panel.w, 720.0, 1.0);
    // The 3D view renders at its pixel size: the same scene lights 4 x the pixels.
    const Rect v1 = l1.at("3d").panel;
    const Rect v2 = l2.at("3d").panel;
    const Footprint f1 = footprint(one, v1, l1.at("focal-bounds").panel);
    const Footprint f2 = footprint(two, v2, l2.at("focal-bounds").panel);
    const Footprint f2b = footprint(moved, v2, l2b.at("focal-bounds").panel);
    ASSERT_GT(f1.count, 200);
    EXPECT_NEAR(double(f2.count) / double(f1.count), 4.0, 0.4);
    EXPECT_EQ(f2.outside, 0);
    EXPECT_EQ(f2b.outside, 0);
    // A 40-pixel drag at scale 2 still moves the lit footprint's centroid by 40 +- 2 px.
    EXPECT_NEAR(f2b.cx - f2.cx, 40.0, 2.0);
    EXPECT_NEAR(f2b.cy - f2.cy, 0.0, 2.0);
}

TEST(GuiScript, AFailedLoadIsReportedAndScriptErrorsNameTheLine) {
    focal::test::TempDir dir;
    const std::string script = (dir / "bad.focal").string();
    {
        std::ofstream s(script);
        s << "load " << (dir / "missing.nrrd").string() << "\n";
    }
    const std::string base = std::string("xvfb-run -a -s \"-screen 0 1280x800x24\" ") +
                             FOCAL_BINARY + " phantom:16x16x4 --script ";
    const std::string logPath = (dir / "log.txt").string();
    const int rc = std::system((base + script + " > " + logPath + " 2>&1").c_str());
    std::ifstream logFile(logPath);
    std::stringstream log;
    log << logFile.rdbuf();
    EXPECT_NE(rc, 0);
    EXPECT_NE(log.str().find("missing.nrrd"), std::string::npos) << log.str();

    {
        std::ofstream s(script);
        s << "frames 1\nslice axial 99\n";
    }
    const int rc2 = std::system((base + script + " > " + logPath + " 2>&1").c_str());
    std::ifstream logFile2(logPath);
    std::stringstream log2;
    log2 << logFile2.rdbuf();
    EXPECT_NE(rc2, 0);
    EXPECT_NE(log2.str().find("bad.focal:2: slice 99 is outside 0..3"), std::string::npos)
        << log2.str();
}

}  // namespace
