// `iso` for the context and the focal region (METHOD §5): sign changes of f - v between
// consecutive samples (the segment entry is sample -1), refined by bisection to 1e-4 voxel along
// the ray, shaded by the headlight; opacity < 1 lets later crossings show through.
// Choices: "above" is f >= v; an entry already above v is a hit at the entry (a cap on cut faces,
// focal borders and the volume box); bisection needs only signs, so a skipped brick (range
// excluding v, its side known from the range) brackets a crossing exactly as its first sample
// would.
// Precision (METHOD §4): f >= v is a discrete decision, so a float value within rounding of v
// may take the other branch than the double path (a missed or extra crossing: a whole surface,
// measured 144/255 on the liver). The float path therefore re-decides, in double and exactly as
// the double path computes it (its position oIdx + t dIdx and its trilinear f), every sample whose
// float value lies within `band` of v, where band bounds |f_float(p) - f_double(p_double)| (see
// IsoSide). Both paths then take the same branch at every sample, bisection steps included; the
// double path is unchanged. The re-decision is a function of t alone, so skipping on = off, SIMD =
// scalar and 1 = 8 threads still hold bit for bit.
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <type_traits>

#include "renderer/classify/shading.h"
#include "renderer/integrate/modes.h"

namespace focal::kernel {
namespace {

// "f >= v" at the sample of t, decided as the double path decides it.
// band >= |f_float(p_float) - f_double(p_double)|, with u = 2^-24, R = max - min and
// M = max |value| over the finite voxels: p_float = float(p_double) per axis (RayKernel::at), so
// |dp_a| <= u |p_a| <= u (n_a + 1) inside the box, and trilinear f is R-Lipschitz per axis; the
// three nested float lerps add <= 15 u M. Both terms are doubled for margin. A NaN value is below
// v on both paths.
template <typename T, typename V>
struct IsoSide {
    const RayKernel<T>& ray;
    VoxelSampler<V, double> fieldD;
    T v;
    T band = 0;

