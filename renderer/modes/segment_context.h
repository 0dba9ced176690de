// Per-frame and per-ray data of the integrators and the shared cell walk with brick skipping
// (METHOD §1, §3, §7). T = float (interactive) or double (reference); V = int16_t or float voxels.
// Skipping is decided per brick run on the exact sample positions (computed positions are monotone
// in k, so a run whose first and last cells lie in brick b lies wholly in b): skipping = off bit
// for bit.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "renderer/brick_grid.h"
#include "renderer/compositing.h"
#include "renderer/feature_volumes.h"
#include "renderer/frame_stats.h"
#include "renderer/math.h"
#include "renderer/ray_lattice.h"
#include "renderer/render_settings.h"
#include "renderer/segments.h"
#include "renderer/transfer_function.h"
#include "renderer/volume.h"

namespace focal::kernel {

template <typename T>
using Vec3 = glm::vec<3, T>;
template <typename T>
using Vec4 = glm::vec<4, T>;

// f(x) of METHOD §0 on raw voxels: clamp to [0, n-1], nested lerp x, then y, then z, exactly as
// Volume::sample does (tests compare the two bit for bit). No allocation, no virtual call.
template <typename V, typename T>
struct VoxelSampler {
    const V* data = nullptr;
    int nx = 1, ny = 1, nz = 1;
    std::ptrdiff_t sy = 1, sz = 1;
    T hx = 0, hy = 0, hz = 0;  // n - 1 per axis

    static VoxelSampler make(const V* d, ivec3 n) {
        VoxelSampler s;
        s.data = d;
        s.nx = n.x;
        s.ny = n.y;
        s.nz = n.z;
        s.sy = n.x;
        s.sz = static_cast<std::ptrdiff_t>(n.x) * n.y;
        s.hx = static_cast<T>(n.x - 1);
        s.hy = static_cast<T>(n.y - 1);
        s.hz = static_cast<T>(n.z - 1);
        return s;
    }

    static void axis(T x, T hi, int n, std::ptrdiff_t stride, std::ptrdiff_t& base, T& f,
                     std::ptrdiff_t& d) {
        const T c = clampOrLo(x, T(0), hi);  // NaN -> 0, as Volume::sample
        const T fl = std::floor(c);
        const int i = static_cast<int>(fl);
        f = c - fl;
        base += static_cast<std::ptrdiff_t>(i) * stride;
        d = i + 1 < n ? stride : 0;
    }

    T operator()(const Vec3<T>& p) const {
        std::ptrdiff_t base = 0, dx, dy, dz;
        T fx, fy, fz;
        axis(p.x, hx, nx, 1, base, fx, dx);
        axis(p.y, hy, ny, sy, base, fy, dy);
        axis(p.z, hz, nz, sz, base, fz, dz);
        const V* b = data + base;
        auto at = [b](std::ptrdiff_t o) { return static_cast<T>(b[o]); };
        const T c00 = lerp(at(0), at(dx), fx);
        const T c10 = lerp(at(dy), at(dx + dy), fx);
        const T c01 = lerp(at(dz), at(dx + dz), fx);
        const T c11 = lerp(at(dy + dz), at(dx + dy + dz), fx);
        const T c0 = lerp(c00, c10, fy);
        const T c1 = lerp(c01, c11, fy);
        return lerp(c0, c1, fz);
    }
};

// Classification of one region (context or focal): LUT on the float path, the exact TF from its
// control points on the double (reference) path; label objects by the nearest label voxel.
template <typename T>
struct Classifier {
    const TfLut* lut = nullptr;
    const TransferFunction* tf = nullptr;
    const Volume* labels = nullptr;  // int16 label volume of the same geometry, or null
    T hRefMm = 1;

    int labelAt(const Vec3<T>& p) const {
        const ivec3 n = labels->dims();
        auto near = [](T x, int nmax) {
            const T c = !(x >= T(0)) ? T(0) : std::fmin(x, static_cast<T>(nmax - 1));
            return static_cast<int>(c + T(0.5));
        };
        return static_cast<int>(labels->value(near(p.x, n.x), near(p.y, n.y), near(p.z, n.z)));
    }

