// Boundary-mask quality against a label volume, shared by the mask tests (METHOD §2): the label
// boundary (a voxel whose 6-neighbourhood holds another label: the phantom's named surfaces) and
// the fraction of one set's voxels with a voxel of the other within one voxel.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/core/volume.h"

namespace focal::test {

// Label boundary: a voxel whose 6-neighbourhood holds another label.
inline std::vector<std::uint8_t> labelBoundary(const Volume& labels) {
    const ivec3 n = labels.dims();
    std::vector<std::uint8_t> out(labels.voxelCount(), 0);
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const float l = labels.value(i, j, k);
                bool b = false;
                const ivec3 off[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                      {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
                for (const ivec3& o : off) {
                    const ivec3 w = ivec3(i, j, k) + o;
                    if (glm::all(glm::greaterThanEqual(w, ivec3(0))) &&
                        glm::all(glm::lessThan(w, n)))
                        b = b || labels.value(w.x, w.y, w.z) != l;
                }
                out[labels.linearIndex(i, j, k)] = b ? 1 : 0;
            }
    return out;
}

// Fraction of the voxels set in `a` that have a voxel set in `b` within their 3x3x3 neighbourhood.
inline double coveredFraction(const std::uint8_t* a, const std::uint8_t* b, ivec3 n) {
    std::uint64_t total = 0, hit = 0;
    const auto idx = [&](int i, int j, int k) {
        return static_cast<std::size_t>(i + n.x * (j + n.y * k));
    };
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                if (!a[idx(i, j, k)])
                    continue;
                ++total;
                bool found = false;
                for (int dk = -1; dk <= 1 && !found; ++dk)
                    for (int dj = -1; dj <= 1 && !found; ++dj)
                        for (int di = -1; di <= 1 && !found; ++di) {
                            const int ii = i + di, jj = j + dj, kk = k + dk;
                            if (ii < 0 || jj < 0 || kk < 0 || ii >= n.x || jj >= n.y || kk >= n.z)
                                continue;
                            found = b[idx(ii, jj, kk)] != 0;
                        }
                hit += found ? 1 : 0;
            }
    return total == 0 ? 0.0 : static_cast<double>(hit) / static_cast<double>(total);
}

}  // namespace focal::test
