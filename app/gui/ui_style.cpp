// The workbench's style and fonts at the current UI scale (app/core/ui_scale.h): style sizes x the
// scale, the font rasterised at its pixel size and shown at 1 / pixels-per-point, so it is sharp.
// METHOD: none. Re-checked every frame: a move to a monitor with another scale re-scales.
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "app/gui/workbench_state.h"

namespace focal::app {

namespace {

// Style sizes x scale.ui; the font is rasterised at its framebuffer pixel size (13 px x UI scale x
// pixels per point, so it stays sharp) and shown at 1 / pixels-per-point (ImGui lays out in
// points). `backendReady`: the GL backend exists and must re-upload the font atlas.
void applyStyle(const UiScale& scale, bool backendReady) {
    ImGui::GetStyle() = ImGuiStyle();  // ScaleAllSizes multiplies: start from the unscaled sizes
    ImGui::StyleColorsDark();
    ImGuiStyle& style = ImGui::GetStyle();
    style.WindowRounding = 0.0f;
    style.FrameRounding = 2.0f;
    style.GrabRounding = 2.0f;
    style.WindowBorderSize = 1.0f;
    style.Colors[ImGuiCol_WindowBg] = ImVec4(0.11f, 0.12f, 0.14f, 1.0f);
    style.Colors[ImGuiCol_TitleBg] = ImVec4(0.16f, 0.18f, 0.22f, 1.0f);
    style.Colors[ImGuiCol_TitleBgActive] = ImVec4(0.20f, 0.26f, 0.36f, 1.0f);
    style.Colors[ImGuiCol_Header] = ImVec4(0.20f, 0.26f, 0.36f, 1.0f);
    style.ScaleAllSizes(scale.ui);
    ImGuiIO& io = ImGui::GetIO();
    const float perPoint = float(std::max(scale.pixelsPerPoint.x, scale.pixelsPerPoint.y));
    ImFontConfig font;
    font.SizePixels = std::round(13.0f * scale.ui * perPoint);  // ProggyClean's design size: 13
    io.Fonts->Clear();
    io.Fonts->AddFontDefault(&font);
    io.FontGlobalScale = 1.0f / perPoint;
    if (backendReady) {
        ImGui_ImplOpenGL3_DestroyFontsTexture();
        ImGui_ImplOpenGL3_CreateFontsTexture();
    }
}

// The scale for the window as it is now (monitor content scale, framebuffer / window, override).
UiScale currentUiScale(const Workbench& wb) {
    int winW = 0, winH = 0, fbW = 0, fbH = 0;
    float sx = 1.0f, sy = 1.0f;
    glfwGetWindowSize(wb.window, &winW, &winH);
    glfwGetFramebufferSize(wb.window, &fbW, &fbH);
    glfwGetWindowContentScale(wb.window, &sx, &sy);
    return computeUiScale(ivec2(winW, winH), ivec2(fbW, fbH), sx, wb.scaleOverride.value_or(0.0f));
}

// Re-applies style and fonts when the scale changed (a monitor with another content scale, or

}  // namespace

void updateUiScale(Workbench& wb, bool backendReady) {
    const UiScale now = currentUiScale(wb);
    if (backendReady && now.ui == wb.scale.ui && now.pixelsPerPoint == wb.scale.pixelsPerPoint) {
        return;
    }
    wb.scale = now;
    wb.state.ui.uiScale = now.ui;
    applyStyle(now, backendReady);
}

}  // namespace focal::app
