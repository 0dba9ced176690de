// The Measurements panel and the ruler overlay (docs/GUI.md, "Measurements"): the placing toggle,
// each ruler's name, length and two points in mm, delete; the line and its length on the views.
// METHOD §0: points are world mm (LPS); lengths are world distances.
#include <imgui.h>

#include <cstdio>
#include <cstring>

#include "app/core/measurement.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"

namespace focal::app {

bool drawMeasurementsPanel(AppState& state) {
    if (!state.hasVolume()) {
        ImGui::TextDisabled("no volume");
        return false;
    }
    bool changed = false;
    bool placing = state.ruler.active;
    if (ImGui::Checkbox("place ruler", &placing)) {
        state.ruler.active = placing;
        state.ruler.firstMm.reset();
    }
    itemTooltip(
        "On: two left clicks on a slice view, or on the 3D view's first-hit surface, place a "
        "ruler; its length is the world distance of the two points in mm (METHOD §0). Slice "
        "clicks do not move the cursor while this is on.");
    if (state.ruler.firstMm) {
        ImGui::SameLine();
        ImGui::TextDisabled("click the second point");
    }
    if (state.measurements.empty()) {
        ImGui::TextDisabled("no measurements");
        return changed;
    }
    std::optional<std::size_t> erase;
    const ImGuiTableFlags flags =
        ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_SizingFixedFit;
    if (ImGui::BeginTable("##measurements", 4, flags)) {
        ImGui::TableSetupColumn("name", ImGuiTableColumnFlags_WidthStretch);
        ImGui::TableSetupColumn("mm");
        ImGui::TableSetupColumn("points (LPS mm)");
        ImGui::TableSetupColumn("");
        ImGui::TableHeadersRow();
        for (std::size_t i = 0; i < state.measurements.size(); ++i) {
            Measurement& m = state.measurements[i];
            ImGui::PushID(int(i));
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            char name[64];
            std::snprintf(name, sizeof name, "%s", m.name.c_str());
            ImGui::SetNextItemWidth(-1.0f);
            if (ImGui::InputText("##name", name, sizeof name)) {
                m.name = name;
                changed = true;
            }
            ImGui::TableNextColumn();
            ImGui::Text("%.2f", lengthMm(m));
            ImGui::TableNextColumn();
            ImGui::Text("A %.1f, %.1f, %.1f", m.aMm.x, m.aMm.y, m.aMm.z);
            ImGui::Text("B %.1f, %.1f, %.1f", m.bMm.x, m.bMm.y, m.bMm.z);
            ImGui::TableNextColumn();
            if (ImGui::SmallButton("delete")) {
                erase = i;
            }
            ImGui::PopID();
        }
        ImGui::EndTable();
    }
    if (erase) {
        state.measurements.erase(state.measurements.begin() + std::ptrdiff_t(*erase));
        changed = true;
    }
    return changed;
}

void drawRulerOverlay(ImDrawList* draw, ImVec2 a, ImVec2 b, const char* label, float uiScale) {
    const float r = 3.0f * uiScale;
    draw->AddLine(a, b, kRulerColour, 1.5f * uiScale);
    draw->AddCircleFilled(a, r, kRulerColour);
    draw->AddCircleFilled(b, r, kRulerColour);
    if (label != nullptr && label[0] != '\0') {
        // Beside the midpoint, off the line.
        const ImVec2 mid(0.5f * (a.x + b.x) + 6.0f * uiScale, 0.5f * (a.y + b.y) + 2.0f * uiScale);
        shadowText(draw, mid, kRulerColour, label);
    }
}

}  // namespace focal::app
