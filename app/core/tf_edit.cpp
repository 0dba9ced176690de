// TF editing math (see the header). Every operation keeps TransferFunction::validate() clean:
// points sorted, values finite, alpha and colour in [0, 1].
// METHOD §3. Choices: log opacity over 3 decades; colour of a new point from the base TF there.
#include "app/core/tf_edit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace focal::app {

float TfPlot::xFromHu(float hu) const {
    const float span = hiHu > loHu ? hiHu - loHu : 1.0f;
    return (hu - loHu) / span * widthPx;
}

float TfPlot::huFromX(float xPx) const {
    const float span = hiHu > loHu ? hiHu - loHu : 1.0f;
    return loHu + xPx / std::max(widthPx, 1.0f) * span;
}

float TfPlot::yFromAlpha(float alpha) const {
    float f = std::clamp(alpha, 0.0f, 1.0f);
    if (scale == OpacityScale::Log) {
        f = f <= kLogFloor ? 0.0f : std::log10(f / kLogFloor) / std::log10(1.0f / kLogFloor);
    }
    return (1.0f - f) * heightPx;
}

float TfPlot::alphaFromY(float yPx) const {
    const float f = std::clamp(1.0f - yPx / std::max(heightPx, 1.0f), 0.0f, 1.0f);
    if (scale == OpacityScale::Log) {
        return f <= 0.0f ? 0.0f : kLogFloor * std::pow(1.0f / kLogFloor, f);
    }
    return f;
}

int hitTestPoint(const TransferFunction& tf, const TfPlot& plot, float xPx, float yPx,
                 float radiusPx) {
    int best = -1;
    float bestD2 = radiusPx * radiusPx;
    for (std::size_t i = 0; i < tf.points.size(); ++i) {
        const float dx = plot.xFromHu(tf.points[i].valueHu) - xPx;
        const float dy = plot.yFromAlpha(tf.points[i].alpha) - yPx;
        const float d2 = dx * dx + dy * dy;
        if (d2 <= bestD2) {
            bestD2 = d2;
            best = int(i);
        }
    }
    return best;
}

int addPoint(TransferFunction& tf, float hu, float alpha) {
    TfPoint p;
    p.valueHu = hu;
    p.alpha = std::clamp(alpha, 0.0f, 1.0f);
    if (!tf.points.empty()) {
        TransferFunction base = tf;
        base.objects.clear();
        const dvec4 c = base.evaluate(double(hu));
        p.colour = glm::clamp(vec3(float(c.x), float(c.y), float(c.z)), vec3(0.0f), vec3(1.0f));
    }
    const auto at = std::upper_bound(tf.points.begin(), tf.points.end(), hu,
                                     [](float v, const TfPoint& q) { return v < q.valueHu; });
    const auto index = at - tf.points.begin();
    tf.points.insert(at, p);
    return int(index);
}

bool removePoint(TransferFunction& tf, int index) {
    if (index < 0 || std::size_t(index) >= tf.points.size() || tf.points.size() <= 2) {
        return false;
    }
    tf.points.erase(tf.points.begin() + index);
    return true;
}

bool movePoint(TransferFunction& tf, int index, float hu, float alpha) {
    if (index < 0 || std::size_t(index) >= tf.points.size() || !std::isfinite(hu)) {
        return false;
    }
    const std::size_t i = std::size_t(index);
    float lo = -1.0e6f;
    float hi = 1.0e6f;
    if (i > 0) {
        lo = tf.points[i - 1].valueHu;
    }
    if (i + 1 < tf.points.size()) {
        hi = tf.points[i + 1].valueHu;
    }
    tf.points[i].valueHu = std::clamp(hu, lo, hi);
    tf.points[i].alpha = std::isfinite(alpha) ? std::clamp(alpha, 0.0f, 1.0f) : 0.0f;
    return true;
}

void shiftScale(TransferFunction& tf, float shiftHu, float scale, float centreHu) {
    if (!(scale > 0.0f) || !std::isfinite(scale) || !std::isfinite(shiftHu)) {
        return;
    }
    auto map = [&](float v) { return centreHu + scale * (v - centreHu) + shiftHu; };
    for (TfPoint& p : tf.points) {
        p.valueHu = map(p.valueHu);  // monotone, so the order is kept
    }
    for (TfObject& o : tf.objects) {
        if (o.kind == TfObjectKind::HuInterval) {
            o.loHu = map(o.loHu);
            o.hiHu = map(o.hiHu);
            o.softEdgeHu *= scale;
        }
    }
}

