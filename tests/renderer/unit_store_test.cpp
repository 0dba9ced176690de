// UnitSlots and UnitStore (METHOD §6, §7) on a hand-made pixel view: which slot each unit of a
// segment has (its region's block value, or a piece of a cut end block inside the segment), which
// are known, and the stores of integrated units behind the store cursor. Lattice as in
// segment_units_test: h = 0.5 mm, block j [32 j, 32 j + 32) mm, piece p [4 p, 4 p + 4) mm.
#include "renderer/integrate/unit_store.h"

#include <gtest/gtest.h>

#include <array>

namespace focal::kernel {
namespace {

const RayLattice kLattice(0.5, 0.0);

// One pixel's blocks 0 ... 4, both regions, and the pieces of blocks 1 and 3.
struct Pixel {
    std::array<ContextBlockValue, 5> values{};
    std::array<ContextBlockValue, 5> focalValues{};
    CutBlockPieces cut;
    PixelBlocks px;

    Pixel() {
        px.values = values.data();
        px.focalValues = focalValues.data();
        px.firstBlock = 0;
        px.count = 5;
        px.rayA = 0.0;
        px.rayB = 1000.0;
        px.read = true;
        px.cut = &cut;
        cut.holdFor(1, 3);
    }
};

// [40, 100) mm: cells 80 ... 199; blocks 1 and 3 cut, block 2 whole (SegmentUnits' test).
const Segment kContext{SegmentRole::Back, 40.0, 100.0};
const Segment kFocal{SegmentRole::Focal, 40.0, 100.0};
const CellRange kRange = kLattice.cells(40.0, 100.0);

TEST(UnitSlots, AWholeBlockHasItsRegionsValueSlot) {
    Pixel p;
    const SegmentUnits units(kLattice, p.px, kContext, kRange);
    const UnitSlots context(p.px, units, false, true);
    EXPECT_EQ(context.slot(128), &p.values[2]);
    const SegmentUnits focalUnits(kLattice, p.px, kFocal, kRange);
    const UnitSlots focal(p.px, focalUnits, true, true);
    EXPECT_EQ(focal.slot(128), &p.focalValues[2]);
    p.px.count = 2;  // block 2 beyond the pixel's span: no slot
    EXPECT_EQ(context.slot(128), nullptr);
}

TEST(UnitSlots, APieceOfACutBlockHasASlotOnlyWhenItLiesInsideTheSegment) {
    Pixel p;
    const SegmentUnits units(kLattice, p.px, kContext, kRange);
    const UnitSlots context(p.px, units, false, true);
    EXPECT_EQ(context.slot(80), p.cut.of(1, false) + 2);   // [40, 44)
    EXPECT_EQ(context.slot(120), p.cut.of(1, false) + 7);  // [60, 64)
    EXPECT_EQ(context.slot(72), nullptr);                  // [36, 40): f_in cuts it
    EXPECT_EQ(context.slot(192), p.cut.of(3, false) + 0);  // [96, 100)
    EXPECT_EQ(context.slot(200), nullptr);                 // [100, 104): outside
    const SegmentUnits focalUnits(kLattice, p.px, kFocal, kRange);
    const UnitSlots focal(p.px, focalUnits, true, true);
    EXPECT_EQ(focal.slot(80), p.cut.of(1, true) + 2);
    EXPECT_EQ(p.cut.of(1, true), p.cut.of(1) + kCutPiecesPerBlock);
}

TEST(UnitSlots, NoSlotsWithoutACacheOrPiecesWithoutCutBlockPieces) {
    Pixel p;
    const SegmentUnits units(kLattice, p.px, kContext, kRange);
    const UnitSlots ghosted(p.px, units, false, false);
    EXPECT_EQ(ghosted.slot(128), nullptr);
    EXPECT_EQ(ghosted.slot(80), nullptr);
    EXPECT_EQ(ghosted.middleBlocksFrom(128).count, 0);
    p.px.cut = nullptr;
    const UnitSlots noPieces(p.px, units, false, true);
    EXPECT_EQ(noPieces.slot(80), nullptr);
    EXPECT_EQ(noPieces.slot(128), &p.values[2]);
}

TEST(UnitSlots, KnownNeedsAReadableViewAKnownValueAndTheSegmentsRegion) {
    Pixel p;
    const SegmentUnits units(kLattice, p.px, kContext, kRange);
    const UnitSlots context(p.px, units, false, true);
    EXPECT_EQ(context.known(128), nullptr);  // never computed
    p.values[2] = ContextBlockValue::of(0.1f, 0.2f, 0.3f, 0.5f, false);
    EXPECT_EQ(context.known(128), &p.values[2]);
    p.values[2] = ContextBlockValue::of(0.1f, 0.2f, 0.3f, 0.5f, true);  // a focal value
    EXPECT_EQ(context.known(128), nullptr);
    p.values[2] = ContextBlockValue::of(0.1f, 0.2f, 0.3f, 0.5f, false);
    p.px.read = false;  // a fresh pixel: its values are being filled
    EXPECT_EQ(context.known(128), nullptr);
    EXPECT_NE(context.slot(128), nullptr);
}

TEST(UnitSlots, MiddleBlocksAreTheDirectSlotsBetweenTheEndBlocks) {
    Pixel p;
    const Segment wide{SegmentRole::Back, 40.0, 150.0};  // blocks 1 ... 4, 4 cut
    const SegmentUnits units(kLattice, p.px, wide, kLattice.cells(40.0, 150.0));
    const UnitSlots context(p.px, units, false, true);
    const SlotSpan from2 = context.middleBlocksFrom(128);
    EXPECT_EQ(from2.values, &p.values[2]);
    EXPECT_EQ(from2.count, 2);  // blocks 2 and 3
    EXPECT_EQ(context.middleBlocksFrom(192).count, 1);
    EXPECT_EQ(context.middleBlocksFrom(80).count, 0);   // an end block
    EXPECT_EQ(context.middleBlocksFrom(256).count, 0);  // the other end block
    p.px.count = 3;                                     // the pixel keeps blocks 0 ... 2
    EXPECT_EQ(context.middleBlocksFrom(128).count, 1);
    EXPECT_EQ(context.middleBlocksFrom(192).count, 0);
}

TEST(UnitStore, AClosedCompleteUnitIsStoredTaggedByRegion) {
    Pixel p;
    const SegmentUnits units(kLattice, p.px, kFocal, kRange);
    const UnitSlots slots(p.px, units, true, true);
    UnitStore<float> store(slots, units);
    AccumulatorT<float> value;
    value.add(vec3(0.5f, 0.25f, 1.0f), 0.5f);
    store.skipTo(128);
    store.closed(128, 192, value, true);
    const ContextBlockValue& v = p.focalValues[2];
    EXPECT_TRUE(v.known());
    EXPECT_TRUE(v.focal());
    EXPECT_EQ(v.red(), value.colour.x);
    EXPECT_EQ(v.g, value.colour.y);
    EXPECT_EQ(v.b, value.colour.z);
    EXPECT_EQ(v.t, value.transmittance);
    EXPECT_FALSE(p.values[2].known());  // the context's value is another slot
}

TEST(UnitStore, UnitsTheWalkPassedWithoutCompositingAreStoredAsIdentity) {
    Pixel p;
    const SegmentUnits units(kLattice, p.px, kContext, kRange);
    const UnitSlots slots(p.px, units, false, true);
    UnitStore<float> store(slots, units);
    AccumulatorT<float> value;
    value.add(vec3(1.0f), 0.25f);
    store.skipTo(80);
    store.closed(96, 104, value, true);  // pieces 10 and 11 were walked and skipped
    ContextBlockValue* pieces = p.cut.of(1, false);
    for (int i : {2, 3}) {
        EXPECT_TRUE(pieces[i].known());
        EXPECT_EQ(pieces[i].red(), 0.0f);
        EXPECT_EQ(pieces[i].t, 1.0f);
    }
    EXPECT_EQ(pieces[4].t, value.transmittance);
    store.identityBefore(192);  // the rest of block 1 and block 2 composited nothing
    for (int i = 5; i < kCutPiecesPerBlock; ++i) {
        EXPECT_EQ(pieces[i].t, 1.0f);
    }
    EXPECT_EQ(p.values[2].t, 1.0f);
    EXPECT_FALSE(p.cut.of(3, false)[0].known());
    EXPECT_FALSE(pieces[0].known());  // outside the segment: never stored
}

TEST(UnitStore, AUnitTheRayTerminatedInAndSkippedUnitsAreNotStored) {
    Pixel p;
    const SegmentUnits units(kLattice, p.px, kContext, kRange);
    const UnitSlots slots(p.px, units, false, true);
    UnitStore<float> store(slots, units);
    AccumulatorT<float> value;
    value.add(vec3(1.0f), 0.25f);
    store.skipTo(128);  // the pieces of block 1 were merged
    store.closed(192, 200, value, false);
    EXPECT_EQ(p.values[2].t, 1.0f);               // walked, nothing composited
    EXPECT_FALSE(p.cut.of(3, false)[0].known());  // terminated in: depends on the ray's T
    EXPECT_FALSE(p.cut.of(1, false)[2].known());  // merged, so not stored again
}

TEST(UnitStore, NothingIsStoredWhereNothingMayBeKept) {
    Pixel p;
    const SegmentUnits units(kLattice, p.px, kContext, kRange);
    const UnitSlots ghosted(p.px, units, false, false);
    UnitStore<float> store(ghosted, units);
    AccumulatorT<float> value;
    store.skipTo(80);
    store.closed(128, 192, value, true);
    store.identityBefore(200);
    for (const ContextBlockValue& v : p.values) {
        EXPECT_FALSE(v.known());
    }
    for (int i = 0; i < 2 * kCutPiecesPerBlock; ++i) {
        EXPECT_FALSE(p.cut.pieces[0][i].known());
        EXPECT_FALSE(p.cut.pieces[1][i].known());
    }
}

}  // namespace
}  // namespace focal::kernel