    Vec4<T> operator()(T v, const Vec3<T>& p) const {
        const int label = labels ? labelAt(p) : -1;
        if constexpr (std::is_same_v<T, double>) {
            return tf->evaluate(v, label);
        } else {
            return labels ? lut->lookup(v, label) : lut->lookup(v);
        }
    }
};

// Everything an integrator reads that is the same for every ray of a frame.
template <typename T, typename V>
struct FrameKernel {
    VoxelSampler<V, T> field;
    const Volume* volume = nullptr;
    const FeatureVolumes* features = nullptr;  // parts as requiredFeatures() says, or null
    const BrickGrid* bricks = nullptr;         // null: no skipping
    Classifier<T> context;
    Classifier<T> focal;
    const std::uint8_t* contextVisible = nullptr;  // per brick id: the context TF can see it
    const std::uint8_t* focalVisible = nullptr;    // per brick id: the focal TF can see it
    ContextSettings ctx;
    FocalSettings foc;
    LightingSettings light;
    T terminationEps = 0;           // T <= eps stops the ray (0: never)
    T gradEps = 0;                  // |g| < eps is flat (METHOD §2)
    dmat3 gradWorldFromIndex{1.0};  // A^-T: index-space gradient -> value/mm
    double voxelMm = 1.0;           // s_min
    double isoTolIndex = 1e-4;      // bisection stops below this many voxels along the ray
};

// One ray in index space: p(t) = oIdx + t * dIdx with t the world-mm parameter of the camera ray.
template <typename T>
struct RayKernel {
    Vec3<T> oIdx{0};
    Vec3<T> dIdx{0};
    Vec3<T> dirWorld{0, 0, 1};
    RayLattice lattice{1.0, 0.0};
    double depthOffset = 0.0;  // (origin - eye) . viewAxis - zNear, over (zFar - zNear)
    double depthRate = 0.0;    // (d . viewAxis) / (zFar - zNear)
    double dIdxLength = 1.0;   // |dIdx|: index units per mm along the ray
    dvec3 invDIdx{0.0};        // 1 / dIdx per axis (0 where dIdx is 0): brick exit planes

