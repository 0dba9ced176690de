// Premultiplied RGBA and front-to-back compositing with early ray termination (METHOD §3, §4).
// Step correction alpha_k = -expm1((dt/h_ref) * log1p(-alpha')) with alpha' clamped to [0,
// 1-2^-24]. result() clamps each colour channel to 1 - T, so 0 <= C <= 1 - T <= 1 holds exactly
// despite rounding.
#pragma once

#include <cmath>
#include <type_traits>

#include "renderer/math.h"
#include "renderer/transfer_function.h"

namespace focal {

// clamp(x, lo, hi) with NaN -> lo: the same result as std::fmin(std::fmax(x, lo), hi), but inline
// compares (GCC calls libm for fmin/fmax without -ffast-math, measured in the sample loop).
template <typename T>
inline T clampOrLo(T x, T lo, T hi) {
    return !(x >= lo) ? lo : (x > hi ? hi : x);
}

// Premultiplied linear RGBA in [0, 1].
template <typename T>
struct RgbaT {
    T r = 0;
    T g = 0;
    T b = 0;
    T a = 0;
};
using Rgba = RgbaT<float>;

// Step correction 1 - (1 - a)^r of the float path (METHOD §3) without expm1f/log1pf, which cost
// ~100 ns per sample here (measured): a < 1/64 and r <= 4 use the binomial series to the a^4 term
// (truncation < 1e-8), otherwise 1 - exp2(r log2(1 - a)) (1 - a is exact to 2^-24 relative for
// a >= 1/64). Absolute error <= 2e-6 vs the exact form (tested); double keeps the exact form.
template <typename T>
inline T fastCorrectOpacity(T a, T r) {
    if constexpr (!std::is_same_v<T, float>) {
        return correctOpacity(a, r);
    } else {
        if (!(a > 0.0f) || !(r > 0.0f)) {
            return 0.0f;
        }
        a = a < 0.99999994f ? a : 0.99999994f;  // 1 - 2^-24, as correctOpacity
        if (a < 0.015625f && r <= 4.0f) {
            const float c1 = r;
            const float c2 = c1 * (1.0f - r) * 0.5f;
            const float c3 = c2 * (2.0f - r) * (1.0f / 3.0f);
            const float c4 = c3 * (3.0f - r) * 0.25f;
            return a * (c1 + a * (c2 + a * (c3 + a * c4)));
        }
        const float v = 1.0f - std::exp2(r * std::log2(1.0f - a));
        return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
    }
}

// Front-to-back accumulator: C += T * alpha * c, T *= (1 - alpha).
template <typename T>
struct AccumulatorT {
    glm::vec<3, T> colour{0};  // premultiplied, accumulated
    T transmittance = 1;

    // A sample of straight (non-premultiplied) colour c in [0,1] with cell opacity alpha in [0,1].
    void add(const glm::vec<3, T>& c, T alpha) {
        const T w = transmittance * alpha;
        colour += w * c;
        transmittance *= (T(1) - alpha);
    }
    // A whole premultiplied layer (a dmip or iso segment result, or another accumulator's result).
    void addPremultiplied(const RgbaT<T>& layer) {
        colour += transmittance * glm::vec<3, T>(layer.r, layer.g, layer.b);
        transmittance *= (T(1) - layer.a);
    }
    // Early termination test: T <= eps (eps = 0 never terminates).
    bool terminated(T eps) const { return transmittance <= eps; }

    RgbaT<T> result() const {
        const T t = clampOrLo(transmittance, T(0), T(1));
        const T a = T(1) - t;
        auto ch = [a](T v) { return clampOrLo(v, T(0), a); };
        return {ch(colour.x), ch(colour.y), ch(colour.z), a};
    }
};
using Accumulator = AccumulatorT<float>;

// Converts between precisions (the reference path accumulates in double).
template <typename To, typename From>
inline RgbaT<To> castRgba(const RgbaT<From>& c) {
    return {static_cast<To>(c.r), static_cast<To>(c.g), static_cast<To>(c.b), static_cast<To>(c.a)};
}

// Premultiplied layer from straight colour and opacity, both clamped to [0, 1].
template <typename T>
inline RgbaT<T> premultiply(const glm::vec<3, T>& c, T alpha) {
    const T a = clampOrLo(alpha, T(0), T(1));
    auto ch = [a](T v) { return a * clampOrLo(v, T(0), T(1)); };
    return {ch(c.x), ch(c.y), ch(c.z), a};
}

}  // namespace focal
