// Per-frame and per-ray data of the integrators and the shared cell walk with brick skipping
// (METHOD §1, §3, §7). T = float (interactive) or double (reference); V = int16_t or float voxels.
// Skipping is decided per brick run on the exact sample positions (computed positions are monotone
// in k, so a run whose first and last cells lie in brick b lies wholly in b): skipping = off bit
// for bit.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "renderer/classify/compositing.h"
#include "renderer/classify/transfer_function.h"
#include "renderer/core/frame_stats.h"
#include "renderer/core/math.h"
#include "renderer/core/render_settings.h"
#include "renderer/core/trilinear.h"
#include "renderer/core/volume.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/features/reference_features.h"
#include "renderer/focal/segments.h"
#include "renderer/sampling/chunk_sampler.h"
#include "renderer/sampling/ray_lattice.h"

namespace focal::kernel {

template <typename T>
using Vec3 = glm::vec<3, T>;
template <typename T>
using Vec4 = glm::vec<4, T>;

// f(x) of METHOD §0 on raw voxels through core/trilinear.h, as Volume::sample (tests compare the
// two bit for bit). No allocation, no virtual call.
template <typename V, typename T>
struct VoxelSampler {
    const V* data = nullptr;
    int nx = 1, ny = 1, nz = 1;
    std::ptrdiff_t sy = 1, sz = 1;
    T hx = 0, hy = 0, hz = 0;  // n - 1 per axis
    // The chunk sampler's choice for this field (chunkRay, ChunkRay::simd): the renderer's own
    // option, carried with the field every packed sampler reads; the bits are the same either way.
    bool simd = true;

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

    T operator()(const Vec3<T>& p) const {
        const std::ptrdiff_t stride[3] = {1, sy, sz};
        const TrilinearCorners<T> k = trilinearCorners(p, ivec3(nx, ny, nz), stride);
        const V* b = data + k.base;
        return trilinearBlend(k, [b](std::ptrdiff_t o) { return static_cast<T>(b[o]); });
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
    // Reference mode only (T = double): the same parts in double, computed from the volume, which
    // every feature read of the double path takes instead of `features` (featureGradient etc.).
    const ReferenceFeatures* reference = nullptr;
    const BrickGrid* bricks = nullptr;  // null: no skipping
    Classifier<T> context;
    Classifier<T> focal;
    // Per brick id: 0 where the context / focal classification can see the brick, else the
    // chessboard distance to the nearest such brick (brickSkipDistances); null: no skipping.
    const std::uint8_t* contextSkip = nullptr;
    const std::uint8_t* focalSkip = nullptr;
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
    Vec3<T> oIdx{0};  // the double ray below rounded to T (the brick walk's plane times)
    Vec3<T> dIdx{0};
    dvec3 oIdxD{0.0};  // the ray in double, as the double path has it: every sample position
    dvec3 dIdxD{0.0};  // is float(oIdxD + t dIdxD) on the float path (one rounding)
    Vec3<T> dirWorld{0, 0, 1};
    RayLattice lattice{1.0, 0.0};
    double depthOffset = 0.0;  // (origin - eye) . viewAxis - zNear, over (zFar - zNear)
    double depthRate = 0.0;    // (d . viewAxis) / (zFar - zNear)
    double dIdxLength = 1.0;   // |dIdx|: index units per mm along the ray
    dvec3 invDIdx{0.0};        // 1 / dIdx per axis (0 where dIdx is 0): brick exit planes

    // The double path's position, rounded once to T: nearest-voxel decisions (mask, labels) read
    // float(p) on both paths, so they agree; iso re-decides its sign near v (modes/iso.cpp). The
    // reference mode's own mask (FrameKernel::reference) is read at the double p.
    Vec3<T> at(double t) const { return Vec3<T>(oIdxD + t * dIdxD); }
    dvec3 atD(double t) const { return oIdxD + t * dIdxD; }
    // Normalised depth delta in [0, 1] of METHOD §5 dmip.
    double depth(double t) const { return clampOrLo(depthOffset + t * depthRate, 0.0, 1.0); }
};

// iso's skip rule for a brick (METHOD §7) and value v: 0 sampled, 1 every sample below v, 2 every
// sample above v. A NaN sample (a NaN voxel, or 0 * Inf in the lerp next to an Inf voxel) is below
// v, so only a brick of finite voxels may be wholly above. Two touching bricks share apron voxels,
// so two skipped ones that touch have the same class: a cube of skipped bricks has one side.
template <typename T>
inline int isoBrickClass(const BrickInfo& b, T v) {
    if (!(b.minValue <= b.maxValue)) {
        return 0;
    }
    if (b.maxValue < v) {
        return 1;
    }
    return b.minValue > v && b.allFinite ? 2 : 0;
}

// The axis whose plane time comes first, ties to the higher axis (z before y before x): the one
// order every brick DDA of the integrators steps in, so their walks cross the same bricks.
inline int firstPlaneAxis(const double (&tNext)[3]) {
    return tNext[0] < tNext[1] ? (tNext[0] < tNext[2] ? 0 : 2) : (tNext[1] < tNext[2] ? 1 : 2);
}

// Which brick a sample lies in and when the ray leaves a cube of bricks, in the ray's t (mm).
// Brick of a sample: floor((x + 0.5) / B) clamped, as BrickGrid::brickOf with a reciprocal
// multiply; exit planes B·c - 0.5. Run ends found this way are exact only to rounding, which is
// safe: a brick's summary covers a one-voxel apron, i.e. every sample within half a voxel of its
// cells, so a sample attributed to a neighbouring brick by rounding still reads covered voxels.
template <typename T>
struct BrickWalk {
    const BrickGrid& grid;
    const RayKernel<T>& ray;
    float invB;
    ivec3 last;
    double brickSize;