    IsoSide(const FrameKernel<T, V>& fk, const RayKernel<T>& r, T value)
        : ray(r),
          fieldD(VoxelSampler<V, double>::make(fk.field.data,
                                               ivec3(fk.field.nx, fk.field.ny, fk.field.nz))),
          v(value) {
        if constexpr (std::is_same_v<T, float>) {
            const double lo = static_cast<double>(fk.volume->minValue());
            const double hi = static_cast<double>(fk.volume->maxValue());
            const double u = 0x1p-24;
            const double extent =
                static_cast<double>(fk.field.nx) + fk.field.ny + fk.field.nz + 3.0;
            const double m = std::fmax(std::fabs(lo), std::fabs(hi));
            band = static_cast<T>(2.0 * (u * extent * (hi - lo) + 15.0 * u * m));
        }
    }
    // f = fk.field(ray.at(t)), the float path's value there.
    bool operator()(double t, T f) const {
        if constexpr (std::is_same_v<T, float>) {
            if (std::fabs(f - v) <= band) {
                return fieldD(ray.atD(t)) >= static_cast<double>(v);
            }
        }
        return f >= v;
    }
};

// centralGradientWorld, its six probes in one packed batch (the same points and arithmetic).
inline Vec3<float> centralGradientPacked(const FrameKernel<float, std::int16_t>& fk,
                                         const ChunkRay& cr, const Vec3<float>& p) {
    float px[6], py[6], pz[6], f[6];
    for (int a = 0; a < 3; ++a) {
        Vec3<float> e(0.0f);
        e[a] = 1.0f;
        const Vec3<float> qp = p + e;
        const Vec3<float> qm = p - e;
        px[2 * a] = qp.x;
        py[2 * a] = qp.y;
        pz[2 * a] = qp.z;
        px[2 * a + 1] = qm.x;
        py[2 * a + 1] = qm.y;
        pz[2 * a + 1] = qm.z;
    }
    samplePoints(cr, px, py, pz, 6, f);
    Vec3<float> gi;
    for (int a = 0; a < 3; ++a) {
        gi[a] = 0.5f * (f[2 * a] - f[2 * a + 1]);
    }
    const dvec3 gw = fk.gradWorldFromIndex * dvec3(gi);
    return Vec3<float>(gw);
}

// The scalar bisection (integrateIso's refine), up to four steps per packed batch: the next L
// steps can only probe the 2^L - 1 midpoints of the bracket's L-level tree, which are computed
// from the bracket in the same operations, so the steps, decisions and result are the loop's.
template <typename Side>
double bisectPacked(const ChunkRay& cr, double lo, double hi, bool sideLo, double tolT,
                    const Side& sideAt) {
    int i = 0;
    while (i < 80 && hi - lo > tolT) {
        // About log2(r) steps remain; fewer levels than that only costs another batch.
        const double r = (hi - lo) / tolT;
        const int levels = r > 8.0 ? 4 : (r > 4.0 ? 3 : (r > 2.0 ? 2 : 1));
        const int nodes = (1 << levels) - 1;
        double nodeLo[15], nodeHi[15], nodeMid[16];
        float f[16];
        nodeLo[0] = lo;
        nodeHi[0] = hi;
        for (int n = 0; n < nodes; ++n) {
            nodeMid[n] = 0.5 * (nodeLo[n] + nodeHi[n]);
            if (2 * n + 2 < nodes) {
                nodeLo[2 * n + 1] = nodeLo[n];
                nodeHi[2 * n + 1] = nodeMid[n];
                nodeLo[2 * n + 2] = nodeMid[n];
                nodeHi[2 * n + 2] = nodeHi[n];
            }
        }
        sampleAlong(cr, nodeMid, nodes, f);
        int n = 0;
        for (int level = 0; level < levels && i < 80 && hi - lo > tolT; ++level, ++i) {
            const double m = nodeMid[n];
            if (sideAt(m, f[n]) == sideLo) {
                lo = m;
                n = 2 * n + 2;
            } else {
                hi = m;
                n = 2 * n + 1;
            }
        }
    }
    return 0.5 * (lo + hi);
}

// walkRuns with iso's classes (isoBrickClass) as the skip rule, one run per stretch of bricks of
// one class: the brick of a run's first sample, then an incremental DDA over the brick planes to
// the first brick of another class. A position, exit time and run end per brick cost more than
// the few samples a ray takes in most of the bricks it crosses (~40 per ray on the liver). With a
// table of distances to the nearest sampled brick for this v (skipDistance, else null), a skipped
// brick at distance d >= 2 starts a jump over its cube of radius d - 1 (one class, as in
// walkVisibleCells) and a DDA run stops at such a brick. The runs partition the cells in order and
// a skipped run's cells lie in bricks of its class, so sides, brackets and hits are walkRuns'.
//   visitRun(const SegmentCells&, std::int64_t k0, std::int64_t k1) -> bool, as in walkRuns;
//   skipRun(int cls, std::int64_t k0, std::int64_t k1) -> bool: cells k0..k1 lie in bricks of
//   class cls (1 or 2); false stops the walk.
template <typename T, typename VisitRun, typename SkipRun>
void walkIsoRuns(const RayKernel<T>& ray, double a, double b, const BrickGrid* bricks,
                 const std::uint8_t* skipDistance, T v, FrameCounters& counters,
                 VisitRun&& visitRun, SkipRun&& skipRun) {
    const SegmentCells cells(ray.lattice, a, b);
    if (cells.range.empty()) {
        return;
    }
    if (bricks == nullptr || bricks->empty()) {
        visitRun(cells, cells.range.first, cells.range.last);
        return;
    }
    const BrickGrid& grid = *bricks;
    const BrickWalk<T> walk(grid, ray);
    int step[3];
    for (int i = 0; i < 3; ++i) {
        step[i] = ray.invDIdx[i] > 0.0 ? 1 : (ray.invDIdx[i] < 0.0 ? -1 : 0);
    }
    for (std::int64_t k = cells.range.first; k <= cells.range.last;) {
        const ivec3 b0 = walk.brickAt(ray.at(cells.cell(k).mid));
        const int id0 = grid.brickId(b0.x, b0.y, b0.z);
        const int cls = isoBrickClass(grid.brick(id0), v);
        const int dist0 = skipDistance != nullptr ? skipDistance[id0] : 0;
        std::int64_t kEnd = 0;
        std::uint64_t crossed = 1;
        if (dist0 >= 2) {
            kEnd = cells.runEnd(k, walk.exitTime(b0, dist0 - 1));
            // One plus the brick planes between the jump's first and last sample, as the
            // brick-by-brick walk would have counted them.
            const ivec3 db = glm::abs(walk.brickAt(ray.at(cells.cell(kEnd).mid)) - b0);
            crossed += static_cast<std::uint64_t>(db.x + db.y + db.z);
        } else {
            ivec3 bk = b0;
            double tNext[3];
            for (int i = 0; i < 3; ++i) {
                tNext[i] = walk.planeTime(i, bk[i], step[i]);
            }
            double tEnd = kInfinity;
            for (;;) {
                const int i = firstPlaneAxis(tNext);
                const double t = tNext[i];
                if (!(t < cells.b)) {
                    break;
                }
                bk[i] += step[i];
                const int id = grid.brickId(bk.x, bk.y, bk.z);
                bool ends = false;
                if (skipDistance != nullptr) {
                    const int d = skipDistance[id];
                    ends = cls == 0 ? d != 0 : (d == 0 || d >= 2);
                } else {
                    ends = isoBrickClass(grid.brick(id), v) != cls;
                }
                if (ends) {
                    tEnd = t;
                    break;
                }
                ++crossed;
                tNext[i] = walk.planeTime(i, bk[i], step[i]);
            }
            kEnd = cells.runEnd(k, tEnd);
        }
        counters.bricksVisited += crossed;
        if (cls != 0) {
            counters.bricksSkipped += crossed;
            counters.cellsSkipped += static_cast<std::uint64_t>(kEnd - k + 1);
            if (!skipRun(cls, k, kEnd)) {
                return;
            }
        } else if (!visitRun(cells, k, kEnd)) {
            return;
        }
        k = kEnd + 1;
    }
}

}  // namespace

template <typename T, typename V>
void integrateIso(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                  const IsoSettings& iso, AccumulatorT<T>& acc, FrameCounters& counters,
                  RayRecord& record) {
    const T opacity = std::fmin(
        std::fmax(static_cast<T>(iso.opacity) * static_cast<T>(seg.opacityFactor), T(0)), T(1));
    if (!(opacity > T(0))) {
        return;
    }
    const T v = static_cast<T>(iso.valueHu);
    const IsoSide<T, V> sideAt(fk, ray, v);
    auto above = [&](double t) { return sideAt(t, fk.field(ray.at(t))); };
    const double tolT = fk.isoTolIndex / std::fmax(ray.dIdxLength, 1e-30);
    const Vec3<T> colour(iso.colour);
    bool done = false;

    constexpr bool kPacked = std::is_same_v<T, float> && std::is_same_v<V, std::int16_t>;
    ChunkRay cr;
    float bandLo = 0.0f;
    if constexpr (kPacked) {
        cr = chunkRay(fk.field, ray, nullptr);
        // Only lanes at or above bandLo may be above v or within the band: the margin (4 band +
        // 2^-20 |v|, then one float step down) exceeds the rounding of bandLo and of f - v, so
        // below it f < v and |f - v| > band. Most chunks of a ray lie wholly below it and need no
        // look at their lanes.
        const double loD = std::fmax(static_cast<double>(v) - 4.0 * sideAt.band -
                                         std::fabs(static_cast<double>(v)) * 0x1p-20,
                                     -static_cast<double>(std::numeric_limits<float>::max()));
        bandLo = std::nextafter(static_cast<float>(loD), -std::numeric_limits<float>::infinity());
    }

    auto addHit = [&](double t) {
        const Vec3<T> p = ray.at(t);
        Vec3<T> g;
        if constexpr (kPacked) {
            g = fk.features != nullptr && fk.features->hasGradient()
                    ? gradientWorld(fk, p)
                    : centralGradientPacked(fk, cr, p);
        } else {
            g = gradientWorld(fk, p);
        }
        const Vec3<T> c =
            shadeHeadlight(colour, headlightCosine(g, ray.dirWorld, fk.gradEps), fk.light);
        acc.addPremultiplied(premultiply(c, opacity));
        if (record.firstHitT == kInfinity) {
            record.firstHitT = t;
        }
        done = acc.terminated(fk.terminationEps);
    };
    // Bisection on the sign only: the result depends on the bracket and f, never on sample values.
    auto refine = [&](double lo, double hi, bool sideLo) {
        ++counters.isoRefinements;
        if constexpr (kPacked) {
            return bisectPacked(cr, lo, hi, sideLo, tolT, sideAt);
        }
        for (int i = 0; i < 80 && hi - lo > tolT; ++i) {
            const double m = 0.5 * (lo + hi);
            if (above(m) == sideLo) {
                lo = m;
            } else {
                hi = m;
            }
        }
        return 0.5 * (lo + hi);
    };

    double prevT = seg.t0;
    bool prevSide = above(prevT);
    if (prevSide) {
        addHit(seg.t0);
        if (done) {
            return;
        }
    }
    auto cell = [&](const LatticeCell& c, const Vec3<T>& p) {
        if (done) {
            return false;
        }
        const bool side = sideAt(c.mid, fk.field(p));
        if (side != prevSide) {
            addHit(refine(prevT, c.mid, prevSide));
        }
        prevT = c.mid;
        prevSide = side;
        return !done;
    };
    // Interior cells 16 at a time: the chunk's candidates (f >= v) are the sides, and only the
    // cells where the side changes need work (the same refinements as cell by cell).
    auto visitRun = [&](const SegmentCells& cells, std::int64_t k0, std::int64_t k1) {
        if constexpr (std::is_same_v<T, float> && std::is_same_v<V, std::int16_t>) {
            const std::int64_t i0 = std::max(k0, cells.range.first + 1);
            const std::int64_t i1 = std::min(k1, cells.range.last - 1);
            if (i1 >= i0 && !done) {
                if (!visitCells(ray, cells, k0, i0 - 1, counters, cell)) {
                    return false;
                }
                ChunkSamples s;
                for (std::int64_t k = i0; k <= i1; k += kChunkCells) {
                    const int n = static_cast<int>(std::min<std::int64_t>(kChunkCells, i1 - k + 1));
                    sampleChunk(cr, k, n, bandLo, std::numeric_limits<float>::infinity(), nullptr,
                                s);
                    std::uint32_t sides = 0;
                    for (std::uint32_t m = s.candidates; m != 0; m &= m - 1) {
                        const int i = std::countr_zero(m);
                        const float f = s.value[i];
                        // Within the band of v: the double path's decision (IsoSide).
                        const bool side = std::fabs(f - v) <= sideAt.band
                                              ? sideAt(cells.cell(k + i).mid, f)
                                              : f >= v;
                        sides |= (side ? 1u : 0u) << i;
                    }
                    const std::uint32_t before = (sides << 1) | (prevSide ? 1u : 0u);
                    const std::uint32_t lanes = n >= 32 ? ~0u : (1u << n) - 1u;
                    for (std::uint32_t m = (sides ^ before) & lanes; m != 0; m &= m - 1) {
                        const int i = std::countr_zero(m);
                        const double lo = i == 0 ? prevT : cells.cell(k + i - 1).mid;
                        addHit(refine(lo, cells.cell(k + i).mid, ((before >> i) & 1u) != 0));
                        if (done) {
                            counters.cellsSampled += static_cast<std::uint64_t>(i + 1);
                            counters.cellsTerminated +=
                                static_cast<std::uint64_t>(cells.range.last - (k + i));
                            return false;
                        }
                    }
                    prevSide = ((sides >> (n - 1)) & 1u) != 0;
                    prevT = cells.cell(k + n - 1).mid;
                    counters.cellsSampled += static_cast<std::uint64_t>(n);
                }
                return visitCells(ray, cells, i1 + 1, k1, counters, cell);
            }
        }
        return visitCells(ray, cells, k0, k1, counters, cell);
    };
    // The frame's context table is iso's for the context value (buildVisibility), so also for a
    // focal iso at the same value; any other value walks without it.
    const bool ownTable = fk.ctx.mode == ContextMode::Iso && fk.ctx.iso.valueHu == iso.valueHu;
    walkIsoRuns(ray, seg.t0, seg.t1, fk.bricks, ownTable ? fk.contextSkip : nullptr, v, counters,
                visitRun, [&](int cls, std::int64_t k0, std::int64_t k1) {
                    const bool side = cls == 2;
                    if (side != prevSide) {
                        addHit(refine(prevT, ray.lattice.cell(k0, seg.t0, seg.t1).mid, prevSide));
                    }
                    prevT = ray.lattice.cell(k1, seg.t0, seg.t1).mid;
                    prevSide = side;
                    return !done;
                });
}

#define FOCAL_INST_ISO(T, V)                                                               \
    template void integrateIso<T, V>(const FrameKernel<T, V>&, const RayKernel<T>&,        \
                                     const Segment&, const IsoSettings&, AccumulatorT<T>&, \
                                     FrameCounters&, RayRecord&);
FOCAL_KERNEL_INSTANTIATE(FOCAL_INST_ISO)

}  // namespace focal::kernel
