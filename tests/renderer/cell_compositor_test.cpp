// CellCompositor (METHOD §3, §4): a cell's opacity and compositing checked by hand, the ray tests
// on T_acc * T_unit (first hit at 1/2 only while pending, termination at eps), and compositeSlots'
// register loop against emit() slot by slot on hand-made packed samples, bit for bit.
#include "renderer/integrate/cell_compositor.h"

#include <gtest/gtest.h>

#include <random>

namespace focal::kernel {
namespace {

// m = S = 1, or a pre() that drops the cells at negative x.
struct Policy {
    bool dropNegativeX = false;
    const std::uint8_t* hardMask() const { return nullptr; }
    bool chunkOpacity(ChunkClassify&) const { return true; }
    bool pre(const Vec3<float>& p, float&) const { return !dropNegativeX || p.x >= 0.0f; }
    float post(const Vec3<float>&, Vec3<float>&, bool&) const { return 1.0f; }
};

struct Rig {
    FrameKernel<float, std::int16_t> fk;
    RayKernel<float> ray;
    Classifier<float> cls;
    Policy policy;
    AccumulatorT<float> acc;
    AccumulatorT<float> block;
    RayRecord record;
    float factor = 1.0f;

    explicit Rig(float eps) { fk.terminationEps = eps; }
    CellCompositor<float, std::int16_t, Policy> cell() {
        return {fk, ray, cls, policy, acc, block, record, factor, 1.0, false};
    }
};

LatticeCell cellOf(double lo, double hi) {
    return LatticeCell{lo, hi, 0.5 * (lo + hi), hi - lo};
}

TEST(CellCompositor, ACellsOpacityIsItsTfAlphaTimesTheFactorCorrectedForItsLength) {
    Rig r(0.0f);
    r.factor = 0.5f;
    const LatticeCell c = cellOf(1.0, 1.25);
    const Vec3<float> p(0.0f);
    EXPECT_TRUE(r.cell().composite(c, p, [] { return Vec4<float>(0.8f, 0.4f, 0.2f, 0.6f); }));
    AccumulatorT<float> expected;
    expected.add(vec3(0.8f, 0.4f, 0.2f), fastCorrectOpacity(0.6f * 0.5f * 1.0f, 0.25f));
    EXPECT_EQ(r.block.colour, expected.colour);
    EXPECT_EQ(r.block.transmittance, expected.transmittance);
    EXPECT_EQ(r.acc.transmittance, 1.0f);  // the unit merges into the ray when it closes
}

TEST(CellCompositor, CellsThatPreDropsOrTheTfMakesClearAddNothing) {
    Rig r(0.0f);
    r.policy.dropNegativeX = true;
    const LatticeCell c = cellOf(0.0, 1.0);
    bool classified = false;
    auto opaque = [&] {
        classified = true;
        return Vec4<float>(1.0f);
    };
    EXPECT_TRUE(r.cell().composite(c, Vec3<float>(-1.0f), opaque));
    EXPECT_FALSE(classified);  // the policy decides before the sample is classified
    EXPECT_TRUE(r.cell().composite(c, Vec3<float>(-1.0f), opaque, true));  // the chunk tested it
    EXPECT_TRUE(classified);
    Rig clear(0.0f);
    EXPECT_TRUE(
        clear.cell().composite(c, Vec3<float>(1.0f), [] { return Vec4<float>(1, 1, 1, 0); }));
    EXPECT_EQ(clear.block.transmittance, 1.0f);
}

TEST(CellCompositor, TheRayTestsReadTheRaysTAndNoteTheFirstHitOnce) {
    Rig r(0.1f);
    r.acc.transmittance = 0.8f;
    r.block.transmittance = 0.7f;  // the ray's T: 0.56
    EXPECT_TRUE(r.cell().testRay([] { return 3.0; }));
    EXPECT_EQ(r.record.firstHitT, kInfinity);
    r.block.transmittance = 0.6f;  // 0.48
    EXPECT_TRUE(r.cell().testRay([] { return 4.0; }));
    EXPECT_EQ(r.record.firstHitT, 4.0);
    r.block.transmittance = 0.1f;  // 0.08: terminated
    EXPECT_FALSE(r.cell().testRay([] { return 5.0; }));
    EXPECT_EQ(r.record.firstHitT, 4.0);
    Rig unwanted(0.0f);
    unwanted.record = RayRecord::unwanted();
    unwanted.block.transmittance = 0.01f;
    EXPECT_TRUE(unwanted.cell().testRay([] { return 1.0; }));  // eps 0 never terminates
    EXPECT_EQ(unwanted.record.firstHitT, -kInfinity);
}

RunSamples randomSamples(std::mt19937& rng) {
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    RunSamples s;
    s.count = 1 + static_cast<int>(u01(rng) * 63.0f);
    int cell = 0;
    for (int i = 0; i < s.count; ++i) {
        cell += u01(rng) < 0.3f ? 2 : 1;  // cells outside the hull are not in s
        s.cell[i] = static_cast<std::int8_t>(std::min(cell, kRunCells - 1));
        s.alpha[i] = u01(rng) < 0.2f ? 0.0f : 0.08f * u01(rng);
        s.red[i] = u01(rng);
        s.green[i] = u01(rng);
        s.blue[i] = u01(rng);
        s.px[i] = s.py[i] = s.pz[i] = 0.0f;
    }
    return s;
}

TEST(CellCompositor, CompositeSlotsGivesEmitsBitsHitsAndTermination) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    for (int trial = 0; trial < 2000; ++trial) {
        const RunSamples s = randomSamples(rng);
        const float eps = u01(rng) < 0.3f ? 0.0f : 0.2f * u01(rng);
        const float accT = 0.4f + 0.6f * u01(rng);
        Rig slots(eps);
        Rig cells(eps);
        slots.acc.transmittance = cells.acc.transmittance = accT;
        int endSlots = s.count;
        for (int slot = 0; slot < s.count;) {
            bool crossed = false;
            slot = slots.cell().compositeSlots(s, slot, kRunCells, crossed);
            const double mid = s.cell[slot - 1];
            if (crossed && !slots.cell().testRay([&] { return mid; })) {
                endSlots = slot;
                break;
            }
        }
        int endCells = s.count;
        for (int slot = 0; slot < s.count; ++slot) {
            const double mid = s.cell[slot];
            const Vec3<float> col(s.red[slot], s.green[slot], s.blue[slot]);
            if (!cells.cell().emit([&] { return mid; }, Vec3<float>(0.0f), col, s.alpha[slot],
                                   Vec3<float>(0.0f), false)) {
                endCells = slot + 1;
                break;
            }
        }
        ASSERT_EQ(endSlots, endCells) << "trial " << trial;
        ASSERT_EQ(slots.block.colour, cells.block.colour) << "trial " << trial;
        ASSERT_EQ(slots.block.transmittance, cells.block.transmittance) << "trial " << trial;
        ASSERT_EQ(slots.record.firstHitT, cells.record.firstHitT) << "trial " << trial;
    }
}

TEST(CellCompositor, CompositeSlotsStopsAtTheUnitsEndAndAtAnExactSlot) {
    std::mt19937 rng(9);
    RunSamples s = randomSamples(rng);
    while (s.count < 20) {
        s = randomSamples(rng);
    }
    Rig r(0.0f);
    r.record = RayRecord::unwanted();  // no hit to stop at: only the unit's end and `exact` do
    bool crossed = true;
    const int next = r.cell().compositeSlots(s, 0, s.cell[10], crossed);
    EXPECT_FALSE(crossed);
    EXPECT_EQ(s.cell[next], s.cell[10]);  // the first slot of the next unit
    EXPECT_LT(s.cell[next - 1], s.cell[10]);
    s.exact = std::uint64_t{1} << 14;  // left to the scalar tests
    EXPECT_EQ(r.cell().compositeSlots(s, next, kRunCells, crossed), 14);
}

}  // namespace
}  // namespace focal::kernel
