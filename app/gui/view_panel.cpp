// Camera panel (docs/GUI.md): perspective/orthographic, field of view, the six standard patient
// views and reset. Angles shown in degrees, stored in radians (app/core/orbit_controller).
// METHOD §1: rays through pixel centres from this camera.
#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"
#include "renderer/focal/focal_framing.h"

namespace focal::app {

bool drawViewPanel(AppState& state) {
    bool changed = false;
    // The renderer of the 3D view (docs/GL.md): not a rendering setting, so it is no part of
    // presets or undo; the status line after the frame time says what drew the frame.
    int backend = static_cast<int>(state.ui.renderBackend);
    const char* backends[] = {"auto", "cpu", "gl"};
    // Renderer, adaptive quality and its target on one row, so the panels below keep their place.
    ImGui::SetNextItemWidth(ImGui::GetFontSize() * 4.0f);
    if (ImGui::Combo("renderer", &backend, backends, 3)) {
        state.ui.renderBackend = static_cast<RenderBackend>(backend);
    }
    itemTooltip(
        "auto: the OpenGL backend on a hardware GPU, else the CPU renderer; gl: OpenGL even in "
        "software (llvmpipe is slower than the CPU here); cpu: the reference renderer.");
    // Adaptive quality (app/core/adaptive_quality.h): like the renderer, a property of this
    // machine, not of the picture, so no part of presets or undo.
    ImGui::SameLine();
    ImGui::Checkbox("adaptive", &state.ui.adaptiveQuality);
    itemTooltip(
        "While you drag (the 3D view, a slider, a TF point) render one coarser level, the finest "
        "predicted to hold the target frame rate; full quality follows when you let go.");
    ImGui::SameLine();
    ImGui::BeginDisabled(!state.ui.adaptiveQuality);
    ImGui::SetNextItemWidth(-1.0f);
    ImGui::SliderInt("##target fps", &state.ui.targetFps, 5, 240, "%d fps",
                     ImGuiSliderFlags_AlwaysClamp);
    ImGui::EndDisabled();
    itemTooltip("The frame rate adaptive quality holds while you drag (5-240 frames/s).");
    OrbitPose& pose = state.orbit.pose();
    int projection = pose.orthographic ? 1 : 0;
    changed |= ImGui::RadioButton("perspective", &projection, 0);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("orthographic", &projection, 1);
    pose.orthographic = projection == 1;
    itemTooltip("Projection of the 3D view (METHOD §1: t from the eye or from the near plane). O");
    float fovDeg = float(pose.fovYRad * 180.0 / 3.14159265358979323846);
    if (ImGui::SliderFloat("fov", &fovDeg, 5.0f, 90.0f, "%.0f deg")) {
        pose.fovYRad = double(fovDeg) * 3.14159265358979323846 / 180.0;
        changed = true;
    }
    itemTooltip("Vertical field of view, degrees (perspective); orthographic height follows it.");
    const StandardView views[] = {StandardView::Anterior, StandardView::Posterior,
                                  StandardView::Left,     StandardView::Right,
                                  StandardView::Superior, StandardView::Inferior};
    const char* keys[] = {"1", "2", "3", "4", "5", "6"};
    for (int i = 0; i < 6; ++i) {
        if (i % 3 != 0) {
            ImGui::SameLine();
        }
        if (ImGui::Button(toString(views[i]), ImVec2(90.0f * state.ui.uiScale, 0))) {
            state.orbit.setStandardView(views[i]);
            changed = true;
        }
        char tip[64];
        std::snprintf(tip, sizeof tip, "View from the patient's %s side. Key %s",
                      toString(views[i]), keys[i]);
        itemTooltip(tip);
    }
    if (ImGui::Button("Reset view") && state.hasVolume()) {
        state.orbit.reset(state.data.volume->centreWorld(), state.data.volume->boundingRadiusMm());
        changed = true;
    }
    itemTooltip("Frame the whole volume from the anterior side. R");
    ImGui::SameLine();
    if (ImGui::Button("Frame focal region") && state.hasVolume()) {
        // frameFocalShape: the shape's screen bound at 80 % of the view, view direction kept.
        const int w = std::max(1, state.ui.viewportWidthPx);
        const int h = std::max(1, state.ui.viewportHeightPx);
        pose = orbitPoseFromCamera(frameFocalShape(pose.toCamera(), state.edit.scene.focal, w, h));
        changed = true;
    }
    itemTooltip(
        "Centre the view on the focal region with its outline at 80 % of the view "
        "(the view direction is kept).");
    ImGui::Text("distance %.0f mm", pose.distanceMm);
    return changed;
}

void drawHelpWindow(AppState& state) {
    if (!state.ui.showHelp) {
        return;
    }
    ImGui::SetNextWindowSize(ImVec2(430.0f * state.ui.uiScale, 0), ImGuiCond_Appearing);
    if (ImGui::Begin("Help: shortcuts and mouse", &state.ui.showHelp)) {
        const char* rows[][2] = {
            {"F1", "this help"},
            {"Ctrl+Z / Ctrl+Y", "undo / redo a parameter edit"},
            {"F11 or Ctrl+P", "presentation mode (panels hidden)"},
            {"R", "reset the 3D view"},
            {"1..6", "anterior, posterior, left, right, superior, inferior view"},
            {"O", "perspective / orthographic"},
            {"Ctrl+S", "screenshot (focal-screenshot-N.png in the working folder)"},
            {"slice: wheel", "next / previous slice"},
            {"slice: Ctrl+wheel", "zoom"},
            {"slice: left drag", "place the cross cursor (sets the 3D cursor)"},
            {"slice: right drag", "window (x) / level (y)"},
            {"slice: middle drag", "pan"},
            {"3D: left drag", "orbit"},
            {"3D: right / middle drag", "pan"},
            {"3D: wheel", "zoom"},
            {"3D: Shift+left drag", "move the focal region parallel to the screen"},
            {"3D: Shift+wheel", "resize the focal region (x1.1 per notch)"},
            {"3D: drag a magenta square", "resize the focal region along that axis"},
            {"Ctrl+E", "export the 3D view: PNG + session JSON for `focal render`"},
            {"TF: double-click / right-click", "add / remove a control point"},
            {"TF: right drag or Ctrl+drag", "shift (x) and widen (y) the whole TF"},
        };
        if (ImGui::BeginTable("##keys", 2, ImGuiTableFlags_RowBg)) {
            for (const auto& row : rows) {
                ImGui::TableNextRow();
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(row[0]);
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(row[1]);
            }
            ImGui::EndTable();
        }
        ImGui::TextWrapped(
            "Slices follow the radiological convention: patient left is on the screen's right in "
            "the axial and coronal views. The letters at the view edges name the patient "
            "direction (L/R, A/P, S/I) computed from the volume's direction matrix.");
    }
    ImGui::End();
}

}  // namespace focal::app
