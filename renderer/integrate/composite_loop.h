// The emission-absorption cell loop shared by `dvr` and `boundary` (METHOD §3, §4, §6): a segment's
// cells composited in units (ContextBlockRun) through a CellCompositor, run by run (RunVisitor).
// A policy supplies m and S; known units merge from the pixel's ContextBlockCache, bit for bit.
#pragma once

#include "renderer/integrate/block_run.h"
#include "renderer/integrate/cell_compositor.h"
#include "renderer/integrate/run_visitor.h"

namespace focal::kernel {

// Policy: as CellCompositor's.
// blocks: the pixel's view of the ContextBlockCache (values null: none). Context and focal
// segments alike composite in its units: each block of kContextBlockCells cells (each piece of
// kCutPieceCells of an end block the segment cuts) composites from (0, 1) and merges into acc; the
// ray's T at a cell is T_acc * T_unit, which early termination and the first hit test. With
// blocks.values, known units wholly inside the segment are merged from the cache when T_acc *
// T_unit crosses neither threshold in them (T_unit only falls along a unit, so its final value
// tells), else integrated: bit for bit what integrating them all gives. The units integrated whole
// are stored (a terminated one depends on T_acc and is not).
template <typename T, typename V, typename Policy>
inline void compositeCells(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                           const Classifier<T>& cls, const std::uint8_t* skipDistance, bool shading,
                           const Policy& policy, AccumulatorT<T>& acc, FrameCounters& counters,
                           RayRecord& record, const PixelBlocks& blocks) {
    const T factor = static_cast<T>(seg.opacityFactor);
    if (!(factor > T(0))) {
        return;
    }
    const SegmentCells cells(ray.lattice, seg.t0, seg.t1);
    if (cells.range.empty()) {
        return;
    }
    ContextBlockRun<T> run(blocks, ray.lattice, seg, cells.range, acc, fk.terminationEps, counters,
                           record);
    const CellCompositor<T, V, Policy> cell{fk,     ray,    cls,
                                            policy, acc,    run.block(),
                                            record, factor, 1.0 / static_cast<double>(cls.hRefMm),
                                            shading};
    const ChunkSetup chunk(cell);
    RunVisitor<T, V, Policy> visitRun(cell, run, chunk, counters);
    run.integrate([&](std::int64_t kFrom, std::int64_t kTo) {
        return walkVisibleCells(ray, cells, kFrom, kTo, fk.bricks, skipDistance, counters,
                                visitRun);
    });
}

}  // namespace focal::kernel
