// TF editor widget (see the header): ImGui 1.86 draw list over an InvisibleButton; the math and the
// label objects are in app/core/tf_edit (unit-tested). METHOD §3: alpha per h_ref mm.
// Choices: the curve is drawn from the exact TF (evaluate), one sample per pixel column.
#include "app/gui/tf_editor.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/gui/imgui_helpers.h"

namespace focal::app {

namespace {

ImU32 rgba(const vec3& c, float a) {
    auto b = [](float v) { return int(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
    return IM_COL32(b(c.x), b(c.y), b(c.z), b(a));
}

void markEdited(TransferFunction& tf) {
    if (tf.name.rfind("edited ", 0) != 0) {
        tf.name = "edited " + (tf.name.empty() ? std::string("tf") : tf.name);
    }
}

bool presetButtons(TransferFunction& tf) {
    bool changed = false;
    const struct {
        const char* label;
        TransferFunction (*make)();
    } presets[] = {{"soft tissue", tfPresetSoftTissue},
                   {"contrast vessels", tfPresetContrastVessels},
                   {"bone", tfPresetBone}};
    for (const auto& p : presets) {
        if (&p != &presets[0]) {
            ImGui::SameLine();
        }
        if (ImGui::SmallButton(p.label)) {
            tf = p.make();
            changed = true;
        }
    }
    itemTooltip("CT presets (METHOD §3): piecewise-linear RGBA over HU, alpha per h_ref mm.");
    return changed;
}

// "add label object": a label present in the label volume, with name, colour, opacity and the
// enabled flag; the object goes through tf_edit (addObject / makeLabelObject) like every TF edit.
bool drawAddLabelObject(TransferFunction& tf, const std::vector<LabelCount>* labels,
                        TfEditorState& ui, float scale) {
    if (labels == nullptr) {
        ImGui::TextDisabled("label objects: no label volume (load one in the Data panel)");
        return false;
    }
    if (labels->empty()) {
        ImGui::TextDisabled("label objects: the label volume holds no label 0 ... %d",
                            TransferFunction::kMaxLabel);
        return false;
    }
    if (ui.newLabelFor < 0) {
        // First use: the first label above 0 (0 is usually the background).
        const auto it = std::find_if(labels->begin(), labels->end(),
                                     [](const LabelCount& l) { return l.label > 0; });
        ui.newLabelPick = it == labels->end() ? 0 : int(it - labels->begin());
    }
    ui.newLabelPick = std::clamp(ui.newLabelPick, 0, int(labels->size()) - 1);
    const LabelCount& pick = (*labels)[std::size_t(ui.newLabelPick)];
    if (ui.newLabelFor != pick.label) {
        // A new pick refills the fields with that label's name and default colour.
        ui.newLabelFor = pick.label;
        std::snprintf(ui.newLabelName, sizeof ui.newLabelName, "%s",
                      labelDisplayName(pick).c_str());
        ui.newLabelColour = defaultLabelColour(pick.label);
    }
    char current[96];
    std::snprintf(current, sizeof current, "%d  %s", pick.label, labelDisplayName(pick).c_str());
    ImGui::TextDisabled("new label object");
    ImGui::SetNextItemWidth(160.0f * scale);
    if (ImGui::BeginCombo("label", current)) {
        for (std::size_t i = 0; i < labels->size(); ++i) {
            const LabelCount& l = (*labels)[i];
            char item[128];
            std::snprintf(item, sizeof item, "%d  %s  (%llu voxels)%s", l.label,
                          labelDisplayName(l).c_str(), static_cast<unsigned long long>(l.voxels),
                          findLabelObject(tf, l.label) >= 0 ? "  [has object]" : "");
            if (ImGui::Selectable(item, int(i) == ui.newLabelPick)) {
                ui.newLabelPick = int(i);
            }
        }
        ImGui::EndCombo();
    }
    itemTooltip(
        "A label value present in the label volume (METHOD §3: a label object contains the "
        "samples whose nearest label voxel has this value; tested before HU objects).");
    ImGui::SetNextItemWidth(120.0f * scale);
    ImGui::InputText("##labelname", ui.newLabelName, sizeof ui.newLabelName);
    ImGui::SameLine();
    ImGui::ColorEdit3("##labelcolour", &ui.newLabelColour.x,
                      ImGuiColorEditFlags_NoInputs | ImGuiColorEditFlags_Float);
    ImGui::SameLine();
    ImGui::Checkbox("enabled##label", &ui.newLabelEnabled);
    ImGui::SetNextItemWidth(120.0f * scale);
    ImGui::SliderFloat("opacity##label", &ui.newLabelOpacity, 0.0f, 1.0f, "%.3f");
    itemTooltip("The new object's opacity per h_ref mm (METHOD §3).");
    ImGui::SameLine();
    bool changed = false;
    if (ImGui::SmallButton("add label object")) {
        addObject(tf, makeLabelObject(ui.newLabelName, pick.label, ui.newLabelColour,
                                      ui.newLabelOpacity, ui.newLabelEnabled));
        changed = true;
    }
    itemTooltip("Adds the label object (undo: Ctrl+Z). The first enabled object of a label wins.");
    return changed;
}

}  // namespace

bool drawTfEditor(const char* id, TransferFunction& tf, const Histogram& histogram,
                  const std::vector<LabelCount>* labels, TfEditorState& ui) {
    ImGui::PushID(id);
    const bool preset = presetButtons(tf);
    bool changed = false;
    if (ui.rangeFromHistogram && !histogram.counts.empty()) {
        ui.viewLoHu = float(histogram.lo);
        ui.viewHiHu = float(std::max(histogram.hi, histogram.lo + 1.0));
        ui.rangeFromHistogram = false;
    }
    // The UI scale as the font shows it (13 px at scale 1; high DPI multiplies it).
    const float scale = ImGui::GetFontSize() / 13.0f;
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 size(std::max(50.0f, ImGui::GetContentRegionAvail().x), 130.0f * scale);
    ImGui::InvisibleButton("plot", size,
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
    const bool hovered = ImGui::IsItemHovered();
    TfPlot plot;
    plot.loHu = ui.viewLoHu;
    plot.hiHu = ui.viewHiHu;
    plot.widthPx = size.x;
    plot.heightPx = size.y;
    plot.scale = ui.scale;
    const ImGuiIO& io = ImGui::GetIO();
    const float mx = io.MousePos.x - origin.x;
    const float my = io.MousePos.y - origin.y;

    // Interaction.
    if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
        if (hitTestPoint(tf, plot, mx, my) < 0) {
            ui.selected = addPoint(tf, plot.huFromX(mx), plot.alphaFromY(my));
            changed = true;
        }
    } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && !io.KeyCtrl) {
        ui.dragging = hitTestPoint(tf, plot, mx, my);
        if (ui.dragging >= 0) {
            ui.selected = ui.dragging;
        }
    }
    if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right)) {
        const int hit = hitTestPoint(tf, plot, mx, my);
        if (hit >= 0 && removePoint(tf, hit)) {
            ui.selected = -1;
            changed = true;
        } else if (hit < 0) {
            ui.shiftScaleDrag = true;
        }
    }
    if (hovered && io.KeyCtrl && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
        ui.shiftScaleDrag = true;
    }
    if (ui.dragging >= 0 && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        if (io.MouseDelta.x != 0.0f || io.MouseDelta.y != 0.0f) {
            changed |= movePoint(tf, ui.dragging, plot.huFromX(mx), plot.alphaFromY(my));
        }
    } else {
        ui.dragging = -1;
    }
    if (ui.shiftScaleDrag &&
        (ImGui::IsMouseDown(ImGuiMouseButton_Right) || ImGui::IsMouseDown(ImGuiMouseButton_Left))) {
        if (io.MouseDelta.x != 0.0f || io.MouseDelta.y != 0.0f) {
            const ShiftScale d = shiftScaleFromDrag(plot, io.MouseDelta.x, io.MouseDelta.y);
            float centre = 0.5f * (plot.loHu + plot.hiHu);
            if (!tf.points.empty()) {
                centre = 0.5f * (tf.points.front().valueHu + tf.points.back().valueHu);
            }
            shiftScale(tf, d.shiftHu, d.scale, centre);
            changed = true;
        }
    } else {
        ui.shiftScaleDrag = false;
    }
    if (hovered) {
        char tip[96];
        std::snprintf(tip, sizeof tip, "%.0f HU, opacity %.4f per h_ref", plot.huFromX(mx),
                      plot.alphaFromY(my));
        ImGui::SetTooltip(
            "%s\nDrag a point; double-click adds, right-click removes.\nRight-drag or "
            "Ctrl+drag: shift (x) and widen (y) the whole TF (METHOD §3).",
            tip);
    }

