// SegmentUnits: the units one segment composites in, whole blocks of kContextBlockCells cells and
// pieces of kCutPieceCells cells of the end blocks that f_in or f_out cuts (METHOD §6, §7). Which
// blocks are cut depends on the segment and the ray's box alone, never on the cache.
#pragma once

#include <algorithm>
#include <cstdint>

#include "renderer/integrate/modes.h"

namespace focal::kernel {

// A unit is named by its first cell: block j's is 64 j, piece p's 8 p (a block's and its first
// piece's coincide, but a block is either cut or not). Units tile the lattice in cell order: from
// unitOf(k), nextUnit() steps through every later cell's unit.
class SegmentUnits {
public:
    // range: the segment's cells on the lattice (not empty). px: the ray's context domain
    // [rayA, rayB), which clips a block before the "inside the segment" test.
    SegmentUnits(const RayLattice& lattice, const PixelBlocks& px, const Segment& seg,
                 const CellRange& range)
        : m_lattice(lattice),
          m_px(px),
          m_seg(seg),
          m_first(contextBlockOf(range.first)),
          m_last(contextBlockOf(range.last)),
          // Only the end blocks can be cut: decided once (asked per block it was a tenth of a
          // focal move, merges included).
          m_firstUncut(blockInsideSegment(lattice, m_first, px, seg)),
          m_lastUncut(blockInsideSegment(lattice, m_last, px, seg)) {}

    std::int64_t firstBlock() const { return m_first; }
    std::int64_t lastBlock() const { return m_last; }

    // An end block that the segment's end cuts: composited in pieces.
    bool cut(std::int64_t j) const {
        return (j == m_first && !m_firstUncut) || (j == m_last && !m_lastUncut);
    }
    // Block j's cells, clipped to the ray's context domain, lie wholly inside the segment. Those
    // between the end blocks do (tau(first + 1) > t0, tau(last) < t1): only the ends need a test.
    bool uncut(std::int64_t j) const {
        if (j > m_first && j < m_last) {
            return true;
        }
        return j == m_first
                   ? m_firstUncut
                   : (j == m_last ? m_lastUncut : blockInsideSegment(m_lattice, j, m_px, m_seg));
    }
    bool isPiece(std::int64_t u) const { return cut(contextBlockOf(u)); }
    std::int64_t unitOf(std::int64_t k) const {
        const std::int64_t j = contextBlockOf(k);
        return cut(j) ? (k >> kCutPieceShift) << kCutPieceShift : j << kContextBlockShift;
    }
    std::int64_t nextUnit(std::int64_t u) const {
        return u + (isPiece(u) ? kCutPieceCells : kContextBlockCells);
    }

    // Bit i: piece i of block j has its cells (clipped to the ray's context domain) wholly inside
    // the segment; those are the pieces whose values no focal move changes.
    unsigned piecesInside(std::int64_t j) const {
        unsigned inside = 0;
        for (int i = 0; i < kCutPiecesPerBlock; ++i) {
            const std::int64_t p = j * kCutPiecesPerBlock + i;
            const double lo = std::max(m_lattice.tau(p * kCutPieceCells), m_px.rayA);
            const double hi = std::min(m_lattice.tau((p + 1) * kCutPieceCells), m_px.rayB);
            if (m_seg.t0 <= lo && hi <= m_seg.t1) {
                inside |= 1u << static_cast<unsigned>(i);
            }
        }
        return inside;
    }

private:
    const RayLattice& m_lattice;
    const PixelBlocks& m_px;
    const Segment& m_seg;
    std::int64_t m_first;  // the segment's end blocks
    std::int64_t m_last;
    bool m_firstUncut;
    bool m_lastUncut;
};

}  // namespace focal::kernel
