// ContextBlockRun (METHOD §6, §7) with a hand-made cell walk: which cells of a segment are walked
// (one walk per run of units not known), the merges of known units, the stores, and that a frame
// that merges gives the bits of one that integrates every cell. Lattice as in segment_units_test:
// h = 0.5 mm, block j [32 j, 32 j + 32) mm, piece p [4 p, 4 p + 4) mm.
#include "renderer/integrate/block_run.h"

#include <gtest/gtest.h>

#include <array>
#include <utility>
#include <vector>

namespace focal::kernel {
namespace {

const RayLattice kLattice(0.5, 0.0);
constexpr float kEps = 1.0f / 255.0f;

// One pixel's blocks 0 ... 7 of both regions and the pieces of two cut blocks.
struct Pixel {
    std::array<ContextBlockValue, 8> values{};
    std::array<ContextBlockValue, 8> focalValues{};
    CutBlockPieces cut;
    PixelBlocks px;

    Pixel() {
        px.values = values.data();
        px.focalValues = focalValues.data();
        px.count = 8;
        px.rayB = 1000.0;
        px.cut = &cut;
    }
};

// What one segment's integrate() did.
struct Frame {
    AccumulatorT<float> acc;
    RayRecord record;
    FrameCounters counters;
    std::vector<std::pair<std::int64_t, std::int64_t>> walks;
};

// The stand-in for the cell loop: cell k (unless `skip` says it is skipped) composites a colour and
// opacity of k's own into the open unit and tests the ray as CellCompositor does; `stopAt` ends
// the ray there.
struct Cells {
    float alphaScale = 0.0005f;  // the ray's T stays above 1/2
    std::int64_t skipFrom = 1;
    std::int64_t skipTo = 0;
    std::int64_t stopAt = -1;

    static vec3 colourOf(std::int64_t k) {
        return vec3(static_cast<float>(k % 5) * 0.2f, static_cast<float>(k % 3) * 0.4f, 0.7f);
    }
    float alphaOf(std::int64_t k) const { return alphaScale * static_cast<float>(1 + k % 7); }

