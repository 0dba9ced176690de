// Premultiplied RGBA and front-to-back compositing with early ray termination (METHOD §3, §4).
// Step correction alpha_k = -expm1((dt/h_ref) * log1p(-alpha')) with alpha' clamped to [0,
// 1-2^-24]. result() clamps each colour channel to 1 - T, so 0 <= C <= 1 - T <= 1 holds exactly
// despite rounding.
#pragma once

#include <cmath>

#include "renderer/math.h"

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
