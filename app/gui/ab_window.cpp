// The A/B comparison: A (the live scene) and B (a preset) rendered off the UI thread through the
// code of `focal compare` (app/core/compare.h), their metrics and the difference. METHOD §4.
// At most 384 px wide, so three images side by side stay readable and quick on 2 cores.
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "app/core/compare.h"
#include "app/core/session.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/workbench_state.h"

namespace focal::app {

namespace {

void startAb(Workbench& wb) {
    AppState& st = wb.state;
    const int vw = std::max(32, int(wb.viewportReport.panel.w));
    const int vh = std::max(32, int(wb.viewportReport.panel.h));
    // At most 384 px wide: three images side by side stay readable and quick on 2 cores.
    const double f = std::min(1.0, 384.0 / double(vw));
    const int w = std::max(16, int(std::lround(vw * f)));
    const int h = std::max(16, int(std::lround(vh * f)));
    io::Preset a = sessionPreset(st, w, h, kViewBackground);
    AppState bState = st;
    bState.edit.scene = wb.abUi.b;
    io::Preset b = sessionPreset(bState, w, h, kViewBackground);
    // A string, not a literal: GCC 12 sees a false -Wrestrict overlap in assigning "A" here.
    a.name = std::string("A");
    b.name = "B: " + wb.abUi.bName;
    const VolumePtr volume = st.data.volume;
    const VolumePtr labels = st.data.labels.volume;
    const float gain = wb.abUi.gain;
    const std::shared_ptr<FeatureCache> features = wb.renderer->featureCache();
    wb.abJob = std::async(std::launch::async, [a, b, volume, labels, gain, w, h, features]() {
        lowerThreadPriority();
        AbResult r;
        r.a = a;
        r.b = b;
        r.width = w;
        r.height = h;
        try {
            // The render service's feature cache: A and B usually share their features, and
            // the 3D view has built them already.
            const RenderedPreset ra =
                renderPresetImage(a, volume, labels.get(), w, h, 1, {}, features.get());
            const RenderedPreset rb =
                renderPresetImage(b, volume, labels.get(), w, h, 1, {}, features.get());
            const Comparison c = compareRenders(ra.image, rb.image, gain);
            r.metrics = c.metrics;
            r.rgbaA = ra.image.toRgba8(a.image.background);
            r.rgbaB = rb.image.toRgba8(b.image.background);
            r.rgbaDiff = c.visual.toRgba8();
            r.msA = ra.medianMs;
            r.msB = rb.medianMs;
        } catch (const std::exception& e) {
            r.error = e.what();
        }
        return r;
    });
    wb.abSceneVersion = st.sceneVersion;
    wb.abPose = st.orbit.pose();
}

}  // namespace

void updateAb(Workbench& wb) {
    if (wb.abJob.valid() &&
        wb.abJob.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
        wb.ab = wb.abJob.get();
        if (!wb.ab.error.empty()) {
            addMessage(wb, "A/B: " + wb.ab.error);
            if (wb.abScriptWaiting) {
                fail(wb, 1, "compare: " + wb.ab.error);
            }
        } else {
            wb.abTexA.upload(wb.ab.width, wb.ab.height, wb.ab.rgbaA.data());
            wb.abTexB.upload(wb.ab.width, wb.ab.height, wb.ab.rgbaB.data());
            wb.abTexDiff.upload(wb.ab.width, wb.ab.height, wb.ab.rgbaDiff.data());
        }
        if (wb.abScriptWaiting && wb.ab.error.empty()) {
            try {
                io::savePreset(wb.abScriptPrefix + "-a.session.json", wb.ab.a);
                io::savePreset(wb.abScriptPrefix + "-b.session.json", wb.ab.b);
            } catch (const std::exception& e) {
                fail(wb, 1, e.what());
            }
            std::printf("focal: A/B %dx%d: rmse %.9g, max_abs %.9g, covered %zu\n", wb.ab.width,
                        wb.ab.height, wb.ab.metrics.rmse, wb.ab.metrics.maxAbs,
                        wb.ab.metrics.coveredPixels);
        }
        wb.abScriptWaiting = false;
    }
    const AppState& st = wb.state;
    if (!wb.abUi.open || !wb.abUi.haveB || !st.hasVolume() || wb.abJob.valid()) {
        return;
    }
    const bool stale = st.sceneVersion != wb.abSceneVersion || !(st.orbit.pose() == wb.abPose);
    if (wb.abUi.requested || (stale && !ImGui::IsAnyMouseDown())) {
        wb.abUi.requested = false;
        startAb(wb);
    }
}

void drawAbWindow(Workbench& wb) {
    AbPanelState& ui = wb.abUi;
    if (!ui.open) {
        return;
    }
    ImGui::SetNextWindowSize(ImVec2(900.0f * wb.state.ui.uiScale, 360.0f * wb.state.ui.uiScale),
                             ImGuiCond_FirstUseEver);
    if (ImGui::Begin("A/B comparison", &ui.open)) {
        const AbResult& r = wb.ab;
        if (wb.abJob.valid()) {
            ImGui::TextDisabled("rendering A and B ...");
        }
        if (!r.error.empty()) {
            ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", r.error.c_str());
        }
        if (wb.abTexA.valid() && r.width > 0) {
            ImGui::Text(
                "RMSE %.6f   max |error| %.6f   PSNR %.2f dB   SSIM %s   covered %zu px   "
                "A %.0f ms, B %.0f ms",
                r.metrics.rmse, r.metrics.maxAbs, r.metrics.psnrDb,
                r.metrics.ssim ? std::to_string(*r.metrics.ssim).c_str() : "n/a",
                r.metrics.coveredPixels, r.msA, r.msB);
            ImGui::SameLine();
            helpMarker(
                "Premultiplied RGBA over pixels either image covers (alpha > 1/255), as "
                "`focal compare` (METHOD §4). Difference: red A > B, blue A < B.");
            const float avail = ImGui::GetContentRegionAvail().x;
            const float aspect = float(r.height) / float(r.width);
            if (ui.mode == 0) {
                const float w = std::max(32.0f, avail / 3.0f - 6.0f);
                const ImVec2 size(w, w * aspect);
                ImGui::Image(wb.abTexA.imguiId(), size);
                ImGui::SameLine();
                ImGui::Image(wb.abTexB.imguiId(), size);
                ImGui::SameLine();
                ImGui::Image(wb.abTexDiff.imguiId(), size);
                ImGui::TextDisabled("A (live settings) | B (%s) | difference x%.0f",
                                    ui.bName.c_str(), double(ui.gain));
            } else {
                const float w = std::max(32.0f, avail / 2.0f - 6.0f);
                const ImVec2 size(w, w * aspect);
                const ImVec2 p = ImGui::GetCursorScreenPos();
                ImGui::Dummy(size);
                ImDrawList* draw = ImGui::GetWindowDrawList();
                const float sx = p.x + ui.split * size.x;
                draw->AddImage(wb.abTexA.imguiId(), p, ImVec2(sx, p.y + size.y), ImVec2(0, 0),
                               ImVec2(ui.split, 1));
                draw->AddImage(wb.abTexB.imguiId(), ImVec2(sx, p.y),
                               ImVec2(p.x + size.x, p.y + size.y), ImVec2(ui.split, 0),
                               ImVec2(1, 1));
                draw->AddLine(ImVec2(sx, p.y), ImVec2(sx, p.y + size.y), IM_COL32_WHITE, 1.0f);
                ImGui::SameLine();
                ImGui::Image(wb.abTexDiff.imguiId(), size);
                ImGui::TextDisabled("A | B split at %.0f %% (one camera) | difference x%.0f",
                                    100.0 * double(ui.split), double(ui.gain));
            }
        }
    }
    ImGui::End();
}

}  // namespace focal::app
