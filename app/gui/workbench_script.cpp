// The script runner: one step of a `--script` file a frame, waiting for loads, screenshots,
// exports and comparisons (docs/GUI.md, "Script steps"). METHOD: none.
// A step that fails prints FILE:LINE and the problem and sets exit code 1.
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include "app/core/session.h"
#include "app/core/settings_keys.h"
#include "app/core/slice_view_math.h"
#include "app/gui/workbench_state.h"

namespace focal::app {

void runScriptStep(Workbench& wb) {
    if (wb.waitingForLoad || wb.loader.running() || !wb.startupLoadDone || labelLoadPending(wb)) {
        return;
    }
    if (wb.waitFrames > 0) {
        --wb.waitFrames;
        return;
    }
    if (!wb.pendingShot.empty() || !wb.pendingExport.empty() || wb.turntableFrames > 0 ||
        wb.abScriptWaiting) {
        return;  // the screenshot / export / comparison of the previous step is still running
    }
    if (wb.nextStep >= wb.script.size()) {
        return;
    }
    const ScriptStep& step = wb.script[wb.nextStep++];
    const std::string where = wb.options.scriptFile + ":" + std::to_string(step.line) + ": ";
    AppState& st = wb.state;
    wb.waitFrames = 1;
    switch (step.op) {
        case ScriptOp::Load:
            startLoad(wb, step.text, io::LoadOptions{});
            wb.waitingForLoad = true;
            break;
        case ScriptOp::Set: {
            const std::string error = applySetting(st, step.key, step.text);
            if (!error.empty()) {
                fail(wb, 1, where + error);
            }
            wb.editedThisFrame = true;
            break;
        }
        case ScriptOp::Slice:
        case ScriptOp::ClickSlice:
        case ScriptOp::RulerPoint: {
            if (!st.hasVolume()) {
                fail(wb, 1, where + "no volume is loaded");
                break;
            }
            const SliceAxes axes = sliceAxes(st.data.volume->geometry(), step.view);
            if (step.op == ScriptOp::Slice) {
                if (step.count < 0 || step.count >= axes.sliceCount) {
                    fail(wb, 1,
                         where + "slice " + std::to_string(step.count) + " is outside 0.." +
                             std::to_string(axes.sliceCount - 1) + " of the " +
                             toString(step.view) + " view");
                    break;
                }
                st.sliceState(step.view).slice = step.count;
            } else if (step.op == ScriptOp::RulerPoint) {
                const int slice = st.sliceState(step.view).slice;
                placeRulerPoint(
                    st.ruler, st.measurements,
                    worldFromImageFraction(*st.data.volume, axes, slice, step.a, step.b));
            } else {
                const int slice = st.sliceState(step.view).slice;
                setCursor(st, worldFromImageFraction(*st.data.volume, axes, slice, step.a, step.b));
                wb.editedThisFrame = true;
            }
            break;
        }
        case ScriptOp::PlaceFocalAtCursor:
            placeFocalAtCursor(st);
            wb.editedThisFrame = true;
            break;
        case ScriptOp::MoveFocal:
            if (!wb.viewportReport.drawn) {
                fail(wb, 1, where + "the 3D view is not shown (presentation of slices only?)");
                break;
            }
            {
                // Script motions are framebuffer pixels of the 3D view; the view works in points.
                const dvec2 d = pointsFromPixels(wb.scale, dvec2(step.a, step.b));
                moveFocalOnScreen(st, d.x, d.y, wb.viewportReport.panel.h);
            }
            wb.editedThisFrame = true;
            wb.latencyArmed = true;
            wb.latencyT0 = glfwGetTime();
            break;
        case ScriptOp::ContextOff:
            st.edit.scene.settings.context.mode = ContextMode::Off;
            ++st.sceneVersion;
            wb.editedThisFrame = true;
            break;
        case ScriptOp::Screenshot:
            wb.pendingShot = step.text;
            wb.shotCountdown = 2;
            break;
        case ScriptOp::Frames:
            wb.waitFrames = step.count;
            break;
        case ScriptOp::ExportView:
            wb.pendingExport = step.text;
            break;
        case ScriptOp::WaitFor: {
            std::error_code ec;
            if (!std::filesystem::exists(step.text, ec)) {
                if (wb.waitForStartS == 0.0) {
                    wb.waitForStartS = glfwGetTime();
                } else if (glfwGetTime() - wb.waitForStartS > 120.0) {
                    fail(wb, 1, where + "waited 120 s for " + step.text);
                    break;
                }
                --wb.nextStep;  // try again next frame; events keep being processed
                wb.waitFrames = 0;
                break;
            }
            wb.waitForStartS = 0.0;
            break;
        }
        case ScriptOp::Turntable:
            wb.turntableFrames = step.count;
            wb.turntableIndex = 0;
            wb.turntableDir = step.text;
            wb.turntableStartYaw = st.orbit.pose().yawRad;
            break;
        case ScriptOp::LoadPreset: {
            std::string warnings;
            const double aspect = wb.viewportReport.panel.h > 0
                                      ? wb.viewportReport.panel.w / wb.viewportReport.panel.h
                                      : 1.0;
            const std::string error = loadPresetFile(st, step.text, aspect, warnings);
            if (!error.empty()) {
                fail(wb, 1, where + error);
            } else if (!warnings.empty()) {
                std::fprintf(stderr, "focal: warning: %s\n", warnings.c_str());
            }
            wb.editedThisFrame = true;
            break;
        }
        case ScriptOp::Compare: {
            AppState b = st;  // B: the preset applied to a copy; the camera stays A's
            std::string warnings;
            const std::string error = loadPresetFile(b, step.text, 1.0, warnings);
            if (!error.empty()) {
                fail(wb, 1, where + error);
                break;
            }
            wb.abUi.b = b.edit.scene;
            wb.abUi.haveB = true;
            wb.abUi.bName = std::filesystem::path(step.text).filename().string();
            wb.abUi.open = true;
            wb.abUi.requested = true;
            wb.abScriptPrefix = step.key;
            wb.abScriptWaiting = true;
            break;
        }
    }
}

bool scriptFinished(const Workbench& wb) {
    return wb.nextStep >= wb.script.size() && !wb.waitingForLoad && wb.pendingShot.empty() &&
           wb.pendingExport.empty() && wb.turntableFrames == 0 && !wb.abScriptWaiting &&
           wb.waitFrames == 0 && !wb.loader.running() && !labelLoadPending(wb);
}

}  // namespace focal::app
