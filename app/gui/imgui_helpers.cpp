// ImGui helpers (tooltips, help markers, shadowed overlay text).
// METHOD: none (presentation).
// Tooltips wrap at 35 em so long METHOD notes stay readable; shadows are offset by 1 px.
#include "app/gui/imgui_helpers.h"

namespace focal::app {

void itemTooltip(const char* text) {
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
        ImGui::BeginTooltip();
        ImGui::PushTextWrapPos(ImGui::GetFontSize() * 35.0f);
        ImGui::TextUnformatted(text);
        ImGui::PopTextWrapPos();
        ImGui::EndTooltip();
    }
}

void helpMarker(const char* text) {
    ImGui::SameLine();
    ImGui::TextDisabled("(?)");
    itemTooltip(text);
}

void shadowText(ImDrawList* draw, ImVec2 pos, ImU32 colour, const char* text) {
    draw->AddText(ImVec2(pos.x + 1.0f, pos.y + 1.0f), IM_COL32(0, 0, 0, 255), text);
    draw->AddText(pos, colour, text);
}

}  // namespace focal::app