    // Drawing.
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const ImVec2 hi(origin.x + size.x, origin.y + size.y);
    draw->AddRectFilled(origin, hi, IM_COL32(20, 22, 28, 255));
    if (!histogram.counts.empty()) {
        const std::vector<float> bars = logHistogramHeights(histogram.counts);
        const double bw = histogram.binWidth();
        for (std::size_t i = 0; i < bars.size(); ++i) {
            const float x0 = plot.xFromHu(float(histogram.lo + bw * double(i)));
            const float x1 = plot.xFromHu(float(histogram.lo + bw * double(i + 1)));
            if (x1 < 0.0f || x0 > size.x || bars[i] <= 0.0f) {
                continue;
            }
            draw->AddRectFilled(
                ImVec2(origin.x + std::max(x0, 0.0f), origin.y + size.y * (1.0f - bars[i])),
                ImVec2(origin.x + std::min(std::max(x1, x0 + 1.0f), size.x), hi.y),
                IM_COL32(90, 90, 100, 140));
        }
    }
    for (const TfObject& o : tf.objects) {
        if (o.kind != TfObjectKind::HuInterval) {
            continue;
        }
        const float x0 = std::clamp(plot.xFromHu(o.loHu), 0.0f, size.x);
        const float x1 = std::clamp(plot.xFromHu(o.hiHu), 0.0f, size.x);
        draw->AddRectFilled(ImVec2(origin.x + x0, origin.y),
                            ImVec2(origin.x + std::max(x1, x0 + 1.0f), origin.y + 8.0f * scale),
                            rgba(o.colour, o.enabled ? 0.9f : 0.3f));
    }
    ImVec2 prev;
    for (int x = 0; x <= int(size.x); ++x) {
        const dvec4 c = tf.evaluate(double(plot.huFromX(float(x))));
        const ImVec2 p(origin.x + float(x), origin.y + plot.yFromAlpha(float(c.w)));
        draw->AddLine(ImVec2(p.x, p.y), ImVec2(p.x, hi.y),
                      rgba(vec3(float(c.x), float(c.y), float(c.z)), 0.35f));
        if (x > 0) {
            draw->AddLine(prev, p, IM_COL32(235, 235, 235, 255), 1.5f);
        }
        prev = p;
    }
    for (std::size_t i = 0; i < tf.points.size(); ++i) {
        const TfPoint& p = tf.points[i];
        const ImVec2 c(origin.x + plot.xFromHu(p.valueHu), origin.y + plot.yFromAlpha(p.alpha));
        draw->AddCircleFilled(c, 5.0f * scale, rgba(p.colour, 1.0f));
        draw->AddCircle(c, 5.0f * scale,
                        int(i) == ui.selected ? IM_COL32(255, 220, 0, 255) : IM_COL32_WHITE, 12,
                        1.5f);
    }
    draw->AddRect(origin, hi, IM_COL32(120, 120, 130, 255));

