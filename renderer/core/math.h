// Small math vocabulary shared by every stage: GLM aliases, rays, intervals, boxes (METHOD §0-§1).
// Pure header functions on plain structs, so that a GPU port is mechanical.
// Transforms are named aFromB (worldFromIndex, indexFromWorld).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <limits>

namespace focal {

using glm::dmat3;
using glm::dmat4;
using glm::dvec3;
using glm::ivec3;
using glm::mat3;
using glm::mat4;
using glm::vec3;
using glm::vec4;

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

// Nested lerp as METHOD §0 requires: equal inputs give exactly that value.
template <typename T>
inline T lerp(T a, T b, T t) {
    return a + t * (b - a);
}

// r(t) = origin + t * direction, |direction| = 1, t in mm (METHOD §1).
template <typename T>
struct RayT {
    glm::vec<3, T> origin{0};
    glm::vec<3, T> direction{0, 0, 1};
    glm::vec<3, T> at(T t) const { return origin + t * direction; }
};
using Ray = RayT<float>;
using DRay = RayT<double>;

// Half-open parameter interval [t0, t1); empty when t1 <= t0.
template <typename T>
struct IntervalT {
    T t0 = 0;
    T t1 = 0;
    bool empty() const { return !(t1 > t0); }
    T length() const { return empty() ? T(0) : t1 - t0; }
};
using Interval = IntervalT<float>;
using DInterval = IntervalT<double>;

// Axis-aligned box [lo, hi].
template <typename T>
struct Box3T {
    glm::vec<3, T> lo{0};
    glm::vec<3, T> hi{0};
};
using Box3 = Box3T<float>;
using DBox3 = Box3T<double>;

// Slab clip of a ray against an axis-aligned box; robust for axis-parallel rays (a zero direction
// component never produces 0 * inf). Returns an empty interval on a miss.
template <typename T>
inline IntervalT<T> clipRayToBox(const RayT<T>& ray, const Box3T<T>& box) {
    T t0 = -std::numeric_limits<T>::infinity();
    T t1 = std::numeric_limits<T>::infinity();
    for (int a = 0; a < 3; ++a) {
        const T o = ray.origin[a];
        const T d = ray.direction[a];
        if (d == T(0)) {
            if (o < box.lo[a] || o > box.hi[a]) {
                return {T(0), T(0)};
            }
            continue;
        }
        const T inv = T(1) / d;
        T tNear = (box.lo[a] - o) * inv;
        T tFar = (box.hi[a] - o) * inv;
        if (tNear > tFar) {
            std::swap(tNear, tFar);
        }
        t0 = std::max(t0, tNear);
        t1 = std::min(t1, tFar);
    }
    if (!(t1 > t0)) {
        return {T(0), T(0)};
    }
    return {t0, t1};
}

// Normalise, or return `fallback` when the length is zero, tiny or not finite.
template <typename T>
inline glm::vec<3, T> safeNormalize(const glm::vec<3, T>& v, const glm::vec<3, T>& fallback) {
    const T len2 = glm::dot(v, v);
    if (!(len2 > std::numeric_limits<T>::min()) || !std::isfinite(len2)) {
        return fallback;
    }
    return v / std::sqrt(len2);
}

// Apply an affine 4x4 to a point / a direction.
template <typename T>
inline glm::vec<3, T> transformPoint(const glm::mat<4, 4, T>& m, const glm::vec<3, T>& p) {
    return glm::vec<3, T>(m * glm::vec<4, T>(p, T(1)));
}
template <typename T>
inline glm::vec<3, T> transformVector(const glm::mat<4, 4, T>& m, const glm::vec<3, T>& v) {
    return glm::vec<3, T>(m * glm::vec<4, T>(v, T(0)));
}

}  // namespace focal
