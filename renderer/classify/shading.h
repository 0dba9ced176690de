// Silhouette term of paper Eq. 2 and the Blinn-Phong headlight (METHOD §3, §4); pure functions.
// S = kn + ks * (1 - min(1, |g^ . V|))^n, S = kn where |g| < eps (flat: no direction to use).
// Headlight: L = H = -V; the normal is two-sided (faces the eye); flat samples get ambient +
// diffuse.
#pragma once

#include <cmath>

#include "renderer/classify/compositing.h"
#include "renderer/core/math.h"
#include "renderer/core/render_settings.h"

namespace focal {

// x^n for x in [0, 1]: integer n in [0, 64] by repeated squaring (std::pow costs tens of ns per
// sample; Eq. 2's n and Phong exponents are usually integers), other n through std::pow.
template <typename T>
inline T powUnit(T x, T n) {
    if (n >= T(0) && n <= T(64) && n == std::floor(n)) {
        auto e = static_cast<unsigned>(n);
        T result = T(1);
        T b = x;
        while (e != 0u) {
            if ((e & 1u) != 0u) {
                result *= b;
            }
            b *= b;
            e >>= 1u;
        }
        return result;
    }
    return std::pow(x, n);
}

// g: gradient (any units, its direction is what counts), viewDir: unit ray direction.
template <typename T>
inline T silhouetteTerm(const glm::vec<3, T>& g, const glm::vec<3, T>& viewDir, T kn, T ks, T n,
                        T gradEps) {
    const T len = std::sqrt(glm::dot(g, g));
    if (!(len >= gradEps) || !(len > T(0)) || !std::isfinite(len)) {
        return kn;
    }
    const T c = clampOrLo(std::fabs(glm::dot(g, viewDir) / len), T(0), T(1));
    const T base = T(1) - c;
    // 0^0 = 1 and 0^(n>0) = 0: both finite, as Eq. 2 intends.
    return kn + ks * powUnit(base, n);
}

// Lambert factor of the headlight: |g^ . V| (two-sided normal), or 1 for a flat sample.
template <typename T>
inline T headlightCosine(const glm::vec<3, T>& g, const glm::vec<3, T>& viewDir, T gradEps) {
    const T len = std::sqrt(glm::dot(g, g));
    if (!(len >= gradEps) || !(len > T(0)) || !std::isfinite(len)) {
        return T(1);
    }
    return clampOrLo(std::fabs(glm::dot(g, viewDir) / len), T(0), T(1));
}

// Blinn-Phong with the light at the eye: colour * (ka + kd * cos) + ks * cos^shininess, clamped.
// With L = V_eye the half vector equals L, so N.H = N.L = cos.
template <typename T>
inline glm::vec<3, T> shadeHeadlight(const glm::vec<3, T>& colour, T cosine,
                                     const LightingSettings& l) {
    const T ka = static_cast<T>(l.ambient);
    const T kd = static_cast<T>(l.diffuse);
    const T ks = static_cast<T>(l.specular);
    const T spec = ks * powUnit(cosine, static_cast<T>(l.shininess));
    glm::vec<3, T> out = colour * (ka + kd * cosine) + glm::vec<3, T>(spec);
    for (int i = 0; i < 3; ++i) {
        out[i] = clampOrLo(out[i], T(0), T(1));
    }
    return out;
}

}  // namespace focal
