// ContextBlockRun: one segment's walk over its units (METHOD §6, §7): known ones merged from the
// pixel's ContextBlockCache, each run of the others integrated by one walk of its cells, and the
// open unit, composited from (0, 1), merged into the ray and stored when the next one opens.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "renderer/integrate/block_merge.h"
#include "renderer/integrate/segment_units.h"
#include "renderer/integrate/unit_store.h"

namespace focal::kernel {

template <typename T>
class ContextBlockRun {
public:
    // range: the segment's cells (not empty). acc: the ray's accumulator, which merges and closed
    // units add to; record: read for the merge limits (the walk notes hits in it).
    ContextBlockRun(const PixelBlocks& px, const RayLattice& lattice, const Segment& seg,
                    const CellRange& range, AccumulatorT<T>& acc, T terminationEps,
                    FrameCounters& counters, const RayRecord& record)
        : m_range(range),
          m_units(lattice, px, seg, range),
          // Values are kept on the float path only, and never of a ghosted front: it composites
          // other values than the same units behind the shape.
          m_slots(px, m_units, seg.role == SegmentRole::Focal,
                  std::is_same_v<T, float> && px.values != nullptr && seg.opacityFactor == 1.0f),
          m_store(m_slots, m_units),
          m_acc(acc),
          m_eps(terminationEps),
          m_counters(counters),
          m_record(record) {}
    ContextBlockRun(const ContextBlockRun&) = delete;
    ContextBlockRun& operator=(const ContextBlockRun&) = delete;

    // The open unit's composite: the walk adds cell k to it after open(k).
    AccumulatorT<T>& block() { return m_block; }

    // Before cell k is composited: closes the open unit when k lies in a new one and opens k's;
    // returns the end (exclusive) of k's unit. Closing never stops the ray: it stops only where a
    // cell makes its T <= eps, as without units (with eps >= 1 an empty unit would end it).
    std::int64_t open(std::int64_t k) {
        if (k < m_openEnd && k >= m_open) {
            return m_openEnd;  // most cells: the open unit's
        }
        if (m_open != kNone) {
            close(true);
        }
        m_open = m_units.unitOf(k);
        m_openEnd = m_units.nextUnit(m_open);
        return m_openEnd;
    }

    // The segment's units in order: known ones merged, each run of the others integrated by one
    // walk(kFrom, kTo) -> bool (false: terminated) that composites through open(). One walk per
    // run, across blocks and pieces alike: a walk split at each cut block cost a context-off
    // frame 18 % (measured).
    template <typename Walk>
    void integrate(Walk&& walk) {
        const std::int64_t end = m_range.last + 1;
        for (std::int64_t u = m_units.unitOf(m_range.first); u < end;) {
            if (const std::int64_t merged = mergeKnown(u); merged != u) {
                u = merged;
                m_store.skipTo(u);
                continue;
            }
            const std::int64_t uEnd = unknownRunEnd(u, end);
            m_store.skipTo(u);
            const bool go = walk(std::max(m_range.first, u), std::min(m_range.last, uEnd - 1));
            if (m_open != kNone) {
                // The last unit walked: complete, or cut short where the ray terminated.
                close(go);
            }
            if (!go) {
                return;
            }
            m_store.identityBefore(uEnd);
            u = uEnd;
        }
    }

private:
    static constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::min();

    std::uint64_t& blocksCached() {
        return m_slots.focal() ? m_counters.focalBlocksCached : m_counters.contextBlocksCached;
    }
    // Merges the known units from u on while they may be merged; returns the unit after them
    // (u: none was).
    std::int64_t mergeKnown(std::int64_t u) {
        const MergeLimits<T> limits{m_eps, m_record.firstHitT == kInfinity};
        if (const SlotSpan middle = m_slots.middleBlocksFrom(u); middle.count > 0) {
            const std::int64_t n =
                mergeMiddleBlocks(m_acc, middle.values, middle.count, m_slots.focal(), limits);
            if (n > 0) {
                blocksCached() += static_cast<std::uint64_t>(n);
                return u + n * kContextBlockCells;
            }
        }
        if (const ContextBlockValue* v = m_slots.known(u);
            v != nullptr && mergeUnit(m_acc, *v, limits)) {
            ++(m_units.isPiece(u) ? m_counters.cutPiecesCached : blocksCached());
            return m_units.nextUnit(u);
        }
        return u;
    }
    // The end (exclusive, a unit boundary) of the run of units from u that are not known.
    std::int64_t unknownRunEnd(std::int64_t u, std::int64_t end) const {
        if (!m_slots.mayKnow()) {
            // Nothing is known: the run is the rest of the segment.
            return m_units.nextUnit(m_units.unitOf(m_range.last));
        }
        std::int64_t uEnd = m_units.nextUnit(u);
        while (uEnd < end && m_slots.known(uEnd) == nullptr) {
            uEnd = m_units.nextUnit(uEnd);
        }
        return uEnd;
    }
    // Merges the open unit into the ray and stores it (complete: composited to its end).
    void close(bool complete) {
        m_acc.addBlock(m_block.colour, m_block.transmittance);
        m_store.closed(m_open, m_openEnd, m_block, complete);
        m_block = AccumulatorT<T>{};
        m_open = kNone;
        m_openEnd = kNone;
    }

    const CellRange m_range;
    const SegmentUnits m_units;
    const UnitSlots m_slots;
    UnitStore<T> m_store;
    AccumulatorT<T>& m_acc;
    AccumulatorT<T> m_block;
    T m_eps;
    FrameCounters& m_counters;
    const RayRecord& m_record;
    std::int64_t m_open = kNone;     // the open unit (its first cell) ...
    std::int64_t m_openEnd = kNone;  // ... and the next unit's
};

}  // namespace focal::kernel
