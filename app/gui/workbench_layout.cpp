// The fixed four-up layout: menu bar, the Controls window with its remembered collapsing headers,
// axial | 3D over coronal | sagittal as in 3D Slicer, status bar; presentation mode shows the 3D
// view alone. METHOD: none. Every size is in points times the UI scale.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "app/gui/imgui_helpers.h"
#include "app/gui/viewport.h"
#include "app/gui/workbench_state.h"

namespace focal::app {

namespace {

constexpr ImGuiWindowFlags kFixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                    ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings;

void drawMenuBar(Workbench& wb) {
    AppState& st = wb.state;
    if (!ImGui::BeginMainMenuBar()) {
        return;
    }
    if (ImGui::BeginMenu("File")) {
        if (ImGui::MenuItem("Screenshot", "Ctrl+S")) {
            wb.pendingShot = "focal-screenshot-" + std::to_string(++wb.screenshotCounter) + ".png";
            wb.shotCountdown = 1;
        }
        if (ImGui::MenuItem("Export 3D view (PNG + session)", "Ctrl+E", false, st.hasVolume())) {
            wb.pendingExport = "focal-view-" + std::to_string(++wb.screenshotCounter) + ".png";
        }
        if (ImGui::MenuItem("Turntable export (36 frames)", nullptr, false,
                            st.hasVolume() && wb.turntableFrames == 0)) {
            wb.turntableFrames = 36;
            wb.turntableIndex = 0;
            wb.turntableDir = "focal-turntable-" + std::to_string(++wb.screenshotCounter);
            wb.turntableStartYaw = st.orbit.pose().yawRad;
        }
        if (ImGui::MenuItem("Quit")) {
            glfwSetWindowShouldClose(wb.window, 1);
        }
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Edit")) {
        if (ImGui::MenuItem("Undo", "Ctrl+Z", false, wb.undo.canUndo())) {
            wb.undo.undo(st.edit);
            setCursor(st, st.edit.cursorWorldMm);
            ++st.sceneVersion;
        }
        if (ImGui::MenuItem("Redo", "Ctrl+Y", false, wb.undo.canRedo())) {
            wb.undo.redo(st.edit);
            setCursor(st, st.edit.cursorWorldMm);
            ++st.sceneVersion;
        }
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("View")) {
        ImGui::MenuItem("Presentation mode", "F11", &st.ui.presentation);
        ImGui::MenuItem("Statistics overlay", nullptr, &st.ui.showStats);
        ImGui::MenuItem("A/B comparison", nullptr, &wb.abUi.open);
        ImGui::MenuItem("ImGui demo", nullptr, &st.ui.showDemo);
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Help")) {
        ImGui::MenuItem("Shortcuts and mouse", "F1", &st.ui.showHelp);
        ImGui::EndMenu();
    }
    ImGui::EndMainMenuBar();
}

// A collapsing header whose open state is remembered between runs.
bool header(Workbench& wb, const char* name, bool defaultOpen) {
    const auto saved = wb.settings.panelsOpen.find(name);
    if (saved != wb.settings.panelsOpen.end()) {
        ImGui::SetNextItemOpen(saved->second, ImGuiCond_Once);
    }
    const bool open =
        ImGui::CollapsingHeader(name, defaultOpen ? ImGuiTreeNodeFlags_DefaultOpen : 0);
    wb.panelsOpen[name] = open;
    const ImVec2 lo = ImGui::GetItemRectMin();
    const ImVec2 hi = ImGui::GetItemRectMax();
    wb.state.ui.widgetRects.push_back(
        {std::string("header:") + name,
         {double(lo.x), double(lo.y), double(hi.x - lo.x), double(hi.y - lo.y)}});
    return open;
}

void drawControls(Workbench& wb, const ScreenRect& r) {
    AppState& st = wb.state;
    ImGui::SetNextWindowPos(ImVec2(float(r.x), float(r.y)));
    ImGui::SetNextWindowSize(ImVec2(float(r.w), float(r.h)));
    if (ImGui::Begin("Controls", nullptr, kFixed | ImGuiWindowFlags_NoTitleBar)) {
        // The panel's own rectangle: the high-DPI gui test compares it across UI scales.
        st.ui.widgetRects.push_back({"panel:controls", {r.x, r.y, r.w, r.h}});
        if (header(wb, "Data", true)) {
            bool cancel = false;
            drawDataPanel(st, wb.loader, wb.labelLoader, wb.dataUi, cancel);
            if (cancel) {
                wb.loader.cancel();
            }
            if (wb.dataUi.cancelLabels) {
                wb.labelLoader.cancel();
            }
        }
        if (header(wb, "Slices and cursor", true)) {
            wb.editedThisFrame |= drawSlicePanel(st);
        }
        if (header(wb, "View", true)) {
            drawViewPanel(st);
        }
        if (header(wb, "Presets", false)) {
            wb.presetsUi.viewportW = std::max(1, int(wb.viewportReport.panel.w));
            wb.presetsUi.viewportH = std::max(1, int(wb.viewportReport.panel.h));
            wb.sceneEditedThisFrame |= drawPresetsPanel(st, wb.presetsUi, glfwGetTime());
        }
        if (header(wb, "Features", false)) {
            wb.sceneEditedThisFrame |= drawFeaturesPanel(st);
        }
        if (header(wb, "Context", false)) {
            wb.sceneEditedThisFrame |= drawContextPanel(st);
        }
        if (header(wb, "Focal region", false)) {
            wb.sceneEditedThisFrame |= drawFocalPanel(st);
        }
        if (header(wb, "Transfer functions", false)) {
            wb.sceneEditedThisFrame |= drawTfPanel(st, wb.tfUi);
        }
        if (header(wb, "Rendering", false)) {
            wb.sceneEditedThisFrame |= drawRenderingPanel(st);
        }
        if (header(wb, "A/B comparison", false)) {
            drawAbPanel(st, wb.abUi);
        }
        // Last: the panels above keep their places (real-input tests click them).
        if (header(wb, "Measurements", false)) {
            drawMeasurementsPanel(st);
        }
    }
    ImGui::End();
}

void drawSliceWindow(Workbench& wb, SliceView view, const char* title, const ScreenRect& r) {
    ImGui::SetNextWindowPos(ImVec2(float(r.x), float(r.y)));
    ImGui::SetNextWindowSize(ImVec2(float(r.w), float(r.h)));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(1, 1));
    if (ImGui::Begin(title, nullptr,
                     kFixed | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse)) {
        wb.editedThisFrame |= drawSliceView(wb.state, view, wb.sliceTextures[std::size_t(view)],
                                            wb.sliceReports[std::size_t(view)]);
    }
    ImGui::End();
    ImGui::PopStyleVar();
}

void drawStatusBar(Workbench& wb, const ScreenRect& r) {
    ImGui::SetNextWindowPos(ImVec2(float(r.x), float(r.y)));
    ImGui::SetNextWindowSize(ImVec2(float(r.w), float(r.h)));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding,
                        ImVec2(6.0f * wb.state.ui.uiScale, 2.0f * wb.state.ui.uiScale));
    if (ImGui::Begin("##status", nullptr,
                     kFixed | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar)) {
        const ImGuiIO& io = ImGui::GetIO();
        ImGui::Text("%5.1f ms/frame (%3.0f FPS)", 1000.0 / double(io.Framerate),
                    double(io.Framerate));
        if (wb.state.ui.showStats && wb.state.hasVolume()) {
            ImGui::SameLine(220.0f * wb.state.ui.uiScale);
            const dvec3 c = wb.state.edit.cursorWorldMm;
            ImGui::Text("cursor %.1f, %.1f, %.1f mm (LPS)", c.x, c.y, c.z);
        }
        if (!wb.state.messages.empty()) {
            ImGui::SameLine(520.0f * wb.state.ui.uiScale);
            ImGui::TextDisabled("%s", wb.state.messages.back().c_str());
        }
    }
    ImGui::End();
    ImGui::PopStyleVar();
}

}  // namespace

