// Small ImGui helpers shared by the panels: tooltips naming unit and METHOD section, a "(?)"
// marker, an enum combo, colours of the overlays. ImGui 1.86 API only (no Shortcut, no
// AddKeyEvent). METHOD: none (presentation).
#pragma once

#include <imgui.h>

#include <initializer_list>
#include <string>

#include "renderer/core/math.h"

namespace focal::app {

// Colours of things drawn over the views (ABGR via IM_COL32).
inline constexpr ImU32 kCursorColour = IM_COL32(255, 220, 0, 255);
inline constexpr ImU32 kLabelColour = IM_COL32(120, 200, 255, 255);
inline constexpr ImU32 kFocalColour = IM_COL32(255, 80, 200, 255);
inline constexpr ImU32 kRulerColour = IM_COL32(90, 255, 170, 255);
// Linear RGB behind the 3D view's premultiplied image (also the sidecar's image.background).
inline const vec3 kViewBackground{0.03f, 0.03f, 0.05f};

// Tooltip for the last item when hovered: `text` should name the unit and the METHOD section.
void itemTooltip(const char* text);
// A greyed "(?)" on the same line with a tooltip.
void helpMarker(const char* text);
// Text with a dark shadow, readable on any image.
void shadowText(ImDrawList* draw, ImVec2 pos, ImU32 colour, const char* text);

// A combo over `values`, each named by toString (so a new enum value shows up without UI
// changes); true when the user picked another one.
template <typename E>
bool enumCombo(const char* label, E& value, std::initializer_list<E> values) {
    bool changed = false;
    const std::string current(toString(value));
    if (ImGui::BeginCombo(label, current.c_str())) {
        for (E v : values) {
            const std::string name(toString(v));
            if (ImGui::Selectable(name.c_str(), v == value)) {
                value = v;
                changed = true;
            }
        }
        ImGui::EndCombo();
    }
    return changed;
}

}  // namespace focal::app
