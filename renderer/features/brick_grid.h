// BrickGrid: per-brick value range, max |g| and any-mask over the brick plus a one-voxel apron, and
// the DDA that walks a ray's bricks as consecutive [t0, t1) spans (METHOD §7).
// Choices: brick b covers index cells [B·b - 0.5, B·b + B - 0.5); spans are computed from integer
// plane indices (no repeated addition) and the last brick always extends to tOut (no gaps).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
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
    bool empty() const { return m_bricks.empty(); }
    // Distinct for every build() of a process (copies share it): what per-frame tables derived
    // from the grid are memoised by.
    std::uint64_t serial() const { return m_serial; }

    int brickId(int bx, int by, int bz) const { return bx + m_counts.x * (by + m_counts.y * bz); }
    ivec3 brickCoord(int id) const {
        return ivec3(id % m_counts.x, (id / m_counts.x) % m_counts.y,
                     id / (m_counts.x * m_counts.y));
    }
    const BrickInfo& brick(int id) const { return m_bricks[static_cast<std::size_t>(id)]; }
    const BrickInfo& brick(int bx, int by, int bz) const { return brick(brickId(bx, by, bz)); }
    // Brick holding index-space point p (voxel round(p)), clamped to the grid.
    ivec3 brickOf(const vec3& p) const {
        return ivec3(coordOf(p.x, 0), coordOf(p.y, 1), coordOf(p.z, 2));
    }
    // Index-space plane where brick coordinate c starts on an axis: B·c - 0.5.
    float planeIndex(int c) const { return static_cast<float>(c * m_brickSize) - 0.5f; }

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
    std::uint64_t m_serial = 0;
    ivec3 m_volumeDims{0};
    ivec3 m_counts{0};
    bool m_hasMagnitude = false;
    bool m_hasMask = false;
    std::vector<BrickInfo> m_bricks;
};

// Chebyshev distance, in bricks, from each brick to the nearest brick with visible[id] != 0 (0 for
// a visible brick), capped at kMaxSkipDistance. Every brick within distance d - 1 of a brick at
// distance d >= 1 is invisible, so a ray may jump over that whole cube of bricks in one step.
constexpr int kMaxSkipDistance = 255;
std::vector<std::uint8_t> brickSkipDistances(const BrickGrid& grid,
                                             const std::vector<std::uint8_t>& visible);

// One brick's part of a ray: [t0, t1) in the ray's t (world mm), brick id for BrickGrid::brick().
struct BrickSpan {
    float t0 = 0.0f;
    float t1 = 0.0f;
    int brickId = 0;
};

// DDA over the bricks for a ray in INDEX space: p(t) = originIndex + t·dirIndex, t in world mm,
// dirIndex not unit (the renderer maps world rays with indexFromWorld). Yields spans that are
// consecutive (t0 of one == t1 of the previous, bit for bit), non-empty, and cover [tIn, tOut)
// exactly; the first starts at tIn, the last ends at tOut. No allocation, no virtual call.
// Use: BrickIterator it(grid, o, d, tIn, tOut); for (BrickSpan s; it.next(s);) { ... }
class BrickIterator {
public:
    BrickIterator(const BrickGrid& grid, const vec3& originIndex, const vec3& dirIndex, float tIn,
                  float tOut)
        : m_grid(&grid), m_o(originIndex), m_d(dirIndex), m_t(tIn), m_tOut(tOut) {
        if (grid.empty() || !(tOut > tIn)) {
            m_done = true;
            return;
        }
        const vec3 p = originIndex + tIn * dirIndex;
        m_b = grid.brickOf(p);
        for (int a = 0; a < 3; ++a) {
            m_step[a] = m_d[a] > 0.0f ? 1 : (m_d[a] < 0.0f ? -1 : 0);
            // a point exactly on a plane belongs to the brick the ray enters
            if (m_step[a] < 0 && m_b[a] > 0 && p[a] <= grid.planeIndex(m_b[a])) {
                --m_b[a];
            }
            m_tNext[a] = planeTime(a);
        }
    }

    // Writes the next span and returns true; false when [tIn, tOut) is exhausted.
    bool next(BrickSpan& span) {
        while (!m_done) {
            int axis = 0;
            if (m_tNext[1] < m_tNext[axis])
                axis = 1;
            if (m_tNext[2] < m_tNext[axis])
                axis = 2;
            float t1 = m_tNext[axis];
            const bool last = !(t1 < m_tOut);
            if (last) {
                t1 = m_tOut;
            }
            const int id = m_grid->brickId(m_b.x, m_b.y, m_b.z);
            const float t0 = m_t;
            if (last) {
                m_done = true;
            } else {
                m_b[axis] += m_step[axis];
                m_tNext[axis] = planeTime(axis);
            }
            if (t1 > t0) {
                m_t = t1;
                span = BrickSpan{t0, t1, id};
                return true;
            }
        }
        return false;
    }

private:
    // Time the ray crosses the far plane of the current brick on axis a; +inf when it never does or
    // when that plane is the grid's outer face (the last brick extends to tOut).
    float planeTime(int a) const {
        const int s = m_step[a];
        if (s == 0) {
            return kInfinity;
        }
        const int c = s > 0 ? m_b[a] + 1 : m_b[a];
        if (s > 0 ? c >= m_grid->brickCounts()[a] : c <= 0) {
            return kInfinity;
        }
        const float t = (m_grid->planeIndex(c) - m_o[a]) / m_d[a];
        return std::isnan(t) ? kInfinity : t;
    }

    const BrickGrid* m_grid;
    vec3 m_o;
    vec3 m_d;
    float m_t;
    float m_tOut;
    ivec3 m_b{0};
    int m_step[3] = {0, 0, 0};
    float m_tNext[3] = {kInfinity, kInfinity, kInfinity};
    bool m_done = false;
};

// Calls f(const BrickSpan&) for each span of the ray in order; f returns false to stop early.
template <typename F>
inline void forEachBrickSpan(const BrickGrid& grid, const vec3& originIndex, const vec3& dirIndex,
                             float tIn, float tOut, F&& f) {
    BrickIterator it(grid, originIndex, dirIndex, tIn, tOut);
    for (BrickSpan span; it.next(span);) {
        if (!f(static_cast<const BrickSpan&>(span))) {
            return;
        }
    }
}

}  // namespace focal
