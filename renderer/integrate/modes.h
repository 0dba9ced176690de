// The integrators of every context and focal mode behind one switch each (METHOD §5, §6), and the
// debug views. Called once per segment (never per sample); each mode lives in its own file.
// Instantiated for T in {float, double} x V in {int16_t, float} (see FOCAL_KERNEL_INSTANTIATE).
#pragma once

#include <algorithm>
#include <cstdint>

#include "renderer/cache/context_cache.h"
#include "renderer/integrate/segment_context.h"

namespace focal::kernel {

// Per-ray outputs beyond the colour, for the depth debug view and tests.
struct RayRecord {
    double firstHitT = kInfinity;  // t where the accumulated alpha first reached 0.5 (or iso hit)
    // No hit wanted (the image keeps no depth): -inf is never replaced, and a cached context block
    // is never re-integrated to find one.
    static RayRecord unwanted() {
        RayRecord r;
        r.firstHitT = -kInfinity;
        return r;
    }
};

// Context segment (Front or Back) by ctx.mode: the only switch on ContextMode. blocks: the
// pixel's ContextBlockCache view (values null: none); `boundary` and `dvr` composite in blocks.
template <typename T, typename V>
void integrateContext(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                      AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                      const PixelBlocks& blocks);

// Focal segment by foc.mode: the only switch on FocalMode. blocks: as for the context; `dvr`
// composites in blocks too (the cache keeps those wholly inside the focal interval).
template <typename T, typename V>
void integrateFocal(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                    AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                    const PixelBlocks& blocks);

// A debug view of the ray's segments (DebugView != None): an opaque grey or false-colour value.
template <typename T, typename V>
RgbaT<T> debugPixel(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const SegmentList& segs,
                    DebugView view, FrameCounters& counters);

// ---- the mode integrators (modes/<mode>.cpp) ----
// Emission-absorption over the cells (METHOD §4) with a region's classifier; skipDistance:
// per-brick table for skipping (null: no skipping). Used by context `dvr` and focal `dvr`.
// blocks: the pixel's view (composite_loop.h).
template <typename T, typename V>
void integrateDvr(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                  const Classifier<T>& cls, const std::uint8_t* skipDistance, bool shading,
                  AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                  const PixelBlocks& blocks);
// Context `boundary`: Eq. 1 on mask voxels with the silhouette term (METHOD §5).
template <typename T, typename V>
void integrateBoundary(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                       AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                       const PixelBlocks& blocks);
// Context `dmip`: one depth-cued MIP layer of the contour volume (METHOD §5).
template <typename T, typename V>
void integrateDmip(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                   AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                   const PixelBlocks& blocks);
// `iso` (context and focal): refined, shaded crossings of iso.valueHu (METHOD §5).
template <typename T, typename V>
void integrateIso(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                  const IsoSettings& iso, AccumulatorT<T>& acc, FrameCounters& counters,
                  RayRecord& record);
// Focal `mip`: the maximum of f over the segment through the focal TF.
template <typename T, typename V>
void integrateMip(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                  AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record);

// Whether block j's cells, clipped to the ray's box interval [rayA, rayB), lie wholly inside the
// segment: then its value is one that no focal shape changes (ContextBlockCache).
inline bool blockInsideSegment(const RayLattice& lattice, std::int64_t j, const PixelBlocks& px,
                               const Segment& seg) {
    const double lo = std::max(lattice.tau(j * kContextBlockCells), px.rayA);
    const double hi = std::min(lattice.tau((j + 1) * kContextBlockCells), px.rayB);
    return seg.t0 <= lo && hi <= seg.t1;
}

// Records the first t where the accumulated alpha reaches 0.5.
template <typename T>
inline void noteHit(const AccumulatorT<T>& acc, double t, RayRecord& record) {
    if (record.firstHitT == kInfinity && acc.transmittance <= T(0.5)) {
        record.firstHitT = t;
    }
}

}  // namespace focal::kernel

// Explicit instantiation of a kernel function template for the four (T, V) combinations.
#define FOCAL_KERNEL_INSTANTIATE(MACRO) \
    MACRO(float, std::int16_t)          \
    MACRO(float, float)                 \
    MACRO(double, std::int16_t)         \
    MACRO(double, float)
