// Premultiplied RGBA and front-to-back compositing with early ray termination (METHOD §3, §4).
// Step correction alpha_k = -expm1((dt/h_ref) * log1p(-alpha')) with alpha' clamped to [0,
// 1-2^-24]. result() clamps each colour channel to 1 - T, so 0 <= C <= 1 - T <= 1 holds exactly
// despite rounding.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "renderer/classify/transfer_function.h"
#include "renderer/core/math.h"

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

// log2 of a positive normal float: x = m 2^e with m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh(s),
// s = (m - 1)/(m + 1), |s| <= 0.172, by its series to s^9 (truncation < 3e-9 relative). Written
// as plain IEEE operations so that the SIMD lanes (simd/chunk_sampler.cpp) repeat them exactly.
inline float log2Series(float x) {
    const auto bits = std::bit_cast<std::uint32_t>(x);
    int e = static_cast<int>(bits >> 23) - 127;
    float m = std::bit_cast<float>((bits & 0x007fffffu) | 0x3f800000u);
    if (m > 1.41421356f) {
        m = m * 0.5f;
        e = e + 1;
    }
    const float s = (m - 1.0f) / (m + 1.0f);
    const float s2 = s * s;
    float p = 1.0f / 9.0f;
    p = p * s2 + 1.0f / 7.0f;
    p = p * s2 + 1.0f / 5.0f;
    p = p * s2 + 1.0f / 3.0f;
    p = p * s2 + 1.0f;
    const float ln = 2.0f * s * p;
    return ln * 1.44269504f + static_cast<float>(e);
}

// (ln 2)^i / i!, i = 0 ... 6, rounded once to float.
inline constexpr float kExp2Taylor[7] = {
    1.0f,
    static_cast<float>(0.6931471805599453),
    static_cast<float>(0.6931471805599453 * 0.6931471805599453 / 2.0),
    static_cast<float>(0.3330246519889294 / 6.0),
    static_cast<float>(0.2308350985830834 / 24.0),
    static_cast<float>(0.1600026977571413 / 120.0),
    static_cast<float>(0.1109054188323476 / 720.0),
};

// 2^z for z <= 0 (clamped below at -126): 2^n times the Taylor series of 2^f = e^(f ln 2) to
// f^6 with f = z - n in [-1/2, 1/2] (truncation < 2e-7 relative); plain IEEE operations as above.
inline float exp2Series(float z) {
    z = z < -126.0f ? -126.0f : z;
    const float n = std::floor(z + 0.5f);
    const float f = z - n;
    float p = kExp2Taylor[6];
    for (int i = 5; i >= 0; --i) {
        p = p * f + kExp2Taylor[i];
    }
    const auto scale = static_cast<std::uint32_t>(static_cast<int>(n) + 127) << 23;
    return p * std::bit_cast<float>(scale);
}

// Step correction 1 - (1 - a)^r of the float path (METHOD §3) without expm1f/log1pf, which cost
// ~100 ns per sample here (measured): a < 1/64 and r <= 4 use the binomial series to the a^4 term
// (truncation < 1e-8), otherwise 1 - exp2(r log2(1 - a)) with the series above (1 - a is exact
// to 2^-24 relative for a >= 1/64). Absolute error <= 2e-6 vs the exact form (tested); double
// keeps the exact form.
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
        const float v = 1.0f - exp2Series(r * log2Series(1.0f - a));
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
    // A block composited on its own from (0, 1), behind what this accumulator holds (METHOD §6:
    // segments, and the context blocks of ContextBlockCache, composite front to back).
    void addBlock(const glm::vec<3, T>& blockColour, T blockTransmittance) {
        colour += transmittance * blockColour;
        transmittance *= blockTransmittance;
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