    bool walk(ContextBlockRun<float>& run, Frame& f, std::int64_t k0, std::int64_t k1) const {
        f.walks.emplace_back(k0, k1);
        for (std::int64_t k = k0; k <= k1; ++k) {
            if (k >= skipFrom && k <= skipTo) {
                continue;
            }
            run.open(k);
            run.block().add(colourOf(k), alphaOf(k));
            const float rayT = f.acc.transmittance * run.block().transmittance;
            if (f.record.firstHitT == kInfinity && rayT <= 0.5f) {
                f.record.firstHitT = static_cast<double>(k);
            }
            if (rayT <= kEps || k == stopAt) {
                return false;
            }
        }
        return true;
    }
};

Frame integrateSegment(Pixel& p, const Segment& seg, bool read, const Cells& cells = Cells{}) {
    p.px.read = read;
    const CellRange range = kLattice.cells(seg.t0, seg.t1);
    const SegmentUnits units(kLattice, p.px, seg, range);
    p.cut.holdFor(units.cut(units.firstBlock()) ? units.firstBlock() : CutBlockPieces::kNoBlock,
                  units.cut(units.lastBlock()) ? units.lastBlock() : CutBlockPieces::kNoBlock);
    Frame f;
    ContextBlockRun<float> run(p.px, kLattice, seg, range, f.acc, kEps, f.counters, f.record);
    run.integrate([&](std::int64_t k0, std::int64_t k1) { return cells.walk(run, f, k0, k1); });
    return f;
}

void expectSameBits(const AccumulatorT<float>& a, const AccumulatorT<float>& b) {
    EXPECT_EQ(a.colour.x, b.colour.x);
    EXPECT_EQ(a.colour.y, b.colour.y);
    EXPECT_EQ(a.colour.z, b.colour.z);
    EXPECT_EQ(a.transmittance, b.transmittance);
}

using Walks = std::vector<std::pair<std::int64_t, std::int64_t>>;
const Segment kBack{SegmentRole::Back, 40.0, 100.0};  // cells 80 ... 199, blocks 1 and 3 cut

TEST(ContextBlockRun, WithoutACacheOneWalkCoversTheSegment) {
    Pixel p;
    p.px.values = nullptr;
    const Frame f = integrateSegment(p, kBack, true);
    EXPECT_EQ(f.walks, (Walks{{80, 199}}));
    EXPECT_EQ(f.counters.contextBlocksCached + f.counters.cutPiecesCached, 0u);
}

TEST(ContextBlockRun, AFreshPixelWalksOnceAndStoresTheUnitsInsideTheSegment) {
    Pixel p;
    const Frame f = integrateSegment(p, kBack, false);
    EXPECT_EQ(f.walks, (Walks{{80, 199}}));
    EXPECT_TRUE(p.values[2].known());
    EXPECT_FALSE(p.values[1].known());  // cut: kept in pieces
    for (int i = 0; i < kCutPiecesPerBlock; ++i) {
        EXPECT_EQ(p.cut.of(1, false)[i].known(), i >= 2) << i;  // [40, 44) ... [60, 64)
        EXPECT_EQ(p.cut.of(3, false)[i].known(), i == 0) << i;  // [96, 100)
    }
}

TEST(ContextBlockRun, AllUnitsKnownMergeWithoutAWalkToTheSameBits) {
    Pixel p;
    const Frame first = integrateSegment(p, kBack, false);
    const Frame again = integrateSegment(p, kBack, true);
    EXPECT_TRUE(again.walks.empty());
    EXPECT_EQ(again.counters.contextBlocksCached, 1u);
    EXPECT_EQ(again.counters.cutPiecesCached, 7u);
    expectSameBits(again.acc, first.acc);
}

TEST(ContextBlockRun, AMovedEndWalksOnlyThePiecesItChanged) {
    Pixel p;
    integrateSegment(p, kBack, false);
    const Segment longer{SegmentRole::Back, 40.0, 110.0};  // cells 80 ... 219
    const Frame moved = integrateSegment(p, longer, true);
    // Block 3's piece [96, 100) merges; [100, 104) and [104, 108) were outside, [108, 112) is cut.
    EXPECT_EQ(moved.walks, (Walks{{200, 219}}));
    EXPECT_EQ(moved.counters.cutPiecesCached, 7u);
    Pixel fresh;
    fresh.px.values = nullptr;
    const Frame whole = integrateSegment(fresh, longer, true);
    expectSameBits(moved.acc, whole.acc);
}

TEST(ContextBlockRun, AWalkStopsAtTheNextKnownUnit) {
    Pixel p;
    integrateSegment(p, kBack, false);
    p.values[2] = ContextBlockValue{};  // block 2 forgotten
    p.cut.of(1, false)[4] = ContextBlockValue{};
    const Frame f = integrateSegment(p, kBack, true);
    EXPECT_EQ(f.walks, (Walks{{96, 103}, {128, 191}}));
    Pixel fresh;
    fresh.px.values = nullptr;
    expectSameBits(f.acc, integrateSegment(fresh, kBack, true).acc);
    EXPECT_TRUE(p.values[2].known());  // stored again
}

TEST(ContextBlockRun, WalkedUnitsThatCompositedNothingAreStoredAsIdentity) {
    Pixel p;
    Cells skipping;
    skipping.skipFrom = 128;  // block 2's cells, as a skipped brick run would
    skipping.skipTo = 191;
    integrateSegment(p, kBack, false, skipping);
    EXPECT_EQ(p.values[2].t, 1.0f);
    EXPECT_EQ(p.values[2].red(), 0.0f);
    EXPECT_TRUE(p.cut.of(3, false)[0].known());
}

TEST(ContextBlockRun, TheUnitTheRayTerminatesInIsMergedButNotStored) {
    Pixel p;
    Cells stopping;
    stopping.stopAt = 150;
    const Frame f = integrateSegment(p, kBack, false, stopping);
    EXPECT_EQ(f.walks, (Walks{{80, 199}}));
    EXPECT_FALSE(p.values[2].known());
    EXPECT_TRUE(p.cut.of(1, false)[7].known());
    EXPECT_FALSE(p.cut.of(3, false)[0].known());  // never reached
    EXPECT_LT(f.acc.transmittance, 1.0f);         // block 2's cells up to 150 are in the ray
}

TEST(ContextBlockRun, AKnownUnitInWhichTheHitLiesIsWalkedToFindIt) {
    Pixel p;
    Cells dense;
    dense.alphaScale = 0.0025f;  // the ray's T reaches 1/2 in block 2
    const Frame first = integrateSegment(p, kBack, false, dense);
    ASSERT_GT(first.record.firstHitT, 128.0);
    ASSERT_LT(first.record.firstHitT, 192.0);
    const Frame again = integrateSegment(p, kBack, true, dense);
    EXPECT_EQ(again.walks, (Walks{{128, 191}}));
    EXPECT_EQ(again.record.firstHitT, first.record.firstHitT);
    expectSameBits(again.acc, first.acc);
    // Without a hit wanted it merges.
    Frame unwanted;
    unwanted.record = RayRecord::unwanted();
    p.px.read = true;
    const CellRange range = kLattice.cells(kBack.t0, kBack.t1);
    ContextBlockRun<float> run(p.px, kLattice, kBack, range, unwanted.acc, kEps, unwanted.counters,
                               unwanted.record);
    run.integrate(
        [&](std::int64_t k0, std::int64_t k1) { return dense.walk(run, unwanted, k0, k1); });
    EXPECT_TRUE(unwanted.walks.empty());
    expectSameBits(unwanted.acc, first.acc);
}

TEST(ContextBlockRun, AGhostedFrontStoresAndMergesNothing) {
    Pixel p;
    integrateSegment(p, kBack, false);
    const Segment ghosted{SegmentRole::Front, 40.0, 100.0, 0.5f};
    p.values[2] = ContextBlockValue{};
    const Frame f = integrateSegment(p, ghosted, true);
    EXPECT_EQ(f.walks, (Walks{{80, 199}}));  // block 1's pieces are known, but not its values
    EXPECT_FALSE(p.values[2].known());
}

TEST(ContextBlockRun, TheFocalRegionKeepsItsOwnValues) {
    Pixel p;
    const Segment focal{SegmentRole::Focal, 40.0, 100.0};
    const Frame first = integrateSegment(p, focal, false);
    EXPECT_TRUE(p.focalValues[2].known());
    EXPECT_FALSE(p.values[2].known());
    const Frame context = integrateSegment(p, kBack, true);
    EXPECT_EQ(context.walks, (Walks{{80, 199}}));  // the focal values are not the context's
    const Frame again = integrateSegment(p, focal, true);
    EXPECT_TRUE(again.walks.empty());
    EXPECT_EQ(again.counters.focalBlocksCached, 1u);
    expectSameBits(again.acc, first.acc);
}

}  // namespace
}  // namespace focal::kernel
