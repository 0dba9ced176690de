// 3D viewport overlays and camera input (docs/GUI.md). Projection of overlays through
// focal::project (renderer/core/camera.h) with the viewport rect as the image, so overlays and the
// rendered image agree to the pixel. Triad: world L/P/S axes (LPS) in the lower-left corner.
#include "app/gui/viewport.h"

#include <imgui.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <glm/gtc/quaternion.hpp>

#include "app/core/measurement.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"
#include "renderer/core/camera.h"
#include "renderer/focal/focal_shape.h"
#include "renderer/renderer.h"

namespace focal::app {

namespace {

ImVec2 toIm(const dvec2& p) {
    return ImVec2(float(p.x), float(p.y));
}

void drawTriad(ImDrawList* draw, const OrbitPose& pose, const ScreenRect& rect, float ui) {
    const float len = 32.0f * ui;
    const ImVec2 o(float(rect.x) + 48.0f * ui, float(rect.y + rect.h) - 48.0f * ui);
    const dvec3 right = pose.right();
    const dvec3 up = pose.up();
    const std::array<dvec3, 3> axes{dvec3(1, 0, 0), dvec3(0, 1, 0), dvec3(0, 0, 1)};
    const std::array<ImU32, 3> colours{IM_COL32(240, 80, 80, 255), IM_COL32(80, 220, 80, 255),
                                       IM_COL32(90, 140, 255, 255)};
    const std::array<const char*, 3> plus{"L", "P", "S"};
    const std::array<const char*, 3> minus{"R", "A", "I"};
    for (std::size_t a = 0; a < 3; ++a) {
        const ImVec2 d(float(glm::dot(axes[a], right)) * len, -float(glm::dot(axes[a], up)) * len);
        draw->AddLine(o, ImVec2(o.x + d.x, o.y + d.y), colours[a], 2.0f);
        shadowText(draw, ImVec2(o.x + 1.25f * d.x - 4.0f * ui, o.y + 1.25f * d.y - 7.0f * ui),
                   colours[a], plus[a]);
        shadowText(draw, ImVec2(o.x - 1.1f * d.x - 4.0f * ui, o.y - 1.1f * d.y - 7.0f * ui),
                   IM_COL32(150, 150, 150, 200), minus[a]);
    }
}

// The first hit under screen position `mouse` (points) of the view `rect`, through the renderer's
// own ray (firstHitMm); nullopt when nothing is hit or the features it needs are not at hand.
std::optional<dvec3> pickFirstHit(const AppState& state, const ViewportImage& image,
                                  const Camera& camera, const ScreenRect& rect, ImVec2 mouse) {
    const FeatureRequest need = requiredFeatures(state.edit.scene.settings);
    FeatureVolumesPtr features;
    if (need.gradient || need.mask) {
        if (image.features == nullptr) {
            return std::nullopt;
        }
        features = image.features->get(state.data.volume, state.edit.scene.features, need);
    }
    return firstHitMm(*state.data.volume, state.data.labels.volume.get(), state.edit.scene,
                      features.get(), camera, double(mouse.x) - rect.x, double(mouse.y) - rect.y,
                      int(rect.w), int(rect.h));
}

// The focal shape's outline: its three principal ellipses (sphere, ellipsoid, cylinder ends) or
// the edges of its local box (box, wedge), projected with the renderer's camera.
void drawFocalOutline(ImDrawList* draw, const FocalShape& shape, const Camera& camera,
                      const ScreenRect& rect, float ui) {
    if (shape.isEmpty()) {
        return;
    }
    const Pose& pose = shape.pose();
    const dmat3 rot = glm::mat3_cast(pose.rotation);
    dvec3 half = 0.5 * pose.sizeMm;
    if (shape.kind() == ShapeKind::Sphere) {
        half = dvec3(half.x);
    }
    const int w = int(rect.w);
    const int h = int(rect.h);
    auto screen = [&](const dvec3& local, ImVec2& out) {
        const ProjectedPoint p = project(camera, pose.centreMm + rot * local, w, h);
        out = ImVec2(float(rect.x + p.pixel.x), float(rect.y + p.pixel.y));
        return p.inFront;
    };
    auto polyline = [&](auto&& pointAt, int n, bool closed) {
        ImVec2 prev;
        bool prevOk = screen(pointAt(0), prev);
        for (int i = 1; i <= (closed ? n : n - 1); ++i) {
            ImVec2 cur;
            const bool ok = screen(pointAt(i % n), cur);
            if (ok && prevOk) {
                draw->AddLine(prev, cur, kFocalColour, 1.5f * ui);
            }
            prev = cur;
            prevOk = ok;
        }
    };
    constexpr double kTwoPi = 6.283185307179586;
    const ShapeKind kind = shape.kind();
    if (kind == ShapeKind::Sphere || kind == ShapeKind::Ellipsoid) {
        for (int plane = 0; plane < 3; ++plane) {
            polyline(
                [&](int i) {
                    const double t = kTwoPi * i / 64.0;
                    dvec3 p(0.0);
                    p[plane] = half[plane] * std::cos(t);
                    p[(plane + 1) % 3] = half[(plane + 1) % 3] * std::sin(t);
                    return p;
                },
                64, true);
        }
    } else if (kind == ShapeKind::Cylinder) {
        for (double z : {-half.z, half.z}) {
            polyline(
                [&](int i) {
                    const double t = kTwoPi * i / 64.0;
                    return dvec3(half.x * std::cos(t), half.y * std::sin(t), z);
                },
                64, true);
        }
        for (int i = 0; i < 4; ++i) {
            const double t = kTwoPi * i / 4.0;
            const dvec3 a(half.x * std::cos(t), half.y * std::sin(t), -half.z);
            polyline([&](int k) { return k == 0 ? a : dvec3(a.x, a.y, half.z); }, 2, false);
        }
    } else {
        for (int c = 0; c < 8; ++c) {
            for (int bit : {1, 2, 4}) {
                if ((c & bit) != 0) {
                    continue;
                }
                auto corner = [&](int id) {
                    return dvec3((id & 1) ? half.x : -half.x, (id & 2) ? half.y : -half.y,
                                 (id & 4) ? half.z : -half.z);
                };
                const dvec3 a = corner(c);
                const dvec3 b = corner(c | bit);
                polyline([&](int k) { return k == 0 ? a : b; }, 2, false);
            }
        }
    }
}

}  // namespace

bool drawViewport3D(AppState& state, const ScreenRect& rect, const ViewportImage& image,
                    ViewReport& report) {
    report = ViewReport{};
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    const ImVec2 lo(float(rect.x), float(rect.y));
    const ImVec2 hi(float(rect.x + rect.w), float(rect.y + rect.h));
    draw->PushClipRect(lo, hi, true);
    draw->AddRectFilledMultiColor(lo, hi, IM_COL32(28, 30, 38, 255), IM_COL32(28, 30, 38, 255),
                                  IM_COL32(8, 8, 12, 255), IM_COL32(8, 8, 12, 255));

    bool changed = false;
    const ImGuiIO& io = ImGui::GetIO();
    // Overlay sizes are points x the UI scale (high DPI); positions are points, like the mouse.
    const float ui = state.ui.uiScale;
    const bool inside = io.MousePos.x >= lo.x && io.MousePos.y >= lo.y && io.MousePos.x < hi.x &&
                        io.MousePos.y < hi.y;
    const Camera viewCamera = state.orbit.pose().toCamera();
    const bool handlesShown =
        state.hasVolume() && state.ui.overlays && state.edit.scene.settings.focal.enabled;
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        state.ui.focalHandleDrag = -1;
    }
    if (inside && !io.WantCaptureMouse && state.hasVolume() && state.ruler.active &&
        ImGui::IsMouseReleased(ImGuiMouseButton_Left) &&
        io.MouseDragMaxDistanceSqr[ImGuiMouseButton_Left] < 16.0f * ui * ui) {
        // Placing a ruler: a click (not an orbit drag) puts a point on the first-hit surface.
        if (const auto hit = pickFirstHit(state, image, viewCamera, rect, io.MousePos)) {
            placeRulerPoint(state.ruler, state.measurements, *hit);
        } else {
            addMessage(state,
                       "ruler: no surface under the mouse (or its features are still "
                       "being built)");
        }
    }
    if (inside && !io.WantCaptureMouse && handlesShown && !io.KeyShift && !state.ruler.active &&
        ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
        // A click on a handle square starts a resize along its axis.
        const auto handles = focalHandlePoints(state.edit.scene.focal);
        double best = 7.0 * 7.0 * double(ui * ui);
        for (int i = 0; i < 6; ++i) {
            const ProjectedPoint p =
                project(viewCamera, handles[std::size_t(i)], int(rect.w), int(rect.h));
            const dvec2 d = dvec2(rect.x, rect.y) + p.pixel - dvec2(io.MousePos.x, io.MousePos.y);
            if (p.inFront && glm::dot(d, d) < best) {
                best = glm::dot(d, d);
                state.ui.focalHandleDrag = i;
            }
        }
    }
    // Adaptive quality holds the frame rate while this is true (a press that began elsewhere, over
    // a panel, is ImGui's: IsAnyItemActive covers it).
    report.dragging =
        state.ui.focalHandleDrag >= 0 ||
        (inside && !io.WantCaptureMouse &&
         (ImGui::IsMouseDown(ImGuiMouseButton_Left) || ImGui::IsMouseDown(ImGuiMouseButton_Right) ||
          ImGui::IsMouseDown(ImGuiMouseButton_Middle) || io.MouseWheel != 0.0f));
    if (state.ui.focalHandleDrag >= 0) {
        const double dx = double(io.MouseDelta.x);
        const double dy = double(io.MouseDelta.y);
        if (dx != 0.0 || dy != 0.0) {
            resizeFocalWithHandle(state, state.ui.focalHandleDrag, dx, dy, viewCamera, int(rect.w),
                                  int(rect.h));
            changed = true;
        }
    } else if (inside && !io.WantCaptureMouse) {
        const double dx = double(io.MouseDelta.x);
        const double dy = double(io.MouseDelta.y);
        if (ImGui::IsMouseDown(ImGuiMouseButton_Left) && io.KeyShift && (dx != 0.0 || dy != 0.0)) {
            // Shift + drag: the focal region follows the mouse on a plane parallel to the screen.
            moveFocalOnScreen(state, dx, dy, rect.h);
            changed = true;
        } else if (ImGui::IsMouseDown(ImGuiMouseButton_Left) && (dx != 0.0 || dy != 0.0)) {
            state.orbit.orbit(dx, dy);
            changed = true;
        } else if ((ImGui::IsMouseDown(ImGuiMouseButton_Right) ||
                    ImGui::IsMouseDown(ImGuiMouseButton_Middle)) &&
                   (dx != 0.0 || dy != 0.0)) {
            state.orbit.pan(dx, dy, rect.h);
            changed = true;
        }
        if (io.MouseWheel != 0.0f && io.KeyShift) {
            // Shift + wheel: resize the focal region by 10 % per notch.
            Pose pose = state.edit.scene.focal.pose();
            pose.sizeMm *= std::pow(1.1, double(io.MouseWheel));
            state.edit.scene.focal.setPose(pose);
            ++state.sceneVersion;
            changed = true;
        } else if (io.MouseWheel != 0.0f) {
            state.orbit.zoom(double(io.MouseWheel));
            changed = true;
        }
    }

