// Exports of the 3D view: its settled full-quality image as PNG with the session sidecar
// (Ctrl+E, `export`), and the turntable (36 or N frames about the vertical). METHOD: none.
// An export waits until the newest request's full-quality image is on screen.
#include <cstdio>
#include <filesystem>
#include <string>

#include "app/core/session.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/workbench_state.h"
#include "io/image_io.h"

namespace focal::app {

namespace {

// Writes the settled full-quality 3D image and its sidecar; "" or the error.
std::string writeViewExport(Workbench& wb, const std::filesystem::path& png) {
    if (wb.fullRgba.empty() || wb.fullSerial != wb.requestedSerial) {
        return "no full-quality 3D image to export yet";
    }
    try {
        if (png.has_parent_path()) {
            std::filesystem::create_directories(png.parent_path());
        }
        io::writePng(png, io::Rgba8Image{wb.fullW, wb.fullH, wb.fullRgba});
        // The sidecar records the label volume too (sessionPreset: sessionLabels), and what
        // drew the image (session.render).
        io::Preset session = sessionPreset(wb.state, wb.fullW, wb.fullH, kViewBackground);
        session.session->render =
            sessionRender(wb.state.ui.renderBackend, wb.fullBackend, wb.fullGlRenderer);
        io::savePreset(sidecarPath(png), session);
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

}  // namespace

void processExports(Workbench& wb) {
    if (!renderSettled(wb)) {
        return;
    }
    if (!wb.pendingExport.empty()) {
        const std::string error = writeViewExport(wb, wb.pendingExport);
        if (!error.empty()) {
            fail(wb, 1, error);
        } else {
            addMessage(wb, "exported " + wb.pendingExport + " + " +
                               sidecarPath(wb.pendingExport).filename().string());
        }
        wb.pendingExport.clear();
    }
    if (wb.turntableFrames > 0) {
        OrbitPose& pose = wb.state.orbit.pose();
        const double yaw =
            turntableYawRad(wb.turntableStartYaw, wb.turntableIndex, wb.turntableFrames);
        if (pose.yawRad != yaw) {
            pose.yawRad = yaw;  // rendered next frame; written once settled
            return;
        }
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", wb.turntableIndex);
        const std::string error =
            writeViewExport(wb, std::filesystem::path(wb.turntableDir) / name);
        if (!error.empty()) {
            fail(wb, 1, error);
            wb.turntableFrames = 0;
            return;
        }
        if (++wb.turntableIndex >= wb.turntableFrames) {
            addMessage(wb, "turntable: " + std::to_string(wb.turntableFrames) + " frames in " +
                               wb.turntableDir);
            wb.turntableFrames = 0;
            pose.yawRad = wb.turntableStartYaw;
        }
    }
}

}  // namespace focal::app
