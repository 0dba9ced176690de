// TransferFunction: piecewise-linear RGBA over the value with alpha per h_ref, named objects (HU
// intervals with soft edges, or labels), the exact evaluation, a zero-exact baked LUT and the
// opacity step correction (METHOD §3). Choices: constant extrapolation; soft edges blend linearly.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

#include "renderer/core/math.h"

namespace focal {

using glm::dvec4;

// One control point: colour is linear, non-premultiplied RGB in [0, 1]; alpha is the opacity of
// a slab h_ref mm thick, in [0, 1].
struct TfPoint {
    float valueHu = 0.0f;
    vec3 colour{1.0f};
    float alpha = 0.0f;
};

enum class TfObjectKind : std::uint8_t { HuInterval, Label };
std::string_view toString(TfObjectKind k);  // "interval", "label"
std::optional<TfObjectKind> tfObjectKindFromString(std::string_view s);

// What a sample in no object gets (when the TF has objects).
enum class OutsideObjects : std::uint8_t { BaseTf, Transparent };
std::string_view toString(OutsideObjects o);  // "base", "transparent"
std::optional<OutsideObjects> outsideObjectsFromString(std::string_view s);

// A named object. Interval: weight w(v) = 1 on [loHu, hiHu], falling linearly to 0 at
// loHu - softEdgeHu and hiHu + softEdgeHu (softEdgeHu = 0: a hard edge); the object "contains" v
// where w(v) > 0, and its result is blended with what lies beneath it by w (premultiplied), so
// opacity stays continuous across a soft edge. Label: contains the sample when the nearest voxel
// of the label volume has value `label` (no blending).
struct TfObject {
    std::string name;
    TfObjectKind kind = TfObjectKind::HuInterval;
    float loHu = 0.0f;
    float hiHu = 0.0f;
    float softEdgeHu = 0.0f;
    int label = 0;  // 0 ... kMaxLabel
    vec3 colour{1.0f};
    float opacity = 1.0f;  // per h_ref
    bool enabled = true;
};

// A closed value interval; lo may be -inf and hi +inf.
struct ValueRange {
    float lo = 0.0f;
    float hi = 0.0f;
};

// Classification (METHOD §3), exactly:
//  - Label objects are tested first (a labelled voxel is ground truth; labels do not overlap):
//    the first *enabled* label object with the sample's label supplies (colour, opacity); if only
//    disabled objects have that label, alpha = 0.
//  - Otherwise the enabled interval objects in list order: with o the first enabled one with
//    w(v) > 0, result = w * (o.colour, o.opacity) + (1 - w) * result of the later objects
//    (premultiplied blend); after the last enabled object comes the tail
//    tail = prod over disabled interval objects (1 - w_d(v)) * base, where base is the
//    piecewise-linear TF (OutsideObjects::BaseTf) or transparent (OutsideObjects::Transparent).
//    So a disabled object gives alpha = 0, and no object gives the base TF (or 0).
//  - The base TF: no points -> transparent; below the first / above the last point the end
//    point's RGBA; between points linear in the value (equal values make a step).
// Results are (r, g, b, alpha) with colour non-premultiplied and alpha per h_ref.
struct TransferFunction {
    static constexpr int kMaxLabel = 4095;

    std::string name;
    std::vector<TfPoint> points;  // sorted by valueHu (non-decreasing)
    std::vector<TfObject> objects;
    OutsideObjects outside = OutsideObjects::BaseTf;
    float hRefMm = 1.0f;  // alpha is the opacity of a slab this thick

    // Exact evaluation from the control points and interval objects (the reference mode's TF).
    // A NaN value is transparent.
    dvec4 evaluate(double value) const;
    // With the sample's label (nearest voxel of the label volume); label < 0 means "none".
    dvec4 evaluate(double value, int label) const;

