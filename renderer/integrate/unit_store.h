// UnitSlots and UnitStore: where one segment's units keep their values in the pixel's view of the
// ContextBlockCache, which are known, and the stores of the units it integrated (METHOD §6, §7).
// A unit is stored only when integrated whole from (0, 1); one the ray terminated in is not.
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "renderer/integrate/segment_units.h"

namespace focal::kernel {

// A stretch of consecutive block slots (count 0: none).
struct SlotSpan {
    const ContextBlockValue* values = nullptr;
    std::int64_t count = 0;
};

// The slots of one segment's units, in its region's half of the cache (context or focal): a block
// inside the segment has its slot in the pixel's block values, a piece of a cut end block in the
// pixel's CutBlockPieces when the piece lies wholly inside the segment. Other units have none.
class UnitSlots {
public:
    // cacheable: false where nothing may be kept (no cache, a ghosted front, the double path).
    UnitSlots(const PixelBlocks& px, const SegmentUnits& units, bool focal, bool cacheable)
        : m_px(px),
          m_units(units),
          m_values(cacheable ? (focal ? px.focalValues : px.values) : nullptr),
          m_focal(focal),
          m_cacheable(cacheable) {
        if (cacheable && px.cut != nullptr) {
            m_firstPieces = pieceGroup(units.firstBlock());
            m_lastPieces = pieceGroup(units.lastBlock());
        }
    }

    bool cacheable() const { return m_cacheable; }
    bool focal() const { return m_focal; }
    // Some unit may be known: the view keeps values and was filled by an earlier frame.
    bool mayKnow() const { return m_cacheable && m_px.read; }

    // Unit u's slot, or null.
    ContextBlockValue* slot(std::int64_t u) const {
        const std::int64_t j = contextBlockOf(u);
        return m_units.cut(j) ? pieceSlot(j, u) : blockSlot(j);
    }
    // Unit u's value when the cache may be read and holds one of this region; null otherwise.
    const ContextBlockValue* known(std::int64_t u) const {
        if (!m_px.read) {
            return nullptr;
        }
        const ContextBlockValue* v = slot(u);
        return v != nullptr && v->known() && v->focal() == m_focal ? v : nullptr;
    }
    // The slots from unit u's block up to the last end block (exclusive) when u's block lies
    // strictly between the end blocks (never cut, so their slots are direct) and may be read.
    SlotSpan middleBlocksFrom(std::int64_t u) const {
        if (m_values == nullptr || !m_px.read) {
            return {};
        }
        const std::int64_t j0 = contextBlockOf(u);
        const std::int64_t i0 = j0 - m_px.firstBlock;
        if (j0 <= m_units.firstBlock() || j0 >= m_units.lastBlock() || i0 < 0) {
            return {};
        }
        const std::int64_t iEnd = std::min(m_units.lastBlock() - m_px.firstBlock, m_px.count);
        return iEnd > i0 ? SlotSpan{m_values + i0, iEnd - i0} : SlotSpan{};
    }

private:
    // The region's pieces of block j, with which of them lie inside the segment, when j is cut.
    struct PieceGroup {
        ContextBlockValue* values = nullptr;
        unsigned inside = 0;  // SegmentUnits::piecesInside, decided once per segment
    };
    PieceGroup pieceGroup(std::int64_t j) const {
        ContextBlockValue* values = m_units.cut(j) ? m_px.cut->of(j, m_focal) : nullptr;
        return values != nullptr ? PieceGroup{values, m_units.piecesInside(j)} : PieceGroup{};
    }
    ContextBlockValue* blockSlot(std::int64_t j) const {
        const std::int64_t i = j - m_px.firstBlock;
        return m_values != nullptr && i >= 0 && i < m_px.count && m_units.uncut(j) ? m_values + i
                                                                                   : nullptr;
    }
    // j is an end block (cut): the first one's group when both ends cut the same block.
    ContextBlockValue* pieceSlot(std::int64_t j, std::int64_t u) const {
        const PieceGroup& g = j == m_units.firstBlock() ? m_firstPieces : m_lastPieces;
        if (g.values == nullptr) {
            return nullptr;
        }
        const auto i = static_cast<unsigned>((u >> kCutPieceShift) & (kCutPiecesPerBlock - 1));
        return ((g.inside >> i) & 1u) != 0 ? g.values + i : nullptr;
    }

    const PixelBlocks& m_px;
    const SegmentUnits& m_units;
    ContextBlockValue* m_values;  // the region's block values; null when none may be kept
    PieceGroup m_firstPieces;     // the cut end blocks' pieces, when kept
    PieceGroup m_lastPieces;
    bool m_focal;  // the focal segment's values (tagged apart from the context's)
    bool m_cacheable;
};

// The stores of one segment's walk, in unit order behind a cursor: the first unit not yet stored.
// A walked unit that nothing composited in is stored as (0, 1) when the walk passes it (skipped
// bricks, cells outside the TF's hull); merged units are already in the cache.
template <typename T>
class UnitStore {
public:
    UnitStore(const UnitSlots& slots, const SegmentUnits& units) : m_slots(slots), m_units(units) {}

    // The units before u need no store (merged, or before the walk's first unit).
    void skipTo(std::int64_t u) { m_next = u; }
    // The walked units from the cursor up to uEnd (exclusive) composited nothing.
    void identityBefore(std::int64_t uEnd) {
        if (!m_slots.cacheable()) {
            return;
        }
        for (std::int64_t u = m_next; u < uEnd; u = m_units.nextUnit(u)) {
            put(u, glm::vec<3, T>(0), T(1));
        }
        m_next = std::max(m_next, uEnd);
    }
    // Unit [u, uEnd) closed with `value`; complete: composited to its end (one the ray terminated
    // in depends on the ray's T, so it is not kept).
    void closed(std::int64_t u, std::int64_t uEnd, const AccumulatorT<T>& value, bool complete) {
        if (!m_slots.cacheable()) {
            return;
        }
        identityBefore(u);
        if (complete) {
            put(u, value.colour, value.transmittance);
        }
        m_next = uEnd;
    }

private:
    void put(std::int64_t u, const glm::vec<3, T>& c, T t) {
        if constexpr (std::is_same_v<T, float>) {
            if (ContextBlockValue* v = m_slots.slot(u)) {
                *v = ContextBlockValue::of(c.x, c.y, c.z, t, m_slots.focal());
            }
        }
    }

    const UnitSlots& m_slots;
    const SegmentUnits& m_units;
    std::int64_t m_next = 0;
};

}  // namespace focal::kernel