    // Controls under the plot.
    int s = int(ui.scale);
    ImGui::RadioButton("linear", &s, int(OpacityScale::Linear));
    ImGui::SameLine();
    ImGui::RadioButton("log opacity", &s, int(OpacityScale::Log));
    itemTooltip("Opacity axis: linear, or log over 3 decades (alpha per h_ref mm, METHOD §3).");
    ui.scale = OpacityScale(s);
    ImGui::SameLine();
    if (ImGui::SmallButton("fit range")) {
        ui.rangeFromHistogram = true;
    }
    itemTooltip("Plot the volume's value range (HU).");
    ImGui::DragFloatRange2("plot HU", &ui.viewLoHu, &ui.viewHiHu, 5.0f, -4000.0f, 6000.0f, "%.0f");
    itemTooltip("HU range shown on the x axis (display only).");
    if (ui.selected >= 0 && std::size_t(ui.selected) < tf.points.size()) {
        TfPoint& p = tf.points[std::size_t(ui.selected)];
        float hu = p.valueHu;
        float alpha = p.alpha;
        if (ImGui::DragFloat("point HU", &hu, 1.0f, -4000.0f, 6000.0f, "%.0f") ||
            ImGui::SliderFloat("point opacity", &alpha, 0.0f, 1.0f, "%.4f",
                               ImGuiSliderFlags_Logarithmic)) {
            changed |= movePoint(tf, ui.selected, hu, alpha);
        }
        itemTooltip("Selected control point: value in HU, opacity per h_ref mm (METHOD §3).");
        changed |= ImGui::ColorEdit3("point colour", &tf.points[std::size_t(ui.selected)].colour.x,
                                     ImGuiColorEditFlags_Float);
        itemTooltip("Linear, non-premultiplied RGB of the point (METHOD §3).");
    }
    float href = tf.hRefMm;
    if (ImGui::DragFloat("h_ref mm", &href, 0.05f, 0.05f, 20.0f, "%.2f") && href > 0.0f) {
        tf.hRefMm = href;
        changed = true;
    }
    itemTooltip("Alpha is the opacity of a slab this thick, mm (METHOD §3 step correction).");

