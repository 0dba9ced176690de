// High-DPI scale (see the header). The UI scale is a ratio of two GLFW facts, so the same code
// is right on X11 (points = pixels, content scale from Xft.dpi) and on systems that scale the
// framebuffer themselves. See docs/GUI.md; METHOD: none (presentation).
#include "app/core/ui_scale.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace focal::app {

UiScale computeUiScale(ivec2 windowSize, ivec2 framebufferSize, float contentScale,
                       float overrideScale) {
    UiScale s;
    for (int a = 0; a < 2; ++a) {
        if (windowSize[a] > 0 && framebufferSize[a] > 0) {
            s.pixelsPerPoint[a] = double(framebufferSize[a]) / double(windowSize[a]);
        }
    }
    if (overrideScale > 0.0f && std::isfinite(overrideScale)) {
        s.ui = std::clamp(overrideScale, 0.5f, kMaxUiScale);
        return s;
    }
    const double perPoint = std::max(s.pixelsPerPoint.x, s.pixelsPerPoint.y);
    const double ui =
        std::isfinite(contentScale) && contentScale > 0.0f ? double(contentScale) / perPoint : 1.0;
    s.ui = std::clamp(float(ui), kMinUiScale, kMaxUiScale);
    return s;
}

ivec2 pixelSizeOf(const UiScale& scale, dvec2 sizePoints) {
    return ivec2(std::max(1, int(std::lround(sizePoints.x * scale.pixelsPerPoint.x))),
                 std::max(1, int(std::lround(sizePoints.y * scale.pixelsPerPoint.y))));
}

dvec2 pointsFromPixels(const UiScale& scale, dvec2 pixels) {
    return pixels / scale.pixelsPerPoint;
}

ivec2 scaledWindowSize(ivec2 logicalSize, const UiScale& scale, ivec2 workArea) {
    if (!scale.pointsArePixels()) {
        return logicalSize;
    }
    ivec2 out(int(std::lround(double(logicalSize.x) * double(scale.ui))),
              int(std::lround(double(logicalSize.y) * double(scale.ui))));
    for (int a = 0; a < 2; ++a) {
        if (workArea[a] > 0) {
            out[a] = std::min(out[a], workArea[a]);
        }
        out[a] = std::max(out[a], 1);
    }
    return out;
}

ivec2 logicalWindowSize(ivec2 windowSize, const UiScale& scale) {
    if (!scale.pointsArePixels()) {
        return windowSize;
    }
    return ivec2(std::max(1, int(std::lround(double(windowSize.x) / double(scale.ui)))),
                 std::max(1, int(std::lround(double(windowSize.y) / double(scale.ui)))));
}

std::optional<float> parseUiScaleOverride(const char* text, std::string& error) {
    error.clear();
    if (text == nullptr || *text == '\0') {
        return std::nullopt;
    }
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end == text || *end != '\0' || !std::isfinite(v) || v < 0.5 || v > double(kMaxUiScale)) {
        error = std::string("FOCAL_UI_SCALE: expected a number in [0.5, 4], got '") + text +
                "' (ignored)";
        return std::nullopt;
    }
    return float(v);
}

}  // namespace focal::app
