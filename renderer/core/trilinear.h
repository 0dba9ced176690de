// The one trilinear interpolation of METHOD §0: clamp to [0, n - 1] per axis (NaN -> 0), floor and
// fraction, then nested lerps along x, then y, then z. Every scalar sampler uses these two
// functions (Volume::sample, the integrators' VoxelSampler, FeatureVolumes, the chunk sampler's
// scalar twin); the SIMD lanes and the GL shaders repeat the same operations and are tested against
// them.
#pragma once

#include <cmath>
#include <cstddef>

#include "renderer/core/math.h"

namespace focal {

// Where p falls in the voxel grid: the lower corner's offset, the offset to the upper neighbour
// per axis (0 on the last voxel: clamp-to-edge) and the fraction per axis.
template <typename T>
struct TrilinearCorners {
    std::ptrdiff_t base = 0;
    std::ptrdiff_t d[3] = {0, 0, 0};
    T f[3] = {0, 0, 0};
};

// `stride` is the offset of one step along each axis (1, nx, nx * ny for x-fastest data).
template <typename T>
inline TrilinearCorners<T> trilinearCorners(const glm::vec<3, T>& p, const ivec3& n,
                                            const std::ptrdiff_t stride[3]) {
    TrilinearCorners<T> k;
    for (int a = 0; a < 3; ++a) {
        const T hi = static_cast<T>(n[a] - 1);
        const T c = !(p[a] >= T(0)) ? T(0) : (p[a] > hi ? hi : p[a]);
        const T fl = std::floor(c);
        const int i = static_cast<int>(fl);
        k.f[a] = c - fl;
        k.base += static_cast<std::ptrdiff_t>(i) * stride[a];
        k.d[a] = i + 1 < n[a] ? stride[a] : 0;
    }
    return k;
}

// Nested lerps of at(offset from base): x pairs, then y, then z. `at` returns a scalar T or a
// glm vector of T (the gradient), blended with the same scalar fractions.
template <typename T, typename At>
inline auto trilinearBlend(const TrilinearCorners<T>& k, At&& at) {
    using R = decltype(at(std::ptrdiff_t{0}));
    const auto mix = [](const R& a, const R& b, T t) -> R { return a + t * (b - a); };
    const std::ptrdiff_t dx = k.d[0], dy = k.d[1], dz = k.d[2];
    const R c00 = mix(at(0), at(dx), k.f[0]);
    const R c10 = mix(at(dy), at(dx + dy), k.f[0]);
    const R c01 = mix(at(dz), at(dx + dz), k.f[0]);
    const R c11 = mix(at(dy + dz), at(dx + dy + dz), k.f[0]);
    return mix(mix(c00, c10, k.f[1]), mix(c01, c11, k.f[1]), k.f[2]);
}

}  // namespace focal
