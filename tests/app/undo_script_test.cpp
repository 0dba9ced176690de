// Undo/redo of parameter edits, script parsing and `set` keys (docs/GUI.md).
// One settled drag is one undo step; redo is dropped by a new edit; errors name file and line.
// METHOD: none.
#include <gtest/gtest.h>

#include "app/core/script.h"
#include "app/core/settings_keys.h"
#include "app/core/undo_history.h"

namespace focal::app {
namespace {

TEST(UndoHistory, OneSettledEditIsOneStep) {
    UndoHistory<int> h;
    int live = 1;
    h.reset(live);
    // A drag: changes over several frames while the widget is active.
    for (int v = 2; v <= 5; ++v) {
        live = v;
        EXPECT_FALSE(h.update(live, true, false));
    }
    EXPECT_TRUE(h.update(live, false, true));
    EXPECT_EQ(h.undoDepth(), 1u);
    live = 9;
    h.update(live, true, true);
    EXPECT_TRUE(h.undo(live));
    EXPECT_EQ(live, 5);
    EXPECT_TRUE(h.undo(live));
    EXPECT_EQ(live, 1);
    EXPECT_FALSE(h.undo(live));
    EXPECT_TRUE(h.redo(live));
    EXPECT_EQ(live, 5);
    // A new edit drops the redo branch.
    live = 7;
    h.update(live, true, true);
    EXPECT_FALSE(h.canRedo());
    EXPECT_FALSE(h.redo(live));
    EXPECT_EQ(live, 7);
    EXPECT_TRUE(h.undo(live));
    EXPECT_EQ(live, 5);
}

TEST(UndoHistory, UndoDuringAnUnsettledEditReturnsToTheStateBeforeIt) {
    UndoHistory<int> h;
    int live = 3;
    h.reset(live);
    live = 4;
    h.update(live, true, false);
    EXPECT_TRUE(h.canUndo());
    EXPECT_TRUE(h.undo(live));
    EXPECT_EQ(live, 3);
}

TEST(UndoHistory, IsBounded) {
    UndoHistory<int> h(4);
    int live = 0;
    h.reset(live);
    for (int v = 1; v <= 10; ++v) {
        live = v;
        h.update(live, true, true);
    }
    EXPECT_EQ(h.undoDepth(), 4u);
    while (h.undo(live)) {
    }
    EXPECT_EQ(live, 6);
}

TEST(Script, ParsesEveryStep) {
    const auto steps = parseScript(
        "# comment\n"
        "load /data/my volume.nrrd\n"
        "set window liver\n"
        "slice coronal 12   # trailing comment\n"
        "click-slice axial 0.25 0.75\n"
        "place-focal-at-cursor\n"
        "move-focal 40 -2.5\n"
        "context-off\n"
        "frames 3\n"
        "screenshot out dir/a.png\n",
        "t.focal");
    ASSERT_EQ(steps.size(), 9u);
    EXPECT_EQ(steps[0].op, ScriptOp::Load);
    EXPECT_EQ(steps[0].text, "/data/my volume.nrrd");
    EXPECT_EQ(steps[1].key, "window");
    EXPECT_EQ(steps[1].text, "liver");
    EXPECT_EQ(steps[2].view, SliceView::Coronal);
    EXPECT_EQ(steps[2].count, 12);
    EXPECT_EQ(steps[2].line, 4);
    EXPECT_EQ(steps[3].op, ScriptOp::ClickSlice);
    EXPECT_DOUBLE_EQ(steps[3].a, 0.25);
    EXPECT_DOUBLE_EQ(steps[3].b, 0.75);
    EXPECT_EQ(steps[4].op, ScriptOp::PlaceFocalAtCursor);
    EXPECT_DOUBLE_EQ(steps[5].b, -2.5);
    EXPECT_EQ(steps[6].op, ScriptOp::ContextOff);
    EXPECT_EQ(steps[7].count, 3);
    EXPECT_EQ(steps[8].text, "out dir/a.png");
}

TEST(Script, ParsesExportSteps) {
    const auto steps = parseScript(
        "export out/view.png\nturntable 12 out/turn\nload-preset presets/liver-dvr.json\n"
        "compare presets/liver-off.json out/ab\n",
        "t.focal");
    ASSERT_EQ(steps.size(), 4u);
    EXPECT_EQ(steps[0].op, ScriptOp::ExportView);
    EXPECT_EQ(steps[0].text, "out/view.png");
    EXPECT_EQ(steps[1].op, ScriptOp::Turntable);
    EXPECT_EQ(steps[1].count, 12);
    EXPECT_EQ(steps[1].text, "out/turn");
    EXPECT_EQ(steps[2].op, ScriptOp::LoadPreset);
    EXPECT_EQ(steps[3].op, ScriptOp::Compare);
    EXPECT_EQ(steps[3].text, "presets/liver-off.json");
    EXPECT_EQ(steps[3].key, "out/ab");
}

TEST(Script, ErrorsNameFileAndLine) {
    auto expectError = [](const char* text, const char* fragment) {
        try {
            parseScript(text, "s.focal");
            FAIL() << "no error for " << text;
        } catch (const ScriptError& e) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    expectError("\nslice top 3\n", "s.focal:2: unknown view `top`");
    expectError("slice axial 2.5\n", "s.focal:1: `2.5` is not an integer");
    expectError("click-slice axial 1.5 0\n", "in [0, 1]");
    expectError("move-focal 1\n", "expected `move-focal DX DY`");
    expectError("frames nan\n", "not a finite number");
    expectError("turntable 0 out\n", "turntable N needs 1 <= N <= 3600");
    expectError("export\n", "expected `export PNG`");
    expectError("fly away\n", "unknown step `fly`");
    EXPECT_THROW(loadScript("/nonexistent/dir/x.focal"), ScriptError);
}

TEST(SettingKeys, WindowAndCameraKeys) {
    AppState s;
    EXPECT_EQ(applySetting(s, "window", "bone"), "");
    EXPECT_EQ(s.edit.window, (WindowLevel{2000.0, 500.0}));
    EXPECT_EQ(applySetting(s, "window", "350 45"), "");
    EXPECT_EQ(s.edit.window, (WindowLevel{350.0, 45.0}));
    EXPECT_NE(applySetting(s, "window", "-5 45"), "");
    EXPECT_NE(applySetting(s, "window.width", "abc"), "");
    EXPECT_EQ(applySetting(s, "window.level", "-600"), "");
    EXPECT_EQ(s.edit.window.level, -600.0);
    EXPECT_EQ(applySetting(s, "camera.projection", "orthographic"), "");
    EXPECT_TRUE(s.orbit.pose().orthographic);
    EXPECT_EQ(applySetting(s, "camera.view", "left"), "");
    EXPECT_NEAR(s.orbit.pose().eyeMm().x, s.orbit.pose().distanceMm, 1e-9);
    const std::string unknown = applySetting(s, "no.such", "1");
    EXPECT_NE(unknown.find("unknown setting `no.such`"), std::string::npos);
    EXPECT_NE(unknown.find("window.width"), std::string::npos);
}

TEST(SettingKeys, UnknownKeySuggestsTheNearestKey) {
    AppState s;
    const std::string typo = applySetting(s, "camera.projecton", "orthographic");
    EXPECT_NE(typo.find("unknown setting `camera.projecton`, did you mean camera.projection?"),
              std::string::npos)
        << typo;
    EXPECT_FALSE(s.orbit.pose().orthographic);
    EXPECT_EQ(applySetting(s, "no.such", "1").find("did you mean"), std::string::npos);
}

TEST(SettingKeys, EveryKnownKeyIsAccepted) {
    for (const std::string& key : settingKeys()) {
        AppState s;
        EXPECT_EQ(applySetting(s, key, "x").find("unknown setting"), std::string::npos) << key;
    }
}

}  // namespace
}  // namespace focal::app