    // Named objects: HU ranges and labels, each with a colour.
    ImGui::TextDisabled("objects (HU ranges, labels)");
    int remove = -1;
    for (std::size_t i = 0; i < tf.objects.size(); ++i) {
        TfObject& o = tf.objects[i];
        ImGui::PushID(int(i));
        changed |= ImGui::Checkbox("##on", &o.enabled);
        ImGui::SameLine();
        changed |= ImGui::ColorEdit3("##c", &o.colour.x,
                                     ImGuiColorEditFlags_NoInputs | ImGuiColorEditFlags_Float);
        ImGui::SameLine();
        ImGui::Text("%s", o.name.c_str());
        ImGui::SameLine();
        if (ImGui::SmallButton("x")) {
            remove = int(i);
        }
        if (o.kind == TfObjectKind::HuInterval) {
            changed |=
                ImGui::DragFloatRange2("HU", &o.loHu, &o.hiHu, 2.0f, -4000.0f, 6000.0f, "%.0f");
            itemTooltip("The object's HU interval [lo, hi] (METHOD §3 objects).");
            changed |= ImGui::DragFloat("soft edge HU", &o.softEdgeHu, 0.5f, 0.0f, 500.0f, "%.0f");
            itemTooltip("Linear fall-off width outside [lo, hi], HU (METHOD §3).");
        } else {
            ImGui::Text("label %d", o.label);
            if (labels != nullptr) {
                const bool present =
                    std::any_of(labels->begin(), labels->end(),
                                [&](const LabelCount& l) { return l.label == o.label; });
                if (!present) {
                    ImGui::SameLine();
                    ImGui::TextDisabled("(not in the label volume)");
                }
            }
        }
        changed |= ImGui::SliderFloat("opacity", &o.opacity, 0.0f, 1.0f, "%.3f");
        itemTooltip("Object opacity per h_ref mm (METHOD §3).");
        ImGui::PopID();
    }
    if (remove >= 0) {
        changed |= removeObject(tf, remove);
    }
    ImGui::SetNextItemWidth(100.0f * scale);
    ImGui::InputText("##name", ui.newObjectName, sizeof ui.newObjectName);
    ImGui::SameLine();
    if (ImGui::SmallButton("add object")) {
        const float lo = 0.5f * (ui.viewLoHu + ui.viewHiHu);
        tf.objects.push_back(
            makeIntervalObject(ui.newObjectName, lo, lo + 100.0f, vec3(1.0f, 0.3f, 0.2f), 0.5f));
        changed = true;
    }
    itemTooltip("A named HU-interval object with its own colour and opacity (METHOD §3).");
    changed |= drawAddLabelObject(tf, labels, ui, scale);
    if (changed) {
        markEdited(tf);
    }
    ImGui::PopID();
    return changed || preset;
}

}  // namespace focal::app
