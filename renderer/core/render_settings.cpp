// Enum names, RenderSettings::validate() and the default step (METHOD §1, §3-§7 parameter ranges).
// A NaN or out-of-range value falls back to its default or to the nearest bound; each change is
// reported as "field: was X, now Y" so that the CLI and the GUI can show it.
#include "renderer/core/render_settings.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace focal {
namespace {

template <typename E, std::size_t N>
std::optional<E> lookup(const std::array<std::pair<E, std::string_view>, N>& table,
                        std::string_view s) {
    for (const auto& [e, name] : table) {
        if (name == s) {
            return e;
        }
    }
    return std::nullopt;
}

template <typename E, std::size_t N>
std::string_view nameOf(const std::array<std::pair<E, std::string_view>, N>& table, E e) {
    for (const auto& [v, name] : table) {
        if (v == e) {
            return name;
        }
    }
    return "unknown";
}

template <typename E, std::size_t N>
std::string joinNames(const std::array<std::pair<E, std::string_view>, N>& table) {
    std::string out;
    for (const auto& [e, name] : table) {
        if (!out.empty()) {
            out += ", ";
        }
        out += name;
    }
    return out;
}

constexpr std::array<std::pair<ContextMode, std::string_view>, 5> kContextNames{{
    {ContextMode::Boundary, "boundary"},
    {ContextMode::Dmip, "dmip"},
    {ContextMode::Iso, "iso"},
    {ContextMode::Dvr, "dvr"},
    {ContextMode::Off, "off"},
}};
constexpr std::array<std::pair<FrontTreatment, std::string_view>, 4> kFrontNames{{
    {FrontTreatment::Auto, "auto"},
    {FrontTreatment::Composite, "composite"},
    {FrontTreatment::Ghost, "ghost"},
    {FrontTreatment::Cut, "cut"},
}};
constexpr std::array<std::pair<FocalMode, std::string_view>, 3> kFocalNames{{
    {FocalMode::Dvr, "dvr"},
    {FocalMode::Mip, "mip"},
    {FocalMode::Iso, "iso"},
}};
constexpr std::array<std::pair<DebugView, std::string_view>, 6> kDebugNames{{
    {DebugView::None, "none"},
    {DebugView::Depth, "depth"},
    {DebugView::GradientMagnitude, "gradient-magnitude"},
    {DebugView::Mask, "mask"},
    {DebugView::BrickOccupancy, "brick-occupancy"},
    {DebugView::SamplesPerPixel, "samples-per-pixel"},
}};

std::string fmt(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// Replaces a NaN/Inf by `fallback` and clamps into [lo, hi]; warns when the value changed.
void clampField(std::vector<std::string>& warnings, const char* name, float& v, float lo, float hi,
                float fallback) {
    const float before = v;
    if (!std::isfinite(v)) {
        v = fallback;
    }
    v = std::fmin(std::fmax(v, lo), hi);
    if (!(before == v)) {
        warnings.push_back(std::string(name) + ": was " + fmt(before) + ", now " + fmt(v));
    }
}

void clampColour(std::vector<std::string>& warnings, const char* name, vec3& c) {
    for (int i = 0; i < 3; ++i) {
        const std::string field = std::string(name) + "[" + std::to_string(i) + "]";
        clampField(warnings, field.c_str(), c[i], 0.0f, 1.0f, 0.0f);
    }
}

void validateIso(std::vector<std::string>& w, const std::string& prefix, IsoSettings& iso) {
    clampField(w, (prefix + ".value").c_str(), iso.valueHu, -1e30f, 1e30f, 0.0f);
    clampColour(w, (prefix + ".colour").c_str(), iso.colour);
    clampField(w, (prefix + ".opacity").c_str(), iso.opacity, 0.0f, 1.0f, 1.0f);
}

}  // namespace

std::string_view toString(ContextMode m) {
    return nameOf(kContextNames, m);
}
std::string_view toString(FrontTreatment f) {
    return nameOf(kFrontNames, f);
}
std::string_view toString(FocalMode m) {
    return nameOf(kFocalNames, m);
}
std::string_view toString(DebugView v) {
    return nameOf(kDebugNames, v);
}
std::optional<ContextMode> contextModeFromString(std::string_view s) {
    return lookup(kContextNames, s);
}
std::optional<FrontTreatment> frontTreatmentFromString(std::string_view s) {
    return lookup(kFrontNames, s);
}
std::optional<FocalMode> focalModeFromString(std::string_view s) {
    return lookup(kFocalNames, s);
}
std::optional<DebugView> debugViewFromString(std::string_view s) {
    return lookup(kDebugNames, s);
}

template <>
std::string validNames<ContextMode>() {
    return joinNames(kContextNames);
}
template <>
std::string validNames<FrontTreatment>() {
    return joinNames(kFrontNames);
}
template <>
std::string validNames<FocalMode>() {
    return joinNames(kFocalNames);
}
template <>
std::string validNames<DebugView>() {
    return joinNames(kDebugNames);
}

FrontTreatment defaultFront(ContextMode m) {
    switch (m) {
        case ContextMode::Dmip:
        case ContextMode::Iso:
            return FrontTreatment::Cut;
        case ContextMode::Boundary:
        case ContextMode::Dvr:
        case ContextMode::Off:
            return FrontTreatment::Composite;
    }
    return FrontTreatment::Composite;
}

FrontTreatment resolveFront(ContextMode m, FrontTreatment f) {
    return f == FrontTreatment::Auto ? defaultFront(m) : f;
}

std::vector<std::string> RenderSettings::validate() {
    std::vector<std::string> w;
    // Sampling: h must be positive and finite; tiny steps are allowed (1e-4 voxel is a stress case)
    // but are bounded below by the renderer relative to s_min.
    clampField(w, "sampling.step_mm", sampling.stepMm, 1e-6f, 1e4f, 0.5f);
    clampField(w, "sampling.early_termination", sampling.earlyTerminationEps, 0.0f, 1.0f,
               1.0f / 255.0f);
    clampField(w, "lighting.ambient", lighting.ambient, 0.0f, 1.0f, 0.3f);
    clampField(w, "lighting.diffuse", lighting.diffuse, 0.0f, 1.0f, 0.7f);
    clampField(w, "lighting.specular", lighting.specular, 0.0f, 1.0f, 0.3f);
    clampField(w, "lighting.shininess", lighting.shininess, 1.0f, 1024.0f, 32.0f);

    clampField(w, "context.ghost", context.ghostFactor, 0.0f, 1.0f, 0.3f);
    clampField(w, "context.boundary.kn", context.boundary.kn, 0.0f, 100.0f, 0.3f);
    clampField(w, "context.boundary.ks", context.boundary.ks, 0.0f, 100.0f, 1.0f);
    clampField(w, "context.boundary.n", context.boundary.n, 0.0f, 256.0f, 2.0f);
    auto& d = context.dmip;
    clampField(w, "context.dmip.kd", d.kd, 0.0f, 1.0f, 0.6f);
    clampField(w, "context.dmip.window_lo", d.windowLoHu, -1e30f, 1e30f, -100.0f);
    clampField(w, "context.dmip.window_hi", d.windowHiHu, -1e30f, 1e30f, 300.0f);
    if (!(d.windowHiHu > d.windowLoHu)) {
        const float before = d.windowHiHu;
        // lo + 1 is lo itself beyond 2^24 (1e30 + 1 == 1e30 left hi == lo, a zero-width window
        // that presets then refused: found by `focal stress`); the next float always moves.
        d.windowHiHu =
            std::max(d.windowLoHu + 1.0f,
                     std::nextafter(d.windowLoHu, std::numeric_limits<float>::infinity()));
        if (d.windowHiHu > 1e30f) {  // lo was the largest allowed: move lo below it instead
            d.windowHiHu = 1e30f;
            d.windowLoHu = std::nextafter(d.windowHiHu, -std::numeric_limits<float>::infinity());
        }
        w.push_back("context.dmip.window_hi: was " + fmt(before) + " (not above window_lo), now " +
                    fmt(d.windowHiHu));
    }
    clampField(w, "context.dmip.opacity_scale", d.opacityScale, 0.0f, 1.0f, 1.0f);
    clampColour(w, "context.dmip.colour_lo", d.colourLo);
    clampColour(w, "context.dmip.colour_hi", d.colourHi);
    validateIso(w, "context.iso", context.iso);

    validateIso(w, "focal.iso", focal.iso);
    clampField(w, "focal.mip.opacity_scale", focal.mip.opacityScale, 0.0f, 1.0f, 1.0f);
    clampField(w, "focal.outline_width_px", focal.outlineWidthPx, 0.0f, 16.0f, 0.0f);
    clampColour(w, "focal.outline_colour", focal.outlineColour);

    if (skip.brickSize < 2 || skip.brickSize > 64) {
        const int before = skip.brickSize;
        skip.brickSize = std::clamp(skip.brickSize, 2, 64);
        w.push_back("skip.brick_size: was " + std::to_string(before) + ", now " +
                    std::to_string(skip.brickSize));
    }
    return w;
}

double defaultStepVoxels(ContextMode m) {
    return m == ContextMode::Boundary ? 0.25 : 0.5;
}

double resolvedStepMm(const RenderSettings& s, double sMinMm) {
    if (s.sampling.reference) {
        return sMinMm / 16.0;
    }
    const double h = s.sampling.stepAuto ? defaultStepVoxels(s.context.mode) * sMinMm
                                         : static_cast<double>(s.sampling.stepMm);
    return std::fmax(h, 1e-4 * sMinMm);
}

}  // namespace focal
