// High-DPI scaling of the workbench (docs/GUI.md), pure and unit-tested: from GLFW's window
// size (screen coordinates = ImGui points), framebuffer size (pixels) and monitor content scale,
// the scale of style and fonts, the pixel size of images and the point <-> pixel conversion.
#pragma once

#include <optional>
#include <string>

#include "renderer/core/math.h"

namespace focal::app {

using glm::dvec2;
using glm::ivec2;

struct UiScale {
    // Multiplier of ImGui's style sizes and font size, in points. Where points are pixels (X11,
    // Windows) it is the monitor's content scale; where the system already maps a point to
    // several pixels (macOS, Wayland) it is the content scale divided by that mapping, so the
    // UI is not enlarged twice.
    float ui = 1.0f;
    // Framebuffer pixels per point (framebuffer size / window size), per axis.
    dvec2 pixelsPerPoint{1.0};
    // True when points are pixels: the window itself must grow with the UI scale.
    bool pointsArePixels() const { return pixelsPerPoint.x == 1.0 && pixelsPerPoint.y == 1.0; }
};

inline constexpr float kMinUiScale = 1.0f;  // a content scale below 1 keeps ImGui's sizes
inline constexpr float kMaxUiScale = 4.0f;

// contentScale: glfwGetWindowContentScale's x. overrideScale > 0 (FOCAL_UI_SCALE) is the UI
// scale itself, clamped to [0.5, kMaxUiScale]. A zero window or framebuffer size (minimised)
// counts as one pixel per point.
UiScale computeUiScale(ivec2 windowSize, ivec2 framebufferSize, float contentScale,
                       float overrideScale = 0.0f);

// The framebuffer pixel size of an image that covers sizePoints (rounded, at least 1 x 1): the
// 3D view renders at this size, so it is sharp on any monitor.
ivec2 pixelSizeOf(const UiScale& scale, dvec2 sizePoints);
// A motion in framebuffer pixels as points (the unit of ImGui's mouse and of the overlays).
dvec2 pointsFromPixels(const UiScale& scale, dvec2 pixels);

// The window size for a layout designed at logicalSize points: where points are pixels it grows
// with the UI scale (as GLFW_SCALE_TO_MONITOR would), at most to workArea when that is > 0;
// elsewhere the system scales the window and logicalSize is returned. logicalWindowSize is the
// inverse, what the settings file remembers (so a restart does not grow the window again).
ivec2 scaledWindowSize(ivec2 logicalSize, const UiScale& scale, ivec2 workArea);
ivec2 logicalWindowSize(ivec2 windowSize, const UiScale& scale);

// FOCAL_UI_SCALE: null or "" -> nullopt (no override); a number in [0.5, 4] -> it; anything
// else -> nullopt and `error` says why ("FOCAL_UI_SCALE: expected a number in [0.5, 4], ...").
std::optional<float> parseUiScaleOverride(const char* text, std::string& error);

}  // namespace focal::app