    // The values where alpha > 0 (interval objects included), as sorted disjoint closed ranges,
    // computed from the control points and object edges (never from a LUT). When
    // includeLabels and an enabled label object has opacity > 0, any value may be visible and
    // the result is the whole line.
    std::vector<ValueRange> positiveOpacityRanges(bool includeLabels = true) const;

    bool hasLabelObjects() const;
    // One message per bad field, naming it: "points[2].alpha: expected [0, 1], got 1.5".
    std::vector<std::string> validate() const;
};

// What classification reads of a control point, an object and a TF (every field but the names),
// as tuples of references: the one field list that sameForRendering and transferFunctionHash
// (cache/context_cache.h) both walk, so an equality and a fingerprint cannot disagree on a field.
inline auto renderingFields(const TfPoint& p) {
    return std::tie(p.valueHu, p.colour, p.alpha);
}
inline auto renderingFields(const TfObject& o) {
    return std::tie(o.kind, o.loHu, o.hiHu, o.softEdgeHu, o.label, o.colour, o.opacity, o.enabled);
}
inline auto renderingFields(const TransferFunction& tf) {
    return std::tie(tf.points, tf.objects, tf.outside, tf.hRefMm);
}

namespace detail {
template <typename T>
concept HasRenderingFields = requires(const T& x) {
    renderingFields(x);
};
template <typename T>
inline constexpr bool kIsVector = false;
template <typename T, typename A>
inline constexpr bool kIsVector<std::vector<T, A>> = true;

template <typename T, typename F>
void visitRenderingFields(const T& x, F& f) {
    if constexpr (HasRenderingFields<T>) {
        std::apply([&f](const auto&... m) { (visitRenderingFields(m, f), ...); },
                   renderingFields(x));
    } else if constexpr (kIsVector<T>) {
        f(x.size());
        for (const auto& e : x) {
            visitRenderingFields(e, f);
        }
    } else if constexpr (std::is_same_v<T, vec3>) {
        f(x.x);
        f(x.y);
        f(x.z);
    } else {
        f(x);
    }
}

template <typename T>
bool sameRenderingFields(const T& a, const T& b) {
    if constexpr (HasRenderingFields<T>) {
        return std::apply(
            [&b](const auto&... ma) {
                return std::apply(
                    [&](const auto&... mb) { return (sameRenderingFields(ma, mb) && ...); },
                    renderingFields(b));
            },
            renderingFields(a));
    } else if constexpr (kIsVector<T>) {
        return a.size() == b.size() &&
               std::equal(a.begin(), a.end(), b.begin(),
                          [](auto& x, auto& y) { return sameRenderingFields(x, y); });
    } else {
        return a == b;  // floats by value (+0 == -0; a NaN is never equal), vec3 per component
    }
}
}  // namespace detail

// Calls f(x) for every scalar that classification reads, in a fixed order: each list's size
// before its elements, a colour as x, y, z; x is a std::size_t, float, int, bool or enum.
template <typename F>
void forEachRenderingField(const TransferFunction& tf, F&& f) {
    detail::visitRenderingFields(tf, f);
}

// Field by field over renderingFields: true when every field classification reads is equal, so a
// and b classify every sample alike (the names are labels only).
inline bool sameForRendering(const TransferFunction& a, const TransferFunction& b) {
    return detail::sameRenderingFields(a, b);
}

// Step correction (METHOD §3): alpha_k = 1 - (1 - a')^(cellOverHRef) for a cell of length
// Delta = cellOverHRef * h_ref, as -expm1(cellOverHRef * log1p(-a')) with a' clamped to
// [0, 1 - 2^-24]; NaN a' counts as 0 and a non-positive cell length gives 0.
template <typename T>
inline T correctOpacity(T alphaPerHRef, T cellOverHRef) {
    if (!(alphaPerHRef > T(0)) || !(cellOverHRef > T(0))) {
        return T(0);
    }
    const T a = std::min(alphaPerHRef, T(1) - T(1.0 / 16777216.0));
    return -std::expm1(cellOverHRef * std::log1p(-a));
}

// A TF of control points alone as its linear pieces, evaluated in float without a table: piece
// s = #{j : value >= x_j} (baseEval's side at a breakpoint), (r, g, b, a) = max(0, base_s +
// clamp(value - left_s, 0, width_s) * slope_s), the outer pieces constant (width 0). At a piece's
// left end the result is base_s exactly, so it is zero wherever the TF's alpha is zero (a piece
// whose ends are both zero has slope 0). Sixteen pieces fit one AVX-512 register per table, so
// the SIMD sampler looks them up by permutes instead of gathers (docs/RENDERING.md).
struct TfSegments {
    static constexpr int kMax = 16;
    int breaks = 0;     // control points; pieces = breaks + 1
    float x[kMax];      // x[j] for j < breaks, +inf after
    float left[kMax];   // piece s starts at x[s - 1] (0 for the first, constant piece)
    float width[kMax];  // x[s] - x[s - 1]; 0 for the outer pieces
    float base[4][kMax];
    float slope[4][kMax];

