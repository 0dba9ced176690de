// FrameStats: what one frame did (METHOD §7): rays cast, cells sampled and skipped, bricks skipped,
// and wall time per stage. Counters are integers, summed per tile, so they do not depend on the
// thread count; times are measured by the caller around whole stages, never per sample.
#pragma once

#include <cstdint>

namespace focal {

// Integer counters of one tile or frame; addition is exact and order-independent.
struct FrameCounters {
    std::uint64_t raysCast = 0;         // pixels whose ray was traced (met the box or focal shape)
    std::uint64_t cellsSampled = 0;     // lattice cells whose sample was classified
    std::uint64_t cellsSkipped = 0;     // lattice cells removed by brick skipping
    std::uint64_t cellsTerminated = 0;  // lattice cells not visited because of early termination
    std::uint64_t bricksVisited = 0;    // brick runs entered by the ray walk (visible or not)
    std::uint64_t bricksSkipped = 0;    // brick runs the active mode cannot see
    std::uint64_t isoRefinements = 0;   // crossings refined by bisection
    std::uint64_t contextBlocksCached = 0;  // context blocks merged from a ContextBlockCache
    std::uint64_t focalBlocksCached = 0;    // focal blocks merged from it
    std::uint64_t cutPiecesCached = 0;      // pieces of cut blocks (context or focal) merged

    FrameCounters& operator+=(const FrameCounters& o) {
        raysCast += o.raysCast;
        cellsSampled += o.cellsSampled;
        cellsSkipped += o.cellsSkipped;
        cellsTerminated += o.cellsTerminated;
        bricksVisited += o.bricksVisited;
        bricksSkipped += o.bricksSkipped;
        isoRefinements += o.isoRefinements;
        contextBlocksCached += o.contextBlocksCached;
        focalBlocksCached += o.focalBlocksCached;
        cutPiecesCached += o.cutPiecesCached;
        return *this;
    }
};

struct FrameStats {
    FrameCounters counters;
    std::uint64_t pixels = 0;         // pixels in the requested region
    std::uint64_t tiles = 0;          // tiles processed
    std::uint64_t bricksVisible = 0;  // bricks of the grid the active mode can see this frame
    std::uint64_t bricksTotal = 0;    // bricks in the grid (0 without skipping)
    double setupMs = 0.0;             // per-frame tables: brick visibility, TF LUT, camera
    double traceMs = 0.0;             // the tile loop
    double frameMs = 0.0;             // render() as a whole (setup + trace + write)
};

}  // namespace focal
