// `iso` for the context and the focal region (METHOD §5): sign changes of f - v between
// consecutive samples (the segment entry is sample -1), refined by bisection to 1e-4 voxel along
// the ray, shaded by the headlight; opacity < 1 lets later crossings show through.
// Choices: "above" is f >= v; an entry already above v is a hit at the entry (a cap on cut faces,
// focal borders and the volume box); bisection needs only signs, so a skipped brick (range
// excluding v, its side known from the range) brackets a crossing exactly as its first sample
// would.
// Precision (issue 7 item 5): f >= v is a discrete decision, so a float value within rounding of v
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

#include "renderer/modes/modes.h"
#include "renderer/shading.h"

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
                const ChunkRay cr = chunkRay(fk.field, ray, nullptr);
                ChunkSamples s;
                for (std::int64_t k = i0; k <= i1; k += kChunkCells) {
                    const int n = static_cast<int>(std::min<std::int64_t>(kChunkCells, i1 - k + 1));
                    sampleChunk(cr, k, n, v, std::numeric_limits<float>::infinity(), nullptr, s);
                    std::uint32_t sides = s.candidates;
                    // Lanes within the band of v: the double path's decision (IsoSide).
                    std::uint32_t banded = 0;
                    for (int i = 0; i < n; ++i) {
                        banded |= (std::fabs(s.value[i] - v) <= sideAt.band ? 1u : 0u) << i;
                    }
                    for (std::uint32_t m = banded; m != 0; m &= m - 1) {
                        const int i = std::countr_zero(m);
                        const std::uint32_t bit = 1u << i;
                        sides =
                            sideAt(cells.cell(k + i).mid, s.value[i]) ? sides | bit : sides & ~bit;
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
