// Window/level presets of the slice navigator (paper §6), in HU (the volume's value unit).
// The values are the ones docs/GUI.md lists; "auto" means renderer/slice_sampler's defaultWindow.
// METHOD: none (display only; slices never feed the renderer).
#pragma once

#include <array>
#include <string_view>

#include "renderer/sampling/slice_sampler.h"

namespace focal::app {

struct WindowPreset {
    const char* name;
    WindowLevel window;
};

inline constexpr std::array<WindowPreset, 4> kWindowPresets{{
    {"abdomen", {400.0, 40.0}},
    {"liver", {150.0, 60.0}},
    {"bone", {2000.0, 500.0}},
    {"lung", {1500.0, -600.0}},
}};

// nullptr when the name is not a preset.
inline const WindowPreset* findWindowPreset(std::string_view name) {
    for (const WindowPreset& p : kWindowPresets) {
        if (name == p.name) {
            return &p;
        }
    }
    return nullptr;
}

}  // namespace focal::app
