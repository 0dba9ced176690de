// SegmentUnits (METHOD §6, §7): which end blocks a segment's ends cut, the units its cells split
// into, and the pieces of a cut block wholly inside it, on a hand-made lattice (h = 0.5 mm, no
// jitter: cell k is [k/2, k/2 + 1/2) mm, block j [32 j, 32 j + 32), piece p [4 p, 4 p + 4)).
#include "renderer/integrate/segment_units.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace focal::kernel {
namespace {

const RayLattice kLattice(0.5, 0.0);

PixelBlocks contextDomain(double rayA, double rayB) {
    PixelBlocks px;
    px.rayA = rayA;
    px.rayB = rayB;
    return px;
}

// The units from the segment's first cell's to its last cell's, in order.
std::vector<std::int64_t> unitsOf(const SegmentUnits& units, const CellRange& range) {
    std::vector<std::int64_t> out;
    for (std::int64_t u = units.unitOf(range.first); u <= range.last; u = units.nextUnit(u)) {
        out.push_back(u);
    }
    return out;
}

TEST(SegmentUnits, EndsCutOnlyTheBlocksTheyFallIn) {
    const PixelBlocks px = contextDomain(0.0, 1000.0);
    const Segment seg{SegmentRole::Focal, 40.0, 100.0};
    const CellRange range = kLattice.cells(seg.t0, seg.t1);
    ASSERT_EQ(range.first, 80);
    ASSERT_EQ(range.last, 199);
    const SegmentUnits units(kLattice, px, seg, range);
    EXPECT_EQ(units.firstBlock(), 1);
    EXPECT_EQ(units.lastBlock(), 3);
    EXPECT_TRUE(units.cut(1));   // [32, 64) starts before f_in = 40
    EXPECT_FALSE(units.cut(2));  // [64, 96) lies inside
    EXPECT_TRUE(units.cut(3));   // [96, 128) ends after f_out = 100
    EXPECT_FALSE(units.cut(0));  // not the segment's: never cut
    EXPECT_TRUE(units.uncut(2));
    EXPECT_FALSE(units.uncut(1));
    EXPECT_FALSE(units.uncut(3));
    // Block 1's pieces [40, 44) ... [60, 64) are inside (2 ... 7), block 3's [96, 100) (0).
    EXPECT_EQ(units.piecesInside(1), 0xFCu);
    EXPECT_EQ(units.piecesInside(3), 0x01u);
    EXPECT_EQ(units.piecesInside(2), 0xFFu);
}

TEST(SegmentUnits, CutEndBlocksSplitIntoPiecesAndTheMiddleStaysWhole) {
    const PixelBlocks px = contextDomain(0.0, 1000.0);
    const Segment seg{SegmentRole::Back, 40.0, 100.0};
    const CellRange range = kLattice.cells(seg.t0, seg.t1);
    const SegmentUnits units(kLattice, px, seg, range);
    // Pieces 10 ... 15 of block 1, block 2 whole, piece 24 of block 3 (cells 192 ... 199).
    const std::vector<std::int64_t> expected = {80, 88, 96, 104, 112, 120, 128, 192};
    EXPECT_EQ(unitsOf(units, range), expected);
    EXPECT_TRUE(units.isPiece(80));
    EXPECT_FALSE(units.isPiece(128));
    EXPECT_EQ(units.nextUnit(128), 192);
    EXPECT_EQ(units.nextUnit(192), 200);
    EXPECT_EQ(units.unitOf(85), 80);
    EXPECT_EQ(units.unitOf(150), 128);
    EXPECT_EQ(units.unitOf(199), 192);
}

TEST(SegmentUnits, ABlockTheBoxClipsIsNotCutWhereTheSegmentStartsAtTheBox) {
    // The box starts at 40 mm inside block 1: clipped to [40, 64) the block is inside a segment
    // that starts at the box, so the context keeps it whole; a focal entry at 40 mm cuts it.
    const Segment seg{SegmentRole::Back, 40.0, 200.0};
    const CellRange range = kLattice.cells(seg.t0, seg.t1);
    const PixelBlocks box = contextDomain(40.0, 1000.0);
    const SegmentUnits clipped(kLattice, box, seg, range);
    EXPECT_FALSE(clipped.cut(1));
    EXPECT_EQ(clipped.unitOf(range.first), 64);
    const PixelBlocks wide = contextDomain(0.0, 1000.0);
    const SegmentUnits cut(kLattice, wide, seg, range);
    EXPECT_TRUE(cut.cut(1));
    EXPECT_EQ(cut.unitOf(range.first), 80);
}

TEST(SegmentUnits, ASegmentInsideOneBlockCutsItOnce) {
    const PixelBlocks px = contextDomain(0.0, 1000.0);
    const Segment seg{SegmentRole::Focal, 33.0, 50.0};
    const CellRange range = kLattice.cells(seg.t0, seg.t1);
    ASSERT_EQ(range.first, 66);
    ASSERT_EQ(range.last, 99);
    const SegmentUnits units(kLattice, px, seg, range);
    EXPECT_EQ(units.firstBlock(), 1);
    EXPECT_EQ(units.lastBlock(), 1);
    EXPECT_TRUE(units.cut(1));
    const std::vector<std::int64_t> expected = {64, 72, 80, 88, 96};
    EXPECT_EQ(unitsOf(units, range), expected);
    // [36, 40), [40, 44) and [44, 48) are inside [33, 50); [32, 36) and [48, 52) are cut.
    EXPECT_EQ(units.piecesInside(1), 0x0Eu);
}

TEST(SegmentUnits, UnitsCoverEveryCellOnceForRandomSegments) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int trial = 0; trial < 500; ++trial) {
        const RayLattice lattice(0.05 + u01(rng), u01(rng));
        const double t0 = 400.0 * u01(rng);
        const double t1 = t0 + 300.0 * u01(rng) + 1e-3;
        const PixelBlocks px = contextDomain(u01(rng) < 0.5 ? t0 : 0.0, 1000.0);
        const Segment seg{SegmentRole::Back, t0, t1};
        const CellRange range = lattice.cells(t0, t1);
        if (range.empty()) {
            continue;
        }
        const SegmentUnits units(lattice, px, seg, range);
        std::int64_t u = units.unitOf(range.first);
        for (std::int64_t k = range.first; k <= range.last; ++k) {
            if (k == units.nextUnit(u)) {
                u = units.nextUnit(u);
            }
            ASSERT_EQ(units.unitOf(k), u) << "trial " << trial << " cell " << k;
            const std::int64_t j = contextBlockOf(k);
            ASSERT_EQ(contextBlockOf(units.nextUnit(u) - 1), j);  // a unit never spans blocks
            ASSERT_EQ(units.isPiece(u), units.cut(j));
            ASSERT_TRUE(!units.cut(j) || j == units.firstBlock() || j == units.lastBlock());
        }
    }
}

}  // namespace
}  // namespace focal::kernel
