// Context, Focal and Rendering panels (docs/GUI.md): edit RenderScene (render_settings.h,
// focal_shape.h, transfer_function.h presets) and return "changed"; tooltips name unit and METHOD.
// Enum combos list every value through toString, so a new mode shows up without UI changes.
#include <imgui.h>

#include <string>

#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"
#include "renderer/focal/focal_shape.h"

namespace focal::app {

namespace {

bool tfPresetButtons(const char* id, TransferFunction& tf) {
    bool changed = false;
    ImGui::PushID(id);
    ImGui::TextDisabled("TF: %s", tf.name.empty() ? "(custom)" : tf.name.c_str());
    if (ImGui::SmallButton("soft tissue")) {
        tf = tfPresetSoftTissue();
        changed = true;
    }
    ImGui::SameLine();
    if (ImGui::SmallButton("vessels")) {
        tf = tfPresetContrastVessels();
        changed = true;
    }
    ImGui::SameLine();
    if (ImGui::SmallButton("bone")) {
        tf = tfPresetBone();
        changed = true;
    }
    itemTooltip(
        "CT transfer function presets (METHOD §3): piecewise-linear RGBA over HU, alpha per "
        "h_ref mm.");
    ImGui::PopID();
    return changed;
}

}  // namespace

bool drawContextPanel(AppState& state) {
    RenderScene& scene = state.edit.scene;
    ContextSettings& c = scene.settings.context;
    bool changed = false;
    bool off = c.mode == ContextMode::Off;
    if (ImGui::Checkbox("context off", &off)) {
        c.mode = off ? ContextMode::Off : ContextMode::Boundary;
        changed = true;
    }
    const ImVec2 lo = ImGui::GetItemRectMin();
    const ImVec2 hi = ImGui::GetItemRectMax();
    state.ui.widgetRects.push_back(
        {"context-off", {double(lo.x), double(lo.y), double(hi.x - lo.x), double(hi.y - lo.y)}});
    itemTooltip(
        "Paper Fig. 6: only rays that meet the focal shape are cast (METHOD §5 `off`, §7).");
    changed |= enumCombo("mode", c.mode,
                         {ContextMode::Boundary, ContextMode::Dmip, ContextMode::Iso,
                          ContextMode::Dvr, ContextMode::Off});
    itemTooltip("Context mode outside the focal shape (METHOD §5).");
    changed |= enumCombo("front", c.front,
                         {FrontTreatment::Auto, FrontTreatment::Composite, FrontTreatment::Ghost,
                          FrontTreatment::Cut});
    itemTooltip(
        "Context in front of the focal region: composited, ghosted (x gamma) or cut; auto = "
        "the mode's default (METHOD §6).");
    if (c.front == FrontTreatment::Ghost) {
        changed |= ImGui::SliderFloat("ghost gamma", &c.ghostFactor, 0.0f, 1.0f, "%.2f");
        itemTooltip("Opacity factor gamma of the ghosted front context, [0, 1] (METHOD §6).");
    }
    switch (c.mode) {
        case ContextMode::Boundary:
            changed |= ImGui::SliderFloat("k_n", &c.boundary.kn, 0.0f, 2.0f, "%.2f");
            itemTooltip("Non-silhouette scale of paper Eq. 2 (dimensionless, METHOD §3).");
            changed |= ImGui::SliderFloat("k_s", &c.boundary.ks, 0.0f, 4.0f, "%.2f");
            itemTooltip("Silhouette enhancement of paper Eq. 2 (dimensionless, METHOD §3).");
            changed |= ImGui::SliderFloat("n", &c.boundary.n, 0.5f, 16.0f, "%.1f",
                                          ImGuiSliderFlags_Logarithmic);
            itemTooltip("Silhouette sharpness exponent of paper Eq. 2 (METHOD §3).");
            changed |= ImGui::Checkbox("soft mask", &c.boundary.softMask);
            itemTooltip("Trilinear mask instead of the nearest mask voxel (METHOD §5).");
            break;
        case ContextMode::Dmip:
            changed |= ImGui::SliderFloat("k_d", &c.dmip.kd, 0.0f, 1.0f, "%.2f");
            itemTooltip("Depth cue: value x (1 - k_d x depth) (METHOD §5 dmip).");
            changed |= ImGui::DragFloatRange2("window HU", &c.dmip.windowLoHu, &c.dmip.windowHiHu,
                                              5.0f, -1100.0f, 3000.0f, "%.0f");
            itemTooltip("Ramp window [L, H] of the dmip value, HU (METHOD §5).");
            break;
        case ContextMode::Iso:
            changed |= ImGui::DragFloat("iso HU", &c.iso.valueHu, 2.0f, -1100.0f, 3000.0f, "%.0f");
            itemTooltip("First-hit isosurface value, HU (METHOD §5 iso).");
            changed |= ImGui::SliderFloat("iso opacity", &c.iso.opacity, 0.0f, 1.0f, "%.2f");
            itemTooltip("Opacity of each iso crossing, [0, 1]; < 1 shows later ones (METHOD §5).");
            break;
        case ContextMode::Dvr:
        case ContextMode::Off:
            break;
    }
    changed |= ImGui::Checkbox("shading##context", &c.shading);
    itemTooltip("Blinn-Phong headlight, two-sided normals (METHOD §4).");
    changed |= tfPresetButtons("ctx", scene.contextTf);
    return changed;
}

bool drawFocalPanel(AppState& state) {
    RenderScene& scene = state.edit.scene;
    FocalSettings& f = scene.settings.focal;
    bool changed = ImGui::Checkbox("focal region", &f.enabled);
    itemTooltip("The user-placed region of detail (paper §5, METHOD §6).");
    ShapeKind kind = scene.focal.kind();
    if (enumCombo("shape", kind,
                  {ShapeKind::Sphere, ShapeKind::Ellipsoid, ShapeKind::Box, ShapeKind::Cylinder,
                   ShapeKind::Wedge})) {
        switch (kind) {
            case ShapeKind::Sphere:
                scene.focal.setParams(Sphere{});
                break;
            case ShapeKind::Ellipsoid:
                scene.focal.setParams(Ellipsoid{});
                break;
            case ShapeKind::Box:
                scene.focal.setParams(Box{});
                break;
            case ShapeKind::Cylinder:
                scene.focal.setParams(Cylinder{});
                break;
            case ShapeKind::Wedge:
                scene.focal.setParams(Wedge{});
                break;
        }
        changed = true;
    }
    itemTooltip("Convex shape with exact ray intersection (METHOD §6).");
    Pose pose = scene.focal.pose();
    bool poseChanged = ImGui::DragScalarN("centre mm", ImGuiDataType_Double, &pose.centreMm.x, 3,
                                          0.5f, nullptr, nullptr, "%.1f");
    itemTooltip("Centre in world mm (patient LPS, METHOD §0).");
    const double minSize = 0.0;
    const double maxSize = 1000.0;
    poseChanged |= ImGui::DragScalarN("size mm", ImGuiDataType_Double, &pose.sizeMm.x, 3, 0.5f,
                                      &minSize, &maxSize, "%.1f");
    itemTooltip("Full extents along the shape's local axes, mm (a sphere uses x as its diameter).");
    dvec3 euler = eulerDegFromRotation(pose.rotation);
    if (ImGui::DragScalarN("rotation deg", ImGuiDataType_Double, &euler.x, 3, 0.5f, nullptr,
                           nullptr, "%.1f")) {
        pose.rotation = rotationFromEulerDeg(euler);
        poseChanged = true;
    }
    itemTooltip("Euler angles x, y, z in degrees: Rz * Ry * Rx (renderer/focal/focal_shape.h).");
    if (ImGui::Button("place at cursor")) {
        placeFocalAtCursor(state);
        pose = scene.focal.pose();
        changed = true;
    }
    itemTooltip("Centre the focal shape on the 3D cursor (paper §6 workflow).");
    if (poseChanged) {
        scene.focal.setPose(pose);
        changed = true;
    }
    changed |= enumCombo("focal mode", f.mode, {FocalMode::Dvr, FocalMode::Mip, FocalMode::Iso});
    itemTooltip("Rendering inside the focal region (METHOD §6): dvr, mip or iso.");
    if (f.mode == FocalMode::Iso) {
        changed |=
            ImGui::DragFloat("focal iso HU", &f.iso.valueHu, 2.0f, -1100.0f, 3000.0f, "%.0f");
        itemTooltip("Isosurface value inside the focal region, HU (METHOD §6 iso).");
    }
    changed |= ImGui::Checkbox("shading##focal", &f.shading);
    itemTooltip("Blinn-Phong headlight inside the focal region (METHOD §4).");
    changed |= ImGui::SliderFloat("outline px", &f.outlineWidthPx, 0.0f, 4.0f, "%.1f");
    itemTooltip("Thin outline of the focal border in the image, pixels (0 = off).");
    changed |= tfPresetButtons("focal", scene.focalTf);
    return changed;
}

bool drawRenderingPanel(AppState& state) {
    RenderSettings& r = state.edit.scene.settings;
    bool changed = false;
    changed |= ImGui::Checkbox("auto step", &r.sampling.stepAuto);
    itemTooltip(
        "h = the context mode's default step: 0.25 voxel (s_min) for boundary, 0.5 for the other "
        "modes, the fastest points at RMSE <= 1/255 in docs/BENCHMARKS.md (METHOD §1).");
    if (r.sampling.stepAuto && state.hasVolume()) {
        ImGui::SameLine();
        ImGui::TextDisabled("h = %.3f mm", resolvedStepMm(r, state.data.volume->minSpacingMm()));
    }
    ImGui::BeginDisabled(r.sampling.stepAuto);
    changed |= ImGui::SliderFloat("step mm", &r.sampling.stepMm, 0.05f, 4.0f, "%.2f",
                                  ImGuiSliderFlags_Logarithmic);
    ImGui::EndDisabled();
    itemTooltip("Sample spacing h along the ray, mm (METHOD §1); used when auto step is off.");
    changed |= ImGui::Checkbox("jitter", &r.sampling.jitter);
    itemTooltip("Per-pixel lattice offset j from the pixel hash (METHOD §1).");
    ImGui::SameLine();
    changed |= ImGui::Checkbox("reference", &r.sampling.reference);
    itemTooltip(
        "Reference mode: double, h = s_min/16, TF from control points, no jitter, "
        "termination or skipping (METHOD §4). Slow.");
    changed |= ImGui::SliderFloat("early termination", &r.sampling.earlyTerminationEps, 0.0f, 0.1f,
                                  "%.4f");
    itemTooltip("Stop when transmittance T <= e; 0 disables (METHOD §4).");
    changed |= ImGui::Checkbox("brick skipping", &r.skip.bricks);
    itemTooltip("Empty-space skipping over 8^3 bricks; the same image bit for bit (METHOD §7).");
    changed |= enumCombo("debug view", r.debug,
                         {DebugView::None, DebugView::Depth, DebugView::GradientMagnitude,
                          DebugView::Mask, DebugView::BrickOccupancy, DebugView::SamplesPerPixel});
    itemTooltip("Replace the picture by one stage's data (METHOD §7).");
    return changed;
}

}  // namespace focal::app
