// Slice navigator controls (paper §6): window/level presets (docs/GUI.md) and
// sliders, slice indices per view, the 3D cursor in mm. W/L drags are logarithmic in the width.
// METHOD: §0 (the cursor is a world point, LPS mm).
#include <imgui.h>

#include <algorithm>

#include "app/core/window_presets.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"

namespace focal::app {

bool drawSlicePanel(AppState& state) {
    bool changed = false;
    if (!state.hasVolume()) {
        ImGui::TextDisabled("no volume");
        return false;
    }
    WindowLevel& w = state.edit.window;
    for (std::size_t i = 0; i < kWindowPresets.size(); ++i) {
        if (i > 0) {
            ImGui::SameLine();
        }
        const WindowPreset& p = kWindowPresets[i];
        if (ImGui::Button(p.name)) {
            w = p.window;
            changed = true;
        }
        char tip[96];
        std::snprintf(tip, sizeof tip, "W %.0f / L %.0f HU", p.window.width, p.window.level);
        itemTooltip(tip);
    }
    ImGui::SameLine();
    if (ImGui::Button("auto")) {
        w = defaultWindow(*state.data.volume, state.data.histogram);
        changed = true;
    }
    itemTooltip(
        "The header's window, or when it is missing / 0 / 0 the 1st..99th percentile of the "
        "voxels above the lowest 2 % of the value range.");
    double width = w.width;
    double level = w.level;
    const double range =
        std::max(1.0, double(state.data.volume->maxValue() - state.data.volume->minValue()));
    const double minWidth = 1.0;
    const double maxWidth = 2.0 * range;
    const double minLevel = double(state.data.volume->minValue());
    const double maxLevel = double(state.data.volume->maxValue());
    if (ImGui::SliderScalar("width", ImGuiDataType_Double, &width, &minWidth, &maxWidth, "%.0f",
                            ImGuiSliderFlags_Logarithmic)) {
        w.width = std::max(width, 1e-3);
        changed = true;
    }
    itemTooltip("Window width in the volume's value unit (HU for CT). Display only.");
    if (ImGui::SliderScalar("level", ImGuiDataType_Double, &level, &minLevel, &maxLevel, "%.0f")) {
        w.level = level;
        changed = true;
    }
    itemTooltip("Window centre in the volume's value unit (HU for CT). Display only.");

    const Volume& volume = *state.data.volume;
    for (SliceView v : kSliceViews) {
        const SliceAxes axes = sliceAxes(volume.geometry(), v);
        int s = state.sliceState(v).slice;
        if (ImGui::SliderInt(toString(v), &s, 0, axes.sliceCount - 1)) {
            state.sliceState(v).slice = s;
        }
    }
    double c[3] = {state.edit.cursorWorldMm.x, state.edit.cursorWorldMm.y,
                   state.edit.cursorWorldMm.z};
    if (ImGui::InputScalarN("cursor mm", ImGuiDataType_Double, c, 3, nullptr, nullptr, "%.1f",
                            ImGuiInputTextFlags_EnterReturnsTrue)) {
        setCursor(state, dvec3(c[0], c[1], c[2]));
        changed = true;
    }
    itemTooltip(
        "The 3D cursor in world mm (patient LPS frame, METHOD §0). Click a slice to set it; the "
        "other views follow.");
    if (ImGui::SmallButton("cursor to centre")) {
        setCursor(state, volume.centreWorld());
        changed = true;
    }
    return changed;
}

}  // namespace focal::app
