// Slice view widget (paper §6; METHOD §0 for the index <-> world mapping via slice_view_math).
// Wheel: +-1 slice; Ctrl+wheel: zoom x1.1 per notch; left: cursor; right drag: window (0.5 %
// of the width per pixel); middle drag: pan. The image is redrawn only when slice/window change.
#include "app/gui/slice_view.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/core/measurement.h"
#include "app/core/slice_overlay.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"

namespace focal::app {

namespace {

ImVec2 toIm(const dvec2& p) {
    return ImVec2(float(p.x), float(p.y));
}

void refreshTexture(const AppState& state, const SliceAxes& axes, int slice,
                    SliceTexture& texture) {
    if (texture.volume == state.data.volume && texture.slice == slice &&
        texture.window == state.edit.window && texture.sceneVersion == state.sceneVersion &&
        texture.texture.valid()) {
        return;
    }
    sampleSliceRgba8(*state.data.volume, axes, slice, state.edit.window.width,
                     state.edit.window.level, texture.rgba);
    if (state.edit.scene.settings.focal.enabled) {
        paintMask(focalOutlineMask(*state.data.volume, axes, slice, state.edit.scene.focal),
                  texture.rgba, 255, 80, 200);
    }
    texture.sceneVersion = state.sceneVersion;
    texture.texture.upload(axes.dimU, axes.dimV, texture.rgba.data());
    texture.volume = state.data.volume;
    texture.slice = slice;
    texture.window = state.edit.window;
}

}  // namespace

bool drawSliceView(AppState& state, SliceView view, SliceTexture& texture, ViewReport& report) {
    report = ViewReport{};
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    const ImVec2 size(std::max(avail.x, 16.0f), std::max(avail.y, 16.0f));
    ImGui::InvisibleButton("##slice", size,
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                               ImGuiButtonFlags_MouseButtonMiddle);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const ImVec2 end(origin.x + size.x, origin.y + size.y);
    draw->AddRectFilled(origin, end, IM_COL32(0, 0, 0, 255));
    if (!state.hasVolume()) {
        shadowText(draw, ImVec2(origin.x + 8, origin.y + 8), IM_COL32(160, 160, 160, 255),
                   "no volume");
        return false;
    }
    const Volume& volume = *state.data.volume;
    const SliceAxes axes = sliceAxes(volume.geometry(), view);
    SliceViewState& vs = state.sliceState(view);
    vs.slice = std::clamp(vs.slice, 0, axes.sliceCount - 1);

    bool changed = false;
    const ImGuiIO& io = ImGui::GetIO();
    if (ImGui::IsItemHovered() && io.MouseWheel != 0.0f) {
        if (io.KeyCtrl) {
            vs.zoom = std::clamp(vs.zoom * std::pow(1.1, double(io.MouseWheel)), 0.25, 32.0);
        } else {
            vs.slice =
                std::clamp(vs.slice + (io.MouseWheel > 0.0f ? 1 : -1), 0, axes.sliceCount - 1);
        }
    }
    const ScreenRect panel{origin.x, origin.y, size.x, size.y};
    SliceLayout layout = fitSlice(axes, panel, vs.zoom, vs.panPx);
    if (ImGui::IsItemActive()) {
        const dvec2 mouse(io.MousePos.x, io.MousePos.y);
        if (state.ruler.active && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
            placeRulerPoint(state.ruler, state.measurements,
                            worldFromScreen(volume, axes, layout, vs.slice, mouse));
        } else if (state.ruler.active && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
            // Placing a ruler: the press is the point, not a cursor drag.
        } else if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
            setCursor(state, worldFromScreen(volume, axes, layout, vs.slice, mouse));
            changed = true;
        } else if (ImGui::IsMouseDown(ImGuiMouseButton_Right)) {
            WindowLevel& w = state.edit.window;
            w.width = std::max(1e-3, w.width * (1.0 + 0.005 * double(io.MouseDelta.x)));
            w.level -= 0.005 * w.width * double(io.MouseDelta.y) * 2.0;
            changed = io.MouseDelta.x != 0.0f || io.MouseDelta.y != 0.0f;
        } else if (ImGui::IsMouseDown(ImGuiMouseButton_Middle)) {
            vs.panPx += dvec2(io.MouseDelta.x, io.MouseDelta.y);
            layout = fitSlice(axes, panel, vs.zoom, vs.panPx);
        }
    }

    refreshTexture(state, axes, vs.slice, texture);
    const dvec2 imgMin = screenFromImage(layout, 0.0, 0.0);
    const dvec2 imgMax = screenFromImage(layout, double(axes.dimU), double(axes.dimV));
    draw->PushClipRect(origin, end, true);
    draw->AddImage(texture.texture.imguiId(), toIm(imgMin), toIm(imgMax));