    BrickWalk(const BrickGrid& g, const RayKernel<T>& r)
        : grid(g),
          ray(r),
          invB(1.0f / static_cast<float>(g.brickSize())),
          last(g.brickCounts() - ivec3(1)),
          brickSize(static_cast<double>(g.brickSize())) {}

    // floor(c) clamped to [0, lastC]; the conversion truncates, which is floor for c >= 0, and a
    // libm-free floor is a long sequence without SSE4.1 (several per run of the walk).
    static int coord(float x, float invB, int lastC) {
        const float c = (x + 0.5f) * invB;
        return !(c >= 0.0f) ? 0 : (c >= static_cast<float>(lastC) ? lastC : static_cast<int>(c));
    }
    ivec3 brickAt(const Vec3<T>& p) const {
        return ivec3(coord(static_cast<float>(p.x), invB, last.x),
                     coord(static_cast<float>(p.y), invB, last.y),
                     coord(static_cast<float>(p.z), invB, last.z));
    }
    // Time the ray leaves the bricks [b - r, b + r] per axis (r >= 0); +inf when it leaves them
    // only through the grid's outer faces (the outer bricks extend to the box).
    double exitTime(const ivec3& b, int r) const {
        double tExit = kInfinity;
        for (int a = 0; a < 3; ++a) {
            const double inv = ray.invDIdx[a];
            if (inv == 0.0) {
                continue;
            }
            const int c = inv > 0.0 ? b[a] + r + 1 : b[a] - r;
            if (inv > 0.0 ? c > last[a] : c <= 0) {
                continue;
            }
            const double plane = brickSize * static_cast<double>(c) - 0.5;
            // A compare, not fmin (a libm call without fast-math); tExit is never NaN.
            const double t = (plane - static_cast<double>(ray.oIdx[a])) * inv;
            tExit = t < tExit ? t : tExit;
        }
        return tExit;
    }
    // From brick b on, the time the ray enters the first brick with skipDistance != 0 (+inf
    // when none before tEnd), by a DDA over the brick planes; counts the visible bricks it
    // passes. Plane times come from the plane index each step (no accumulated error).
    double visibleRunEnd(ivec3 b, double tEnd, const std::uint8_t* skipDistance,
                         FrameCounters& counters) const {
        double tNext[3];
        int step[3];
        for (int a = 0; a < 3; ++a) {
            step[a] = ray.invDIdx[a] > 0.0 ? 1 : (ray.invDIdx[a] < 0.0 ? -1 : 0);
            tNext[a] = planeTime(a, b[a], step[a]);
        }
        for (;;) {
            const int a = firstPlaneAxis(tNext);
            const double t = tNext[a];
            if (!(t < tEnd)) {
                return kInfinity;
            }
            b[a] += step[a];
            if (skipDistance[grid.brickId(b.x, b.y, b.z)] != 0) {
                return t;
            }
            ++counters.bricksVisited;
            tNext[a] = planeTime(a, b[a], step[a]);
        }
    }
    // Time the ray crosses the far plane of brick coordinate c on axis a moving by step; +inf
    // for no motion or the grid's outer face.
    double planeTime(int a, int c, int step) const {
        if (step == 0) {
            return kInfinity;
        }
        const int plane = step > 0 ? c + 1 : c;
        if (step > 0 ? plane > last[a] : plane <= 0) {
            return kInfinity;
        }
        return (brickSize * static_cast<double>(plane) - 0.5 - static_cast<double>(ray.oIdx[a])) *
               ray.invDIdx[a];
    }
};

// The cells of [a, b) on the ray's lattice: the two end cells clipped (RayLattice::cell), the
// interior ones of length h with midpoint (k + 1/2 + j) h, bit for bit as RayLattice::cell.
struct SegmentCells {
    const RayLattice& lat;
    double a, b;
    CellRange range;