    int pieceOf(float value) const {
        int s = 0;
        for (int j = 0; j < breaks; ++j) {
            s += value >= x[j] ? 1 : 0;
        }
        return s;
    }
    // One channel of piece s at value (not NaN), in the SIMD code's order of operations.
    float channel(int ch, int s, float value) const {
        float d = value - left[s];
        d = d > 0.0f ? d : 0.0f;
        d = d < width[s] ? d : width[s];
        const float y = base[ch][s] + d * slope[ch][s];
        return y > 0.0f ? y : 0.0f;
    }
    vec4 lookup(float value) const {
        if (std::isnan(value)) {
            return vec4(0.0f);
        }
        const int s = pieceOf(value);
        return vec4(channel(0, s, value), channel(1, s, value), channel(2, s, value),
                    channel(3, s, value));
    }
};

// The baked TF for the per-sample path. A TF of at most 15 control points and no objects is
// looked up in its pieces (TfSegments). Otherwise: cells of equal width over [lo, hi] (the span of
// every control point and object edge), each marked AllZero, Positive or Mixed from the exact TF on
// the cell widened by a quarter cell on each side (so float rounding of the cell index cannot
// pick a wrong state). AllZero -> exactly transparent; Positive -> linear interpolation of the
// two entries; Mixed (a zero/non-zero border or a TF breakpoint inside) -> the exact evaluation.
// Hence lookup() is exactly zero wherever the exact TF's alpha is zero. Outside [lo, hi] the TF is
// constant and the end entries are returned. Immutable after construction; copyable.
class TfLut {
public:
    static constexpr int kDefaultCells = 4096;
    enum class CellState : std::uint8_t { AllZero, Positive, Mixed };

    TfLut();  // transparent everywhere
    // pieces = false: the cells even when the TF has pieces (tests of the cells use it).
    explicit TfLut(const TransferFunction& tf, int cells = kDefaultCells, bool pieces = true);

    // (colour non-premultiplied, alpha per h_ref) at a value; no allocation, no virtual call.
    vec4 lookup(float value) const {
        if (m_hasSegments) {
            return m_segments.lookup(value);
        }
        if (m_exactOnly) {
            return std::isnan(value) ? vec4(0.0f) : vec4(m_tf.evaluate(static_cast<double>(value)));
        }
        const float t = (value - m_lo) * m_invStep;
        if (!(t > 0.0f)) {
            return t <= 0.0f ? m_entries.front() : vec4(0.0f);  // NaN: transparent
        }
        if (!(t < m_cellsF)) {
            return m_entries.back();
        }
        const auto i = static_cast<std::size_t>(t);
        switch (m_state[i]) {
            case CellState::AllZero:
                return vec4(0.0f);
            case CellState::Positive: {
                const float f = t - static_cast<float>(i);
                const vec4& a = m_entries[i];
                const vec4& b = m_entries[i + 1];
                return a + f * (b - a);
            }
            case CellState::Mixed:
                break;
        }
        return vec4(m_tf.evaluate(static_cast<double>(value)));
    }
    // Label objects first (see TransferFunction), then the value. label < 0: no label volume.
    vec4 lookup(float value, int label) const {
        if (label >= 0 && static_cast<std::size_t>(label) < m_labelHas.size() &&
            m_labelHas[static_cast<std::size_t>(label)] != 0) {
            return m_labelRgba[static_cast<std::size_t>(label)];
        }
        return lookup(value);
    }

