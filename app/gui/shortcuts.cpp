// Keyboard shortcuts of the workbench (F1 help, F11 / Ctrl+P presentation, Ctrl+Z / Ctrl+Y undo,
// Ctrl+S screenshot, Ctrl+E export, R reset, O projection, 1..6 standard views; docs/GUI.md).
// METHOD: none. ImGui 1.86: io.KeysDown is indexed by GLFW key codes; none fire while typing.
#include <imgui.h>

#include <string>

#include "app/gui/workbench_state.h"

namespace focal::app {

void handleShortcuts(Workbench& wb) {
    const ImGuiIO& io = ImGui::GetIO();
    if (io.WantCaptureKeyboard) {
        return;
    }
    AppState& st = wb.state;
    auto pressed = [](int key) { return ImGui::IsKeyPressed(key, false); };
    if (pressed(GLFW_KEY_F1)) {
        st.ui.showHelp = !st.ui.showHelp;
    }
    if (pressed(GLFW_KEY_F11) || (io.KeyCtrl && pressed(GLFW_KEY_P))) {
        st.ui.presentation = !st.ui.presentation;
    }
    if (pressed(GLFW_KEY_ESCAPE)) {
        st.ui.presentation = false;
    }
    if (io.KeyCtrl && pressed(GLFW_KEY_Z) && !io.KeyShift) {
        wb.undo.undo(st.edit);
        setCursor(st, st.edit.cursorWorldMm);
        ++st.sceneVersion;
    }
    if (io.KeyCtrl && (pressed(GLFW_KEY_Y) || (io.KeyShift && pressed(GLFW_KEY_Z)))) {
        wb.undo.redo(st.edit);
        setCursor(st, st.edit.cursorWorldMm);
        ++st.sceneVersion;
    }
    if (io.KeyCtrl && pressed(GLFW_KEY_S)) {
        wb.pendingShot = "focal-screenshot-" + std::to_string(++wb.screenshotCounter) + ".png";
        wb.shotCountdown = 1;
    }
    if (io.KeyCtrl && pressed(GLFW_KEY_E)) {
        wb.pendingExport = "focal-view-" + std::to_string(++wb.screenshotCounter) + ".png";
    }
    if (io.KeyCtrl) {
        return;
    }
    if (pressed(GLFW_KEY_R) && st.hasVolume()) {
        st.orbit.reset(st.data.volume->centreWorld(), st.data.volume->boundingRadiusMm());
    }
    if (pressed(GLFW_KEY_O)) {
        st.orbit.pose().orthographic = !st.orbit.pose().orthographic;
    }
    const StandardView views[] = {StandardView::Anterior, StandardView::Posterior,
                                  StandardView::Left,     StandardView::Right,
                                  StandardView::Superior, StandardView::Inferior};
    for (int i = 0; i < 6; ++i) {
        if (pressed(GLFW_KEY_1 + i)) {
            st.orbit.setStandardView(views[i]);
        }
    }
}

}  // namespace focal::app