    SegmentCells(const RayLattice& l, double a0, double b0)
        : lat(l), a(a0), b(b0), range(l.cells(a0, b0)) {}

    LatticeCell cell(std::int64_t k) const {
        if (k > range.first && k < range.last) {
            LatticeCell c;
            c.lo = lat.tau(k);
            c.hi = lat.tau(k + 1);
            c.mid = (static_cast<double>(k) + 0.5 + lat.jitter()) * lat.step();
            c.length = lat.step();
            return c;
        }
        return lat.cell(k, a, b);
    }
    // Last cell of a run that starts at k and whose bricks the ray leaves at tExit (>= k).
    std::int64_t runEnd(std::int64_t k, double tExit) const {
        if (!(tExit < b)) {
            return range.last;
        }
        return std::clamp(lat.firstMidAtOrAfter(tExit) - 1, k, range.last);
    }
};

// Visits cells k0..k1 in order; false when visit stopped the walk (termination).
template <typename T, typename Visit>
inline bool visitCells(const RayKernel<T>& ray, const SegmentCells& cells, std::int64_t k0,
                       std::int64_t k1, FrameCounters& counters, Visit& visit) {
    for (std::int64_t k = k0; k <= k1; ++k) {
        const LatticeCell c = cells.cell(k);
        if (!(c.length > 0.0)) {
            continue;
        }
        ++counters.cellsSampled;
        if (!visit(c, ray.at(c.mid))) {
            counters.cellsTerminated += static_cast<std::uint64_t>(cells.range.last - k);
            return false;
        }
    }
    return true;
}

// Walks the cells of [a, b) on the ray's lattice in order, one brick run at a time.
//   visitRun(const SegmentCells&, std::int64_t k0, std::int64_t k1) -> bool visits cells k0..k1
//   (visitCells, or in chunks); false stops the walk (termination);
//   skipRun(int brickId, std::int64_t kFirst, std::int64_t kLast) -> bool: true removes the whole
//   run of cells whose samples lie in that brick (called only when bricks != null).
// Returns false when the walk was stopped.
// This form walks only the cells kFrom..kTo of `cells` (a sub-range of cells.range).
template <typename T, typename VisitRun, typename SkipRun>
inline bool walkRuns(const RayKernel<T>& ray, const SegmentCells& cells, std::int64_t kFrom,
                     std::int64_t kTo, const BrickGrid* bricks, FrameCounters& counters,
                     VisitRun&& visitRun, SkipRun&& skipRun) {
    if (kTo < kFrom) {
        return true;
    }
    if (bricks == nullptr || bricks->empty()) {
        return visitRun(cells, kFrom, kTo);
    }
    const BrickWalk<T> walk(*bricks, ray);
    for (std::int64_t k = kFrom; k <= kTo;) {
        const ivec3 bk = walk.brickAt(ray.at(cells.cell(k).mid));
        const std::int64_t kEnd = std::min(kTo, cells.runEnd(k, walk.exitTime(bk, 0)));
        ++counters.bricksVisited;
        if (skipRun(bricks->brickId(bk.x, bk.y, bk.z), k, kEnd)) {
            ++counters.bricksSkipped;
            counters.cellsSkipped += static_cast<std::uint64_t>(kEnd - k + 1);
        } else if (!visitRun(cells, k, kEnd)) {
            return false;
        }
        k = kEnd + 1;
    }
    return true;
}

template <typename T, typename VisitRun, typename SkipRun>
inline bool walkRuns(const RayKernel<T>& ray, double a, double b, const BrickGrid* bricks,
                     FrameCounters& counters, VisitRun&& visitRun, SkipRun&& skipRun) {
    const SegmentCells cells(ray.lattice, a, b);
    return walkRuns(ray, cells, cells.range.first, cells.range.last, bricks, counters, visitRun,
                    skipRun);
}

// walkRuns with a per-cell visit(const LatticeCell&, const Vec3<T>& p) -> bool.
template <typename T, typename Visit, typename SkipRun>
inline bool walkCells(const RayKernel<T>& ray, double a, double b, const BrickGrid* bricks,
                      FrameCounters& counters, Visit&& visit, SkipRun&& skipRun) {
    return walkRuns(
        ray, a, b, bricks, counters,
        [&](const SegmentCells& cells, std::int64_t k0, std::int64_t k1) {
            return visitCells(ray, cells, k0, k1, counters, visit);
        },
        skipRun);
}

// The chunk sampler's view of a float ray through an int16 field.
inline ChunkRay chunkRay(const VoxelSampler<std::int16_t, float>& field,
                         const RayKernel<float>& ray, const std::uint8_t* hardMask) {
    return ChunkRay{field.data,
                    field.nx,
                    field.ny,
                    field.nz,
                    field.sy,
                    field.sz,
                    field.hx,
                    field.hy,
                    field.hz,
                    ray.oIdxD.x,
                    ray.oIdxD.y,
                    ray.oIdxD.z,
                    ray.dIdxD.x,
                    ray.dIdxD.y,
                    ray.dIdxD.z,
                    ray.lattice.step(),
                    ray.lattice.jitter(),
                    hardMask,
                    field.simd};
}

// Visits cells k0..k1 of a run in order, the interior ones in packed runs through sampleRun on the
// float / int16 path: chunkCell(const LatticeCell&, const Vec3<T>& p, T value) -> bool for each
// candidate cell (the others are passed: the caller's hull and mask say they change nothing),
// cell(const LatticeCell&, const Vec3<T>& p) -> bool for the two clipped end cells and on the
// other paths. False stops the walk (termination), with the counters visitCells keeps.
template <typename T, typename V, typename ChunkCell, typename Cell>
inline bool visitRunChunked(const VoxelSampler<V, T>& field, const RayKernel<T>& ray,
                            const SegmentCells& cells, std::int64_t k0, std::int64_t k1,
                            float hullLo, float hullHi, const std::uint8_t* hardMask,
                            FrameCounters& counters, ChunkCell& chunkCell, Cell& cell) {
    if constexpr (std::is_same_v<T, float> && std::is_same_v<V, std::int16_t>) {
        const std::int64_t i0 = std::max(k0, cells.range.first + 1);
        const std::int64_t i1 = std::min(k1, cells.range.last - 1);
        if (i1 >= i0) {
            if (!visitCells(ray, cells, k0, i0 - 1, counters, cell)) {
                return false;
            }
            const ChunkRay cr = chunkRay(field, ray, hardMask);
            // Longer runs when a hard mask thins them (packed gathers), else one chunk.
            const int runCells = hardMask != nullptr ? kRunCells : kChunkCells;
            RunSamples s;
            for (std::int64_t k = i0; k <= i1; k += runCells) {
                const int n = static_cast<int>(std::min<std::int64_t>(runCells, i1 - k + 1));
                sampleRun(cr, k, n, hullLo, hullHi, nullptr, s);
                for (int slot = 0; slot < s.count; ++slot) {
                    const int i = s.cell[slot];
                    if (!chunkCell(cells.cell(k + i), Vec3<T>(s.px[slot], s.py[slot], s.pz[slot]),
                                   s.value[slot])) {
                        counters.cellsSampled += static_cast<std::uint64_t>(i + 1);
                        counters.cellsTerminated +=
                            static_cast<std::uint64_t>(cells.range.last - (k + i));
                        return false;
                    }
                }
                counters.cellsSampled += static_cast<std::uint64_t>(n);
            }
            return visitCells(ray, cells, i1 + 1, k1, counters, cell);
        }
    }
    return visitCells(ray, cells, k0, k1, counters, cell);
}

// walkCells for a skip decision fixed for the frame: skipDistance[id] is 0 for a brick the mode
// may see, else the chessboard distance to the nearest such brick (brickSkipDistances), so a run
// of invisible bricks is crossed in one step per cube rather than one per brick. The visited
// cells are those of walkCells with skipRun = (skipDistance[id] != 0).
//   visitRun(const SegmentCells&, std::int64_t k0, std::int64_t k1) -> bool visits cells k0..k1
//   (visitCells, or a chunked equivalent) and returns false when the walk stops.
// This form walks only the cells kFrom..kTo of `cells` (a sub-range of cells.range): the cells
// themselves, and so every visited sample, are those of the whole walk.
template <typename T, typename VisitRun>
inline bool walkVisibleCells(const RayKernel<T>& ray, const SegmentCells& cells, std::int64_t kFrom,
                             std::int64_t kTo, const BrickGrid* bricks,
                             const std::uint8_t* skipDistance, FrameCounters& counters,
                             VisitRun&& visitRun) {
    if (kTo < kFrom) {
        return true;
    }
    if (bricks == nullptr || bricks->empty() || skipDistance == nullptr) {
        return visitRun(cells, kFrom, kTo);
    }
    const BrickWalk<T> walk(*bricks, ray);
    // The DDA of a visible run looks no further than the cells asked for (a recast walks short
    // stretches of a long ray: to the segment's end it cost 8 % of a focal move, measured).
    const double tTo = kTo < cells.range.last ? std::min(cells.b, cells.lat.tau(kTo + 1)) : cells.b;
    for (std::int64_t k = kFrom; k <= kTo;) {
        const ivec3 bk = walk.brickAt(ray.at(cells.cell(k).mid));
        const int dist = skipDistance[bricks->brickId(bk.x, bk.y, bk.z)];
        std::int64_t kEnd = 0;
        if (dist == 0) {
            // Consecutive visible bricks make one run (whole chunks for the SIMD sampler),
            // followed by an incremental DDA until the first brick it may skip.
            ++counters.bricksVisited;
            kEnd =
                std::min(kTo, cells.runEnd(k, walk.visibleRunEnd(bk, tTo, skipDistance, counters)));
            if (!visitRun(cells, k, kEnd)) {
                return false;
            }
        } else {
            kEnd = std::min(kTo, cells.runEnd(k, walk.exitTime(bk, dist - 1)));
            // Bricks crossed by the jump: one plus the brick planes between its first and last
            // sample, as the brick-by-brick walk would have counted them.
            const ivec3 be = walk.brickAt(ray.at(cells.cell(kEnd).mid));
            const ivec3 db = glm::abs(be - bk);
            const auto crossed = static_cast<std::uint64_t>(1 + db.x + db.y + db.z);
            counters.bricksVisited += crossed;
            counters.bricksSkipped += crossed;
            counters.cellsSkipped += static_cast<std::uint64_t>(kEnd - k + 1);
        }
        k = kEnd + 1;
    }
    return true;
}

template <typename T, typename VisitRun>
inline bool walkVisibleCells(const RayKernel<T>& ray, double a, double b, const BrickGrid* bricks,
                             const std::uint8_t* skipDistance, FrameCounters& counters,
                             VisitRun&& visitRun) {
    const SegmentCells cells(ray.lattice, a, b);
    return walkVisibleCells(ray, cells, cells.range.first, cells.range.last, bricks, skipDistance,
                            counters, visitRun);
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

// The integrators' feature reads at index point p. Call only where fk.features has the part: the
// reference features hold exactly the parts fk.features holds. On the reference path they read
// the double features at the double p; otherwise the interactive parts at float(p).
template <typename T, typename V>
inline Vec3<T> featureGradient(const FrameKernel<T, V>& fk, const Vec3<T>& p) {
    if constexpr (std::is_same_v<T, double>) {
        if (fk.reference != nullptr) {
            return fk.reference->gradientAt(p);
        }
    }
    return Vec3<T>(fk.features->gradientAt(vec3(p)));
}
template <typename T, typename V>
inline T featureMagnitude(const FrameKernel<T, V>& fk, const Vec3<T>& p) {
    if constexpr (std::is_same_v<T, double>) {
        if (fk.reference != nullptr) {
            return fk.reference->magnitudeAt(p);
        }
    }
    return static_cast<T>(fk.features->magnitudeAt(vec3(p)));
}
template <typename T, typename V>
inline bool featureMaskNearest(const FrameKernel<T, V>& fk, const Vec3<T>& p) {
    if constexpr (std::is_same_v<T, double>) {
        if (fk.reference != nullptr) {
            return fk.reference->maskNearest(p);
        }
    }
    return fk.features->maskNearest(vec3(p));
}
template <typename T, typename V>
inline T featureSoftMask(const FrameKernel<T, V>& fk, const Vec3<T>& p) {
    if constexpr (std::is_same_v<T, double>) {
        if (fk.reference != nullptr) {
            return fk.reference->maskAt(p);
        }
    }
    return static_cast<T>(fk.features->maskAt(vec3(p)));
}

// The world gradient the integrators shade with: the feature volume's trilinear gradient when it
// was built, else central differences of f.
template <typename T, typename V>
inline Vec3<T> gradientWorld(const FrameKernel<T, V>& fk, const Vec3<T>& p) {
    if (fk.features != nullptr && fk.features->hasGradient()) {
        return featureGradient(fk, p);
    }
    return centralGradientWorld(fk, p);
}

}  // namespace focal::kernel