    Vec3<T> at(double t) const { return oIdx + static_cast<T>(t) * dIdx; }
    // Normalised depth delta in [0, 1] of METHOD §5 dmip.
    double depth(double t) const { return clampOrLo(depthOffset + t * depthRate, 0.0, 1.0); }
};

// Time the index-space ray leaves the cell region of brick `b` (planes B*c - 0.5), +inf if never.
template <typename T>
inline double brickExit(const BrickGrid& grid, const RayKernel<T>& ray, const ivec3& b) {
    double tExit = kInfinity;
    for (int a = 0; a < 3; ++a) {
        const double d = static_cast<double>(ray.dIdx[a]);
        if (d == 0.0 || ray.invDIdx[a] == 0.0) {
            continue;
        }
        const int c = d > 0.0 ? b[a] + 1 : b[a];
        if (d > 0.0 ? c >= grid.brickCounts()[a] : c <= 0) {
            continue;  // the outer face: the brick extends to the box exit
        }
        const double t =
            (static_cast<double>(grid.planeIndex(c)) - static_cast<double>(ray.oIdx[a])) / d;
        tExit = std::fmin(tExit, t);
    }
    return tExit;
}

// Walks the cells of [a, b) on the ray's lattice in order.
//   visit(const LatticeCell&, const Vec3<T>& p) -> bool: false stops the walk (termination);
//   skipRun(int brickId, std::int64_t kFirst, std::int64_t kLast) -> bool: true removes the whole
//   run of cells whose samples lie in that brick (called only when bricks != null).
// Returns false when visit stopped the walk.
template <typename T, typename Visit, typename SkipRun>
inline bool walkCells(const RayKernel<T>& ray, double a, double b, const BrickGrid* bricks,
                      FrameCounters& counters, Visit&& visit, SkipRun&& skipRun) {
    const RayLattice& lat = ray.lattice;
    const CellRange range = lat.cells(a, b);
    if (range.empty()) {
        return true;
    }
    auto visitRange = [&](std::int64_t k0, std::int64_t k1) {
        for (std::int64_t k = k0; k <= k1; ++k) {
            const LatticeCell c = lat.cell(k, a, b);
            if (!(c.length > 0.0)) {
                continue;
            }
            ++counters.cellsSampled;
            if (!visit(c, ray.at(c.mid))) {
                counters.cellsTerminated += static_cast<std::uint64_t>(range.last - k);
                return false;
            }
        }
        return true;
    };
    if (bricks == nullptr || bricks->empty()) {
        return visitRange(range.first, range.last);
    }
    const BrickGrid& grid = *bricks;
    // Brick of a sample: floor((x + 0.5) / B) clamped, as BrickGrid::brickOf but with a
    // reciprocal multiply (exact for B = 8). Any monotone rule within the one-voxel apron is safe.
    const float invB = 1.0f / static_cast<float>(grid.brickSize());
    const ivec3 lastBrick = grid.brickCounts() - ivec3(1);
    auto coord = [invB](float x, int last) {
        const float c = std::floor((x + 0.5f) * invB);
        return !(c >= 0.0f) ? 0 : (c >= static_cast<float>(last) ? last : static_cast<int>(c));
    };
    auto brickOfCell = [&](std::int64_t k) {
        const Vec3<T> p = ray.at(lat.cell(k, a, b).mid);
        return ivec3(coord(static_cast<float>(p.x), lastBrick.x),
                     coord(static_cast<float>(p.y), lastBrick.y),
                     coord(static_cast<float>(p.z), lastBrick.z));
    };
    std::int64_t k = range.first;
    ivec3 next(0);
    bool haveNext = false;  // the brick of cell k, found while closing the previous run
    while (k <= range.last) {
        const ivec3 bk = haveNext ? next : brickOfCell(k);
        haveNext = false;
        // Last cell of this brick's run: estimate from the exit plane, then correct exactly.
        std::int64_t kEnd = range.last;
        const double tExit = brickExit(grid, ray, bk);
        if (tExit < b) {
            kEnd = std::clamp(lat.cellOf(tExit), k, range.last);
        }
        while (kEnd > k && brickOfCell(kEnd) != bk) {
            --kEnd;
        }
        while (kEnd < range.last) {
            const ivec3 bn = brickOfCell(kEnd + 1);
            if (bn != bk) {
                next = bn;
                haveNext = true;
                break;
            }
            ++kEnd;
        }
        ++counters.bricksVisited;
        const int id = grid.brickId(bk.x, bk.y, bk.z);
        if (skipRun(id, k, kEnd)) {
            ++counters.bricksSkipped;
            counters.cellsSkipped += static_cast<std::uint64_t>(kEnd - k + 1);
        } else if (!visitRange(k, kEnd)) {
            return false;
        }
        k = kEnd + 1;
    }
    return true;
}

// Central-difference gradient of f at index point p (one voxel step), in value/mm (A^-T).
template <typename T, typename V>
inline Vec3<T> centralGradientWorld(const FrameKernel<T, V>& fk, const Vec3<T>& p) {
    Vec3<T> gi;
    for (int a = 0; a < 3; ++a) {
        Vec3<T> e(0);
        e[a] = T(1);
        gi[a] = T(0.5) * (fk.field(p + e) - fk.field(p - e));
    }
    const dvec3 gw = fk.gradWorldFromIndex * dvec3(gi);
    return Vec3<T>(gw);
}

// The world gradient the integrators shade with: the feature volume's trilinear gradient when it
// was built, else central differences of f.
template <typename T, typename V>
inline Vec3<T> gradientWorld(const FrameKernel<T, V>& fk, const Vec3<T>& p) {
    if (fk.features != nullptr && fk.features->hasGradient()) {
        return Vec3<T>(fk.features->gradientAt(vec3(p)));
    }
    return centralGradientWorld(fk, p);
}

}  // namespace focal::kernel