    // True when the TF's alpha is zero at every value in [lo, hi] (from positiveOpacityRanges,
    // labels included): what a brick may be skipped on.
    bool transparentOver(float lo, float hi) const;
    const std::vector<ValueRange>& positiveRanges() const { return m_positive; }
    const TransferFunction& transferFunction() const { return m_tf; }
    float hRefMm() const { return m_tf.hRefMm; }
    bool hasLabelObjects() const { return !m_labelHas.empty(); }
    // The tables of lookup(value) for code that repeats it lane by lane (simd/chunk_sampler):
    // the pieces when the TF has them, else entries of 4 floats each (cells + 1 of them) and
    // state one int32 per cell.
    struct Tables {
        const float* entries = nullptr;
        const std::int32_t* state = nullptr;
        float lo = 0.0f;
        float invStep = 1.0f;
        float cellsF = 1.0f;
        const TfSegments* segments = nullptr;  // null: the cells
        bool exactOnly = false;                // every value to the exact TF (see exactOnly())
    };
    Tables tables() const {
        return {&m_entries.front().x,
                m_state32.data(),
                m_lo,
                m_invStep,
                m_cellsF,
                m_hasSegments ? &m_segments : nullptr,
                m_exactOnly};
    }
    // True when the grid spans more than half the float range (breakpoints beyond +-1e38):
    // value - lo could overflow to +-Inf and pick an end entry far from the value's cell (found
    // by `focal stress`, seed 20261214), so lookup() evaluates the exact TF instead.
    bool exactOnly() const { return m_exactOnly; }
    // The pieces lookup() uses, when it uses them.
    const TfSegments* segments() const { return m_hasSegments ? &m_segments : nullptr; }
    float lo() const { return m_lo; }
    float hi() const { return m_hi; }
    int cells() const { return static_cast<int>(m_state.size()); }
    CellState cellState(int i) const { return m_state[static_cast<std::size_t>(i)]; }

private:
    TransferFunction m_tf;
    float m_lo = 0.0f;
    float m_hi = 1.0f;
    bool m_exactOnly = false;
    float m_invStep = 1.0f;
    float m_cellsF = 1.0f;
    std::vector<vec4> m_entries;  // cells + 1, at lo + i * step
    std::vector<CellState> m_state;
    std::vector<std::int32_t> m_state32;   // m_state as int32, for 32-bit gathers
    std::vector<std::uint8_t> m_labelHas;  // per label id: 1 when a label object decides it
    std::vector<vec4> m_labelRgba;
    std::vector<ValueRange> m_positive;
    bool m_hasSegments = false;
    TfSegments m_segments;
};

// CT presets (values in HU, alpha per mm).
TransferFunction tfPresetSoftTissue();
TransferFunction tfPresetContrastVessels();
TransferFunction tfPresetBone();
// The VTK-parity anchor TF: alpha 0 up to 100 HU, linear to 0.8 at 300, 0.8 above; colour
// black at -1024, (0.55, 0.15, 0.10) at 100, (0.90, 0.45, 0.30) at 200, (1, 0.85, 0.70) at 300,
// (1, 1, 0.95) at 700, white at 3071; h_ref = 1 mm.
TransferFunction tfPresetAnchorVtk();

}  // namespace focal
