// Screenshots: the GL back buffer as PNG, the layout file the gui tests read (view rectangles,
// cursors, the focal bound, named widgets, in pixels) and the 3D view's session sidecar.
// METHOD: none. Rectangles are written in framebuffer pixels (points x the framebuffer scale).
#include <imgui.h>

#include <fstream>
#include <string>

#include "app/core/session.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/screenshot.h"
#include "app/gui/workbench_state.h"

namespace focal::app {

namespace {

void writeLayout(const Workbench& wb, const std::string& pngPath, double scale) {
    std::ofstream out(pngPath + ".layout.txt");
    auto rect = [&](const ScreenRect& r) {
        out << ' ' << r.x * scale << ' ' << r.y * scale << ' ' << r.w * scale << ' ' << r.h * scale;
    };
    for (SliceView v : kSliceViews) {
        const ViewReport& r = wb.sliceReports[std::size_t(v)];
        if (!r.drawn) {
            continue;
        }
        out << "view " << toString(v) << " slice " << wb.state.sliceState(v).slice << " panel";
        rect(r.panel);
        out << " image";
        rect(r.image);
        out << " cursor " << r.cursorPx.x * scale << ' ' << r.cursorPx.y * scale << '\n';
    }
    if (wb.viewportReport.drawn) {
        out << "view 3d slice 0 panel";
        rect(wb.viewportReport.panel);
        out << " image";
        rect(wb.viewportReport.image);
        out << " cursor " << wb.viewportReport.cursorPx.x * scale << ' '
            << wb.viewportReport.cursorPx.y * scale << '\n';
        out << "focal-bounds";
        rect(wb.viewportReport.focalBounds);
        out << '\n';
    }
    for (const auto& [name, r] : wb.state.ui.widgetRects) {
        out << "widget " << name;
        rect(ScreenRect{r[0], r[1], r[2], r[3]});
        out << '\n';
    }
}

}  // namespace

void capture(Workbench& wb, const std::string& path) {
    int fbW = 0, fbH = 0;
    glfwGetFramebufferSize(wb.window, &fbW, &fbH);
    const std::string error = writeBackBufferPng(path, fbW, fbH);
    if (!error.empty()) {
        fail(wb, 1, error);
        return;
    }
    const ImGuiIO& io = ImGui::GetIO();
    writeLayout(wb, path, double(io.DisplayFramebufferScale.x));
    if (wb.state.hasVolume() && wb.viewportReport.drawn) {
        // The 3D view in the screenshot, as a session `focal render` reproduces.
        try {
            io::Preset session =
                sessionPreset(wb.state, wb.requestedW, wb.requestedH, kViewBackground);
            session.session->render =
                sessionRender(wb.state.ui.renderBackend, wb.shownBackend, wb.shownGlRenderer);
            io::savePreset(sidecarPath(path), session);
        } catch (const std::exception& e) {
            fail(wb, 1, e.what());
        }
    }
    addMessage(wb.state, "screenshot " + path);
}

}  // namespace focal::app