ShiftScale shiftScaleFromDrag(const TfPlot& plot, float dxPx, float dyPx) {
    ShiftScale s;
    s.shiftHu = (plot.hiHu - plot.loHu) / std::max(plot.widthPx, 1.0f) * dxPx;
    s.scale = std::pow(1.01f, -dyPx);
    return s;
}

std::vector<float> logHistogramHeights(const std::vector<std::uint64_t>& counts) {
    std::vector<float> out(counts.size(), 0.0f);
    std::uint64_t maxCount = 0;
    for (std::uint64_t c : counts) {
        maxCount = std::max(maxCount, c);
    }
    if (maxCount == 0) {
        return out;
    }
    const double denom = std::log1p(double(maxCount));
    for (std::size_t i = 0; i < counts.size(); ++i) {
        out[i] = float(std::log1p(double(counts[i])) / denom);
    }
    return out;
}

TfObject makeIntervalObject(const std::string& name, float loHu, float hiHu, const vec3& colour,
                            float opacity) {
    TfObject o;
    o.name = name;
    o.kind = TfObjectKind::HuInterval;
    o.loHu = std::min(loHu, hiHu);
    o.hiHu = std::max(loHu, hiHu);
    o.colour = glm::clamp(colour, vec3(0.0f), vec3(1.0f));
    o.opacity = std::clamp(opacity, 0.0f, 1.0f);
    return o;
}

std::vector<LabelCount> labelsPresent(const Volume& labels) {
    std::vector<std::uint64_t> counts(std::size_t(TransferFunction::kMaxLabel) + 1, 0);
    // Negative values and values above kMaxLabel cannot be named by an object: not listed.
    for (const std::int16_t v : labels.int16Voxels()) {
        if (v >= 0 && std::size_t(v) < counts.size()) {
            ++counts[std::size_t(v)];
        }
    }
    std::vector<LabelCount> out;
    for (std::size_t l = 0; l < counts.size(); ++l) {
        if (counts[l] > 0) {
            out.push_back(LabelCount{int(l), counts[l], {}});
        }
    }
    return out;
}

std::string labelDisplayName(const LabelCount& label) {
    return label.name.empty() ? "label " + std::to_string(label.label) : label.name;
}

vec3 defaultLabelColour(int label) {
    // Twelve hues far apart; label 0 (usually background) gets grey so it reads as "nothing".
    static constexpr std::array<std::array<float, 3>, 12> kPalette{{{0.90f, 0.30f, 0.25f},
                                                                    {0.95f, 0.65f, 0.20f},
                                                                    {0.30f, 0.75f, 0.30f},
                                                                    {0.25f, 0.55f, 0.95f},
                                                                    {0.85f, 0.85f, 0.30f},
                                                                    {0.70f, 0.35f, 0.85f},
                                                                    {0.30f, 0.85f, 0.85f},
                                                                    {0.95f, 0.45f, 0.70f},
                                                                    {0.60f, 0.45f, 0.30f},
                                                                    {0.55f, 0.80f, 0.55f},
                                                                    {0.45f, 0.45f, 0.80f},
                                                                    {0.80f, 0.60f, 0.55f}}};
    if (label <= 0) {
        return vec3(0.5f);
    }
    const auto& c = kPalette[std::size_t(label - 1) % kPalette.size()];
    return vec3(c[0], c[1], c[2]);
}

TfObject makeLabelObject(const std::string& name, int label, const vec3& colour, float opacity,
                         bool enabled) {
    if (label < 0 || label > TransferFunction::kMaxLabel) {
        throw std::invalid_argument("label object: label must be 0 ... " +
                                    std::to_string(TransferFunction::kMaxLabel) + ", got " +
                                    std::to_string(label));
    }
    TfObject o;
    o.name = name;
    o.kind = TfObjectKind::Label;
    o.label = label;
    o.colour = glm::clamp(colour, vec3(0.0f), vec3(1.0f));
    o.opacity = std::isfinite(opacity) ? std::clamp(opacity, 0.0f, 1.0f) : 0.0f;
    o.enabled = enabled;
    return o;
}

int addObject(TransferFunction& tf, TfObject object) {
    tf.objects.push_back(std::move(object));
    return int(tf.objects.size()) - 1;
}

bool removeObject(TransferFunction& tf, int index) {
    if (index < 0 || std::size_t(index) >= tf.objects.size()) {
        return false;
    }
    tf.objects.erase(tf.objects.begin() + index);
    return true;
}

int findLabelObject(const TransferFunction& tf, int label) {
    for (std::size_t i = 0; i < tf.objects.size(); ++i) {
        if (tf.objects[i].kind == TfObjectKind::Label && tf.objects[i].label == label) {
            return int(i);
        }
    }
    return -1;
}

}  // namespace focal::app