void drawFrame(Workbench& wb) {
    AppState& st = wb.state;
    const ImGuiIO& io = ImGui::GetIO();
    const double W = double(io.DisplaySize.x);
    const double H = double(io.DisplaySize.y);
    wb.sliceReports = {};
    wb.viewportReport = {};
    st.ui.widgetRects.clear();
    // First-hit picks read the features the CPU frame used (the GL backend builds its own).
    const bool cpuFeatures =
        wb.renderer && !wb.renderer->busy() && wb.shownBackend.rfind("cpu", 0) == 0;
    const ViewportImage image{wb.viewTexture.valid() ? &wb.viewTexture : nullptr, wb.viewStatus,
                              wb.shownSerial > 0 ? &wb.shownStats : nullptr,
                              cpuFeatures ? wb.renderer->featureCache().get() : nullptr};
    if (st.ui.presentation) {
        drawViewport3D(st, ScreenRect{0, 0, W, H}, image, wb.viewportReport);
        return;
    }
    drawMenuBar(wb);
    // Every size is in points times the UI scale, so the whole layout grows with it.
    const double ui = double(st.ui.uiScale);
    const double top = double(ImGui::GetFrameHeight());
    const double statusH = double(ImGui::GetFrameHeight()) + 4.0 * ui;
    const double leftW = std::min(360.0 * ui, 0.4 * W);
    const double viewH = H - top - statusH;
    drawControls(wb, ScreenRect{0, top, leftW, viewH});
    // Four-up like 3D Slicer: axial | 3D on top, coronal | sagittal below.
    const double cx = leftW;
    const double cw = W - leftW;
    const double halfW = std::floor(0.5 * cw);
    const double halfH = std::floor(0.5 * viewH);
    drawSliceWindow(wb, SliceView::Axial, "Axial", ScreenRect{cx, top, halfW, halfH});
    drawViewport3D(st, ScreenRect{cx + halfW, top, cw - halfW, halfH}, image, wb.viewportReport);
    drawSliceWindow(wb, SliceView::Coronal, "Coronal",
                    ScreenRect{cx, top + halfH, halfW, viewH - halfH});
    drawSliceWindow(wb, SliceView::Sagittal, "Sagittal",
                    ScreenRect{cx + halfW, top + halfH, cw - halfW, viewH - halfH});
    drawStatusBar(wb, ScreenRect{0, H - statusH, W, statusH});
    drawHelpWindow(st);
    drawAbWindow(wb);
    if (st.ui.showDemo) {
        ImGui::ShowDemoWindow(&st.ui.showDemo);
    }
}

}  // namespace focal::app