    // The cross cursor: where the 3D cursor projects in this view; dimmer when off this slice.
    const dvec2 c = screenFromWorld(volume, axes, layout, state.edit.cursorWorldMm);
    const bool onSlice = sliceContaining(volume, axes, state.edit.cursorWorldMm) == vs.slice;
    const ImU32 cursorColour = onSlice ? kCursorColour : IM_COL32(255, 220, 0, 110);
    const float gap = 6.0f;
    // Snapped to pixel centres so the 1-px lines are crisp (not split over two columns).
    const ImVec2 cp(std::floor(float(c.x)), std::floor(float(c.y)));  // AddLine adds +0.5
    draw->AddLine(ImVec2(origin.x, cp.y), ImVec2(cp.x - gap, cp.y), cursorColour);
    draw->AddLine(ImVec2(cp.x + gap, cp.y), ImVec2(end.x, cp.y), cursorColour);
    draw->AddLine(ImVec2(cp.x, origin.y), ImVec2(cp.x, cp.y - gap), cursorColour);
    draw->AddLine(ImVec2(cp.x, cp.y + gap), ImVec2(cp.x, end.y), cursorColour);

    // Rulers whose two points lie on this slice, with their length; the pending first point.
    const float ui = state.ui.uiScale;
    for (const Measurement& m : state.measurements) {
        if (sliceContaining(volume, axes, m.aMm) == vs.slice &&
            sliceContaining(volume, axes, m.bMm) == vs.slice) {
            const std::string label = m.name + "  " + lengthLabel(lengthMm(m));
            drawRulerOverlay(draw, toIm(screenFromWorld(volume, axes, layout, m.aMm)),
                             toIm(screenFromWorld(volume, axes, layout, m.bMm)), label.c_str(), ui);
        }
    }
    if (state.ruler.active && state.ruler.firstMm &&
        sliceContaining(volume, axes, *state.ruler.firstMm) == vs.slice) {
        const ImVec2 a = toIm(screenFromWorld(volume, axes, layout, *state.ruler.firstMm));
        if (ImGui::IsItemHovered()) {
            const dvec3 b = worldFromScreen(volume, axes, layout, vs.slice,
                                            dvec2(io.MousePos.x, io.MousePos.y));
            drawRulerOverlay(draw, a, io.MousePos,
                             lengthLabel(glm::distance(*state.ruler.firstMm, b)).c_str(), ui);
        } else {
            draw->AddCircleFilled(a, 3.0f * ui, kRulerColour);
        }
    }

    // Orientation labels at the edge midpoints (radiological convention, see docs/GUI.md).
    const auto labels = orientationLabels(volume.geometry(), view);
    const float lh = ImGui::GetTextLineHeight();
    const float midX = origin.x + 0.5f * size.x;
    const float midY = origin.y + 0.5f * size.y;
    shadowText(draw, ImVec2(origin.x + 4, midY - 0.5f * lh), kLabelColour, labels[0].c_str());
    shadowText(draw, ImVec2(end.x - 4 - ImGui::CalcTextSize(labels[1].c_str()).x, midY - 0.5f * lh),
               kLabelColour, labels[1].c_str());
    shadowText(draw, ImVec2(midX - 0.5f * ImGui::CalcTextSize(labels[2].c_str()).x, origin.y + 4),
               kLabelColour, labels[2].c_str());
    shadowText(draw, ImVec2(midX - 0.5f * ImGui::CalcTextSize(labels[3].c_str()).x, end.y - 4 - lh),
               kLabelColour, labels[3].c_str());

    char line[160];
    const dvec3 sliceCentre = volume.worldFromIndex(
        indexFromImage(axes, 0.5 * axes.dimU, 0.5 * axes.dimV, double(vs.slice)));
    std::snprintf(line, sizeof line, "%s %d/%d  (%.1f mm)", toString(view), vs.slice + 1,
                  axes.sliceCount, sliceCentre[std::clamp(2 - int(view), 0, 2)]);
    shadowText(draw, ImVec2(origin.x + 4, origin.y + 4), IM_COL32(230, 230, 230, 255), line);
    std::snprintf(line, sizeof line, "W %.0f  L %.0f", state.edit.window.width,
                  state.edit.window.level);
    shadowText(draw, ImVec2(origin.x + 4, end.y - 4 - lh), IM_COL32(230, 230, 230, 255), line);
    if (ImGui::IsItemHovered()) {
        const dvec2 mouse(io.MousePos.x, io.MousePos.y);
        const dvec2 uv = imageFromScreen(layout, mouse);
        if (uv.x >= 0 && uv.y >= 0 && uv.x < axes.dimU && uv.y < axes.dimV) {
            const dvec3 idx = indexFromImage(axes, uv.x, uv.y, double(vs.slice));
            const ivec3 v(int(std::lround(idx.x)), int(std::lround(idx.y)),
                          int(std::lround(idx.z)));
            std::snprintf(line, sizeof line, "(%d, %d, %d)  %.0f %s", v.x, v.y, v.z,
                          double(volume.valueClamped(v.x, v.y, v.z)),
                          volume.info().valueUnit.c_str());
            shadowText(draw, ImVec2(end.x - 4 - ImGui::CalcTextSize(line).x, end.y - 4 - lh),
                       IM_COL32(230, 230, 230, 255), line);
        }
    }
    draw->PopClipRect();

    report.drawn = true;
    report.panel = panel;
    report.image = {imgMin.x, imgMin.y, imgMax.x - imgMin.x, imgMax.y - imgMin.y};
    report.cursorPx = c;
    return changed;
}

}  // namespace focal::app
