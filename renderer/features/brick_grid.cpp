// BrickGrid: per-brick value range, max |g| and any-mask over the brick plus a one-voxel apron.
// METHOD §7: apron [B·b - 1, B·b + B] per axis, clamped, so a sample in a border cell is covered.
// Choices: NaN voxels are ignored in the range (Inf kept: conservative), a range whose width
// overflows float is widened to everything; parallel over brick rows.
#include "renderer/features/brick_grid.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "renderer/core/check.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/features/smoothing.h"

namespace focal {

namespace {

template <typename T>
void rangeOf(const T* data, const Volume& v, ivec3 lo, ivec3 hi, float& mn, float& mx,
             bool& allFinite) {
    for (int k = lo.z; k <= hi.z; ++k) {
        for (int j = lo.y; j <= hi.y; ++j) {
            const T* row = data + v.linearIndex(0, j, k);
            for (int i = lo.x; i <= hi.x; ++i) {
                const auto x = static_cast<float>(row[i]);
                mn = x < mn ? x : mn;  // NaN compares false: ignored
                mx = x > mx ? x : mx;
                allFinite = allFinite && std::isfinite(x);
            }
        }
    }
}

}  // namespace

BrickGrid BrickGrid::build(const Volume& volume, const FeatureVolumes* features, int brickSize,
                           const ProgressCallback& progress) {
    FOCAL_CHECK(brickSize >= 1, "brick size >= 1");
    BrickGrid g;
    g.m_brickSize = brickSize;
    g.m_volumeDims = volume.dims();
    const ivec3 n = volume.dims();
    g.m_counts = (n + brickSize - 1) / brickSize;
    const float* mag = features != nullptr ? features->magnitudeData() : nullptr;
    const std::uint8_t* mask = features != nullptr ? features->maskData() : nullptr;
    if (features != nullptr) {
        FOCAL_CHECK(features->dims() == n, "features match the volume");
    }
    g.m_hasMagnitude = mag != nullptr;
    g.m_hasMask = mask != nullptr;
    const std::shared_ptr<BrickInfo[]> bricks =
        std::make_shared<BrickInfo[]>(static_cast<std::size_t>(g.brickCount()));
    const int brickRows = g.m_counts.y * g.m_counts.z;
    detail::StageProgress pr(progress, "bricks", 0.0, 1.0, static_cast<std::size_t>(brickRows));
    tbb::parallel_for(
        tbb::blocked_range<int>(0, brickRows), [&](const tbb::blocked_range<int>& rg) {
            for (int r = rg.begin(); r != rg.end(); ++r) {
                if (pr.cancelled()) {
                    return;
                }
                const int by = r % g.m_counts.y;
                const int bz = r / g.m_counts.y;
                for (int bx = 0; bx < g.m_counts.x; ++bx) {
                    const ivec3 b(bx, by, bz);
                    const ivec3 lo = glm::max(b * brickSize - 1, ivec3(0));
                    const ivec3 hi = glm::min(b * brickSize + brickSize, n - 1);
                    BrickInfo info;
                    info.minValue = std::numeric_limits<float>::infinity();
                    info.maxValue = -std::numeric_limits<float>::infinity();
                    if (volume.voxelType() == VoxelType::Int16) {
                        rangeOf(volume.int16Voxels().data(), volume, lo, hi, info.minValue,
                                info.maxValue, info.allFinite);
                    } else {
                        rangeOf(volume.floatVoxels().data(), volume, lo, hi, info.minValue,
                                info.maxValue, info.allFinite);
                    }
                    if (!(info.minValue <= info.maxValue)) {
                        info.minValue = 1.0f;  // no finite value: an empty range (min > max)
                        info.maxValue = 0.0f;
                    } else if (!std::isfinite(info.maxValue - info.minValue)) {
                        // Finite voxels so far apart that b - a overflows: the sampler's lerp
                        // a + t (b - a) then gives +-Inf or NaN, outside [min, max] (found by
                        // `focal stress`, seed 20261214: a TF step at the largest float, seen
                        // only by such samples, was skipped). Any value may come out.
                        info.minValue = -std::numeric_limits<float>::infinity();
                        info.maxValue = std::numeric_limits<float>::infinity();
                        info.allFinite = false;
                    }
                    float mg = 0.0f;
                    bool any = false;
                    for (int k = lo.z; k <= hi.z; ++k) {
                        for (int j = lo.y; j <= hi.y; ++j) {
                            const std::size_t base = volume.linearIndex(0, j, k);
                            for (int i = lo.x; i <= hi.x; ++i) {
                                const std::size_t v = base + static_cast<std::size_t>(i);
                                if (mag != nullptr)
                                    mg = std::max(mg, mag[v]);
                                if (mask != nullptr)
                                    any = any || mask[v] != 0;
                            }
                        }
                    }
                    info.maxMagnitude = mg;
                    info.anyMask = any;
                    bricks[static_cast<std::ptrdiff_t>(g.brickId(bx, by, bz))] = info;
                }
                pr.advance(1);
            }
        });
    pr.finish();
    g.m_bricks = bricks;
    return g;
}

bool BrickGrid::operator==(const BrickGrid& other) const {
    if (m_brickSize != other.m_brickSize || m_volumeDims != other.m_volumeDims ||
        m_counts != other.m_counts || m_hasMagnitude != other.m_hasMagnitude ||
        m_hasMask != other.m_hasMask) {
        return false;
    }
    if (m_bricks == other.m_bricks) {
        return true;
    }
    const std::ptrdiff_t n = brickCount();
    return n == 0 || (m_bricks != nullptr && other.m_bricks != nullptr &&
                      std::equal(m_bricks.get(), m_bricks.get() + n, other.m_bricks.get()));
}

std::vector<std::uint8_t> brickSkipDistances(const BrickGrid& grid,
                                             const std::vector<std::uint8_t>& visible) {
    const ivec3 n = grid.brickCounts();
    const auto count = static_cast<std::size_t>(grid.brickCount());
    FOCAL_CHECK(visible.size() == count, "one visibility flag per brick");
    std::vector<std::uint8_t> d(count);
    for (std::size_t i = 0; i < count; ++i) {
        d[i] = visible[i] != 0 ? 0 : static_cast<std::uint8_t>(kMaxSkipDistance);
    }
    // Two raster passes with the 26-neighbourhood and unit weights give the exact chessboard
    // distance (each pass relaxes from the 13 neighbours already final in its scan order).
    auto pass = [&](int sign) {
        for (int s = 0; s < grid.brickCount(); ++s) {
            const int id = sign > 0 ? s : grid.brickCount() - 1 - s;
            const ivec3 b = grid.brickCoord(id);
            int best = d[static_cast<std::size_t>(id)];
            for (int dz = -1; dz <= 1; ++dz) {
                for (int dy = -1; dy <= 1; ++dy) {
                    for (int dx = -1; dx <= 1; ++dx) {
                        // the neighbours before this brick in the scan order
                        const int order = sign * (dz != 0 ? dz : (dy != 0 ? dy : dx));
                        if (order >= 0) {
                            continue;
                        }
                        const ivec3 q = b + ivec3(dx, dy, dz);
                        if (glm::any(glm::lessThan(q, ivec3(0))) ||
                            glm::any(glm::greaterThanEqual(q, n))) {
                            continue;
                        }
                        best = std::min(
                            best, d[static_cast<std::size_t>(grid.brickId(q.x, q.y, q.z))] + 1);
                    }
                }
            }
            d[static_cast<std::size_t>(id)] = static_cast<std::uint8_t>(best);
        }
    };
    pass(+1);
    pass(-1);
    return d;
}

}  // namespace focal