    if (image.texture != nullptr && image.texture->valid()) {
        draw->AddImage(image.texture->imguiId(), lo, hi);
    }
    const int w = int(rect.w);
    const int h = int(rect.h);
    const Camera camera = state.orbit.pose().toCamera();
    if (state.hasVolume() && state.edit.scene.settings.focal.enabled) {
        const PixelRect b = state.edit.scene.focal.screenBounds(camera, w, h);
        report.focalBounds =
            ScreenRect{rect.x + b.x0, rect.y + b.y0, double(b.width()), double(b.height())};
    }
    if (state.hasVolume() && state.ui.overlays) {
        // The volume box (index box corners through worldFromIndex).
        const Volume& volume = *state.data.volume;
        const Box3 box = volume.indexBox();
        std::array<ProjectedPoint, 8> corners;
        for (int c = 0; c < 8; ++c) {
            const dvec3 idx((c & 1) ? box.hi.x : box.lo.x, (c & 2) ? box.hi.y : box.lo.y,
                            (c & 4) ? box.hi.z : box.lo.z);
            corners[std::size_t(c)] = project(camera, volume.worldFromIndex(idx), w, h);
        }
        const ImU32 boxColour = IM_COL32(140, 150, 170, 160);
        for (int c = 0; c < 8; ++c) {
            for (int bit : {1, 2, 4}) {
                const int d = c | bit;
                if (d == c) {
                    continue;
                }
                const ProjectedPoint& p = corners[std::size_t(c)];
                const ProjectedPoint& q = corners[std::size_t(d)];
                if (p.inFront && q.inFront) {
                    draw->AddLine(ImVec2(lo.x + float(p.pixel.x), lo.y + float(p.pixel.y)),
                                  ImVec2(lo.x + float(q.pixel.x), lo.y + float(q.pixel.y)),
                                  boxColour);
                }
            }
        }
        if (state.edit.scene.settings.focal.enabled) {
            drawFocalOutline(draw, state.edit.scene.focal, camera, rect, ui);
            const auto handles = focalHandlePoints(state.edit.scene.focal);
            for (int i = 0; i < 6; ++i) {
                const ProjectedPoint p = project(camera, handles[std::size_t(i)], w, h);
                if (!p.inFront) {
                    continue;
                }
                const ImVec2 c = toIm(dvec2(rect.x, rect.y) + p.pixel);
                const float r = (i == state.ui.focalHandleDrag ? 5.0f : 3.5f) * ui;
                draw->AddRectFilled(ImVec2(c.x - r, c.y - r), ImVec2(c.x + r, c.y + r),
                                    kFocalColour);
            }
        }
        // Rulers (placed on slices or on the first hit), in front of the eye at both ends.
        const dvec2 at(rect.x, rect.y);
        for (const Measurement& m : state.measurements) {
            const ProjectedPoint a = project(camera, m.aMm, w, h);
            const ProjectedPoint b = project(camera, m.bMm, w, h);
            if (a.inFront && b.inFront) {
                const std::string label = m.name + "  " + lengthLabel(lengthMm(m));
                drawRulerOverlay(draw, toIm(at + a.pixel), toIm(at + b.pixel), label.c_str(), ui);
            }
        }
        if (state.ruler.active && state.ruler.firstMm) {
            const ProjectedPoint a = project(camera, *state.ruler.firstMm, w, h);
            if (a.inFront) {
                draw->AddCircleFilled(toIm(at + a.pixel), 3.0f * ui, kRulerColour);
            }
        }
        // The 3D cursor.
        const ProjectedPoint pc = project(camera, state.edit.cursorWorldMm, w, h);
        if (pc.inFront) {
            const ImVec2 c = toIm(dvec2(rect.x, rect.y) + pc.pixel);
            const float arm = 9.0f * ui;
            draw->AddLine(ImVec2(c.x - arm, c.y), ImVec2(c.x + arm, c.y), kCursorColour, 2.0f * ui);
            draw->AddLine(ImVec2(c.x, c.y - arm), ImVec2(c.x, c.y + arm), kCursorColour, 2.0f * ui);
            report.cursorPx = dvec2(c.x, c.y);
        }
    }
    if (state.ui.overlays) {
        drawTriad(draw, state.orbit.pose(), rect, ui);
        char line[128];
        std::snprintf(line, sizeof line, "3D  %s  %s",
                      state.orbit.pose().orthographic ? "orthographic" : "perspective",
                      image.status);
        shadowText(draw, ImVec2(lo.x + 6.0f * ui, lo.y + 4.0f * ui), IM_COL32(230, 230, 230, 255),
                   line);
        // The HU probe of the first hit under the mouse, as the slice views probe their voxel.
        const bool buttonsUp = !ImGui::IsMouseDown(ImGuiMouseButton_Left) &&
                               !ImGui::IsMouseDown(ImGuiMouseButton_Right) &&
                               !ImGui::IsMouseDown(ImGuiMouseButton_Middle);
        if (inside && !io.WantCaptureMouse && buttonsUp && state.hasVolume()) {
            if (const auto hit = pickFirstHit(state, image, camera, rect, io.MousePos)) {
                const std::string probe = "first hit " + probeText(*state.data.volume, *hit);
                shadowText(draw,
                           ImVec2(lo.x + 6.0f * ui, lo.y + 6.0f * ui + ImGui::GetTextLineHeight()),
                           IM_COL32(230, 230, 230, 255), probe.c_str());
            }
        }
        if (state.ui.showStats && image.stats != nullptr) {
            const FrameStats& st = *image.stats;
            const double cells = double(st.counters.cellsSampled + st.counters.cellsSkipped);
            const double skipped =
                cells > 0 ? 100.0 * double(st.counters.cellsSkipped) / cells : 0.0;
            const double samplesPerS =
                st.frameMs > 0 ? double(st.counters.cellsSampled) / (st.frameMs * 1e-3) : 0.0;
            char stats[256];
            std::snprintf(stats, sizeof stats,
                          "frame %.1f ms (setup %.1f, trace %.1f)\nrays %llu  samples %.2f M/s\n"
                          "skipped %.0f %%  bricks %llu/%llu",
                          st.frameMs, st.setupMs, st.traceMs,
                          static_cast<unsigned long long>(st.counters.raysCast), samplesPerS * 1e-6,
                          skipped, static_cast<unsigned long long>(st.bricksVisible),
                          static_cast<unsigned long long>(st.bricksTotal));
            const ImVec2 size = ImGui::CalcTextSize(stats);
            shadowText(draw, ImVec2(hi.x - size.x - 6.0f * ui, hi.y - size.y - 6.0f * ui),
                       IM_COL32(200, 230, 200, 255), stats);
        }
    }
    draw->PopClipRect();
    report.drawn = true;
    report.panel = rect;
    report.image = rect;
    return changed;
}

}  // namespace focal::app
