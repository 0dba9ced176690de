// BrickGrid: per-brick value range, max |g| and any-mask over the brick plus a one-voxel apron
// (METHOD §7), and the skip distances derived from a visibility table. Choices: brick b covers
// index cells [B·b - 0.5, B·b + B - 0.5); the integrators walk the bricks (integrate/).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/progress.h"
#include "renderer/core/volume.h"

namespace focal {

class FeatureVolumes;

// Summary of one brick, over voxels [B·b - 1, B·b + B] per axis (clamped to the grid), so that
// every trilinear sample whose position lies in the brick's cells reads only covered voxels.
struct BrickInfo {
    float minValue = 0.0f;      // finite voxel values of the ORIGINAL volume (classification's f);
    float maxValue = 0.0f;      // min > max when the apron holds no finite value; [-Inf, Inf] when
                                // max - min overflows float (the lerp can then give any value)
    float maxMagnitude = 0.0f;  // max |g| (value/mm); 0 when |g| was not built
    bool anyMask = false;       // any boundary voxel; false when the mask was not built
    bool allFinite = true;  // no NaN or Inf voxel and no overflowing range: every sample is finite
    bool operator==(const BrickInfo&) const = default;
};

class BrickGrid {
public:
    static constexpr int kDefaultBrickSize = 8;

    BrickGrid() = default;
    // features may be null, or lack |g| / mask: those fields are then 0 / false and
    // hasMagnitude()/hasMask() say so. Parallel, deterministic; throws Cancelled via progress.
    static BrickGrid build(const Volume& volume, const FeatureVolumes* features,
                           int brickSize = kDefaultBrickSize,
                           const ProgressCallback& progress = {});

    int brickSize() const { return m_brickSize; }
    ivec3 volumeDims() const { return m_volumeDims; }
    ivec3 brickCounts() const { return m_counts; }
    int brickCount() const { return m_counts.x * m_counts.y * m_counts.z; }
    bool hasMagnitude() const { return m_hasMagnitude; }
    bool hasMask() const { return m_hasMask; }
    bool empty() const { return brickCount() == 0; }
    // By value: the same size, brick size, parts and summaries. The summaries are immutable and
    // shared by copies, so a copy (what a cache of derived tables keeps) compares in O(1).
    bool operator==(const BrickGrid& other) const;

    int brickId(int bx, int by, int bz) const { return bx + m_counts.x * (by + m_counts.y * bz); }
    ivec3 brickCoord(int id) const {
        return ivec3(id % m_counts.x, (id / m_counts.x) % m_counts.y,
                     id / (m_counts.x * m_counts.y));
    }
    const BrickInfo& brick(int id) const { return m_bricks[static_cast<std::ptrdiff_t>(id)]; }
    const BrickInfo& brick(int bx, int by, int bz) const { return brick(brickId(bx, by, bz)); }
    // Brick holding index-space point p (voxel round(p)), clamped to the grid.
    ivec3 brickOf(const vec3& p) const {
        return ivec3(coordOf(p.x, 0), coordOf(p.y, 1), coordOf(p.z, 2));
    }

private:
    int coordOf(float x, int a) const {
        const float b = std::floor((x + 0.5f) / static_cast<float>(m_brickSize));
        if (!(b >= 0.0f)) {
            return 0;  // also NaN
        }
        const int last = m_counts[a] - 1;
        return b >= static_cast<float>(last) ? last : static_cast<int>(b);
    }

    int m_brickSize = kDefaultBrickSize;
    ivec3 m_volumeDims{0};
    ivec3 m_counts{0};
    bool m_hasMagnitude = false;
    bool m_hasMask = false;
    std::shared_ptr<const BrickInfo[]> m_bricks;  // brickCount() of them, written only by build()
};

// Chebyshev distance, in bricks, from each brick to the nearest brick with visible[id] != 0 (0 for
// a visible brick), capped at kMaxSkipDistance. Every brick within distance d - 1 of a brick at
// distance d >= 1 is invisible, so a ray may jump over that whole cube of bricks in one step.
constexpr int kMaxSkipDistance = 255;
std::vector<std::uint8_t> brickSkipDistances(const BrickGrid& grid,
                                             const std::vector<std::uint8_t>& visible);

}  // namespace focal
