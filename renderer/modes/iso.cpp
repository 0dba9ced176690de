// `iso` for the context and the focal region (METHOD §5): sign changes of f - v between
// consecutive samples (the segment entry is sample -1), refined by bisection to 1e-4 voxel along
// the ray, shaded by the headlight; opacity < 1 lets later crossings show through.
// Choices: "above" is f >= v; an entry already above v is a hit at the entry (a cap on cut faces,
// focal borders and the volume box); bisection needs only signs, so a skipped brick (range
// excluding v, its side known from the range) brackets a crossing exactly as its first sample
// would.
#include <algorithm>
#include <bit>
#include <limits>
#include <type_traits>

#include "renderer/modes/modes.h"
#include "renderer/shading.h"

namespace focal::kernel {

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
    auto above = [&](const Vec3<T>& p) { return fk.field(p) >= v; };
    const double tolT = fk.isoTolIndex / std::fmax(ray.dIdxLength, 1e-30);
    const Vec3<T> colour(iso.colour);
    bool done = false;

    auto addHit = [&](double t) {
        const Vec3<T> p = ray.at(t);
        const Vec3<T> g = gradientWorld(fk, p);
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
        for (int i = 0; i < 80 && hi - lo > tolT; ++i) {
            const double m = 0.5 * (lo + hi);
            if (above(ray.at(m)) == sideLo) {
                lo = m;
            } else {
                hi = m;
            }
        }
        return 0.5 * (lo + hi);
    };

    double prevT = seg.t0;
    bool prevSide = above(ray.at(prevT));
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
        const bool side = fk.field(p) >= v;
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
                const ChunkRay cr = chunkRay(fk.field, ray, nullptr);
                ChunkSamples s;
                for (std::int64_t k = i0; k <= i1; k += kChunkCells) {
                    const int n = static_cast<int>(std::min<std::int64_t>(kChunkCells, i1 - k + 1));
                    sampleChunk(cr, k, n, v, std::numeric_limits<float>::infinity(), nullptr, s);
                    const std::uint32_t sides = s.candidates;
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
    walkRuns(ray, seg.t0, seg.t1, fk.bricks, counters, visitRun,
             [&](int id, std::int64_t k0, std::int64_t k1) {
                 if (done) {
                     return true;
                 }
                 const BrickInfo& b = fk.bricks->brick(id);
                 // A NaN sample (a NaN voxel, or 0 * Inf in the lerp next to an Inf voxel) is below
                 // v, so only a brick of finite voxels may be skipped as wholly above.
                 if (!(b.minValue <= b.maxValue) ||
                     !(b.maxValue < v || (b.minValue > v && b.allFinite))) {
                     return false;
                 }
                 const bool side = b.minValue > v;
                 if (side != prevSide) {
                     addHit(refine(prevT, ray.lattice.cell(k0, seg.t0, seg.t1).mid, prevSide));
                 }
                 prevT = ray.lattice.cell(k1, seg.t0, seg.t1).mid;
                 prevSide = side;
                 return true;
             });
}

#define FOCAL_INST_ISO(T, V)                                                               \
    template void integrateIso<T, V>(const FrameKernel<T, V>&, const RayKernel<T>&,        \
                                     const Segment&, const IsoSettings&, AccumulatorT<T>&, \
                                     FrameCounters&, RayRecord&);
FOCAL_KERNEL_INSTANTIATE(FOCAL_INST_ISO)

}  // namespace focal::kernel
