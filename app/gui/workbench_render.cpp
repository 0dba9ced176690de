// The 3D view's side of the render service: a request whenever the volume, labels, scene, camera
// or view size changed; the newest frame into the view texture; the scripted focal-move latency.
// METHOD §7 (the service renders only what changed). The image is the view's framebuffer size.
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include "app/core/session.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/workbench_state.h"

namespace focal::app {

bool renderSettled(const Workbench& wb) {
    if (!wb.state.hasVolume() || !wb.viewportReport.drawn) {
        return true;
    }
    return !wb.renderer->busy() && wb.shownSerial == wb.requestedSerial && wb.shownDownscale == 1;
}

void updateRender(Workbench& wb) {
    AppState& st = wb.state;
    if (!st.hasVolume() || !wb.viewportReport.drawn) {
        return;
    }
    // The image is rendered at the view's framebuffer pixel size (sharp on high-DPI screens);
    // overlays and the mouse work in points over the same rectangle.
    const ivec2 px =
        pixelSizeOf(wb.scale, dvec2(wb.viewportReport.panel.w, wb.viewportReport.panel.h));
    const int w = px.x;
    const int h = px.y;
    st.ui.viewportWidthPx = w;
    st.ui.viewportHeightPx = h;
    // Adaptive quality (adaptive_quality.h): a drag in the 3D view, or a held slider, TF point or
    // other widget. Its end asks again without it, so the full-quality frame follows.
    const bool interacting =
        st.ui.adaptiveQuality && (wb.viewportReport.dragging || ImGui::IsAnyItemActive());
    if ((wb.requestedInteracting && !interacting) || st.data.volume.get() != wb.requestedVolume ||
        st.data.labels.volume.get() != wb.requestedLabels ||
        st.sceneVersion != wb.requestedSceneVersion || !(st.orbit.pose() == wb.requestedPose) ||
        w != wb.requestedW || h != wb.requestedH || st.ui.renderBackend != wb.requestedBackend) {
        RenderRequest r;
        r.volume = st.data.volume;
        r.labels = st.data.labels.volume;
        r.scene = st.edit.scene;
        r.camera = st.orbit.pose().toCamera();
        r.width = w;
        r.height = h;
        r.background = kViewBackground;
        r.backend = st.ui.renderBackend;
        r.targetFrameMs =
            st.ui.adaptiveQuality ? 1000.0 / double(std::clamp(st.ui.targetFps, 5, 240)) : 0.0;
        r.interacting = interacting;
        wb.requestedSerial = wb.renderer->request(std::move(r));
        if (wb.latencyArmed) {
            wb.latencyArmed = false;
            wb.latencyWaiting = true;
            wb.latencySerial = wb.requestedSerial;
            wb.latencyFirstMs = -1.0;
        }
        wb.requestedVolume = st.data.volume.get();
        wb.requestedLabels = st.data.labels.volume.get();
        wb.requestedSceneVersion = st.sceneVersion;
        wb.requestedPose = st.orbit.pose();
        wb.requestedW = w;
        wb.requestedH = h;
        wb.requestedBackend = st.ui.renderBackend;
        wb.requestedInteracting = interacting;
    }
    if (std::optional<RenderedFrame> frame = wb.renderer->takeFrame()) {
        wb.viewTexture.upload(frame->width, frame->height, frame->rgba.data());
        wb.shownSerial = frame->serial;
        wb.shownDownscale = frame->downscale;
        wb.shownStats = frame->stats;
        wb.shownBackend = frame->backend;
        wb.shownGlRenderer = frame->glRenderer;
        wb.shownInteracting = frame->interacting;
        if (wb.latencyWaiting && frame->serial == wb.latencySerial) {
            const double ms = 1000.0 * (glfwGetTime() - wb.latencyT0);
            if (wb.latencyFirstMs < 0.0) {
                wb.latencyFirstMs = ms;
                wb.latencyFirstLevel = frame->downscale;
            }
            if (frame->downscale == 1) {
                wb.latencyWaiting = false;
                wb.latencyFirst.push_back(wb.latencyFirstMs);
                wb.latencyFull.push_back(ms);
                // What the full-quality frame cast, so a latency can be explained.
                std::printf(
                    "focal: focal move: first picture %.1f ms (1/%d), full quality %.1f ms "
                    "(%llu rays, %.2f M cells, %llu context and %llu focal blocks and %llu "
                    "cut-block pieces from the cache)\n",
                    wb.latencyFirstMs, wb.latencyFirstLevel, ms,
                    static_cast<unsigned long long>(frame->stats.counters.raysCast),
                    static_cast<double>(frame->stats.counters.cellsSampled) * 1e-6,
                    static_cast<unsigned long long>(frame->stats.counters.contextBlocksCached),
                    static_cast<unsigned long long>(frame->stats.counters.focalBlocksCached),
                    static_cast<unsigned long long>(frame->stats.counters.cutPiecesCached));
            }
        }
        if (frame->downscale == 1) {
            wb.fullRgba = std::move(frame->rgba);
            wb.fullW = frame->width;
            wb.fullH = frame->height;
            wb.fullSerial = frame->serial;
            wb.fullBackend = frame->backend;
            wb.fullGlRenderer = frame->glRenderer;
        }
    }
    const std::string status = wb.renderer->status();
    if (!status.empty()) {
        std::snprintf(wb.viewStatus, sizeof wb.viewStatus, "%s", status.c_str());
    } else {
        // The backend, the level (1/f, or "full") and the frame's render time.
        char level[24];
        if (wb.shownDownscale > 1) {
            std::snprintf(level, sizeof level, "1/%d%s", wb.shownDownscale,
                          wb.shownInteracting ? " adaptive" : "");
        } else {
            std::snprintf(level, sizeof level, "full");
        }
        std::snprintf(wb.viewStatus, sizeof wb.viewStatus, "%s, %s, %.0f ms",
                      wb.shownBackend.c_str(), level, wb.shownStats.frameMs);
    }
}

}  // namespace focal::app
