// The merge of known unit values (METHOD §6): mergeUnit adds a value behind the ray unless its T
// would reach 1/2 (hit pending) or eps in it, and mergeMiddleBlocks over a hand-made list gives
// mergeUnit's decisions and bits, stopping at an unknown value or one of the other region.
#include "renderer/integrate/block_merge.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace focal::kernel {
namespace {

constexpr float kEps = 1.0f / 255.0f;

AccumulatorT<float> ray(vec3 colour, float transmittance) {
    AccumulatorT<float> a;
    a.colour = colour;
    a.transmittance = transmittance;
    return a;
}

void expectSameBits(const AccumulatorT<float>& a, const AccumulatorT<float>& b) {
    EXPECT_EQ(a.colour.x, b.colour.x);
    EXPECT_EQ(a.colour.y, b.colour.y);
    EXPECT_EQ(a.colour.z, b.colour.z);
    EXPECT_EQ(a.transmittance, b.transmittance);
}

TEST(BlockMerge, MergeUnitAddsTheValueBehindTheRay) {
    AccumulatorT<float> acc = ray(vec3(0.1f, 0.2f, 0.05f), 0.8f);
    AccumulatorT<float> expected = acc;
    expected.addBlock(vec3(0.25f, 0.125f, 0.5f), 0.7f);
    const ContextBlockValue v = ContextBlockValue::of(0.25f, 0.125f, 0.5f, 0.7f, false);
    EXPECT_TRUE(mergeUnit(acc, v, MergeLimits<float>{kEps, true}));
    expectSameBits(acc, expected);
}

TEST(BlockMerge, AFocalValueMergesItsRedNotItsTag) {
    AccumulatorT<float> acc = ray(vec3(0.0f), 1.0f);
    const ContextBlockValue v = ContextBlockValue::of(0.25f, 0.125f, 0.5f, 0.7f, true);
    ASSERT_TRUE(v.focal());
    EXPECT_TRUE(mergeUnit(acc, v, MergeLimits<float>{kEps, false}));
    EXPECT_EQ(acc.colour.x, 0.25f);
}

TEST(BlockMerge, AUnitInWhichTheRayReachesAHalfIsIntegratedWhileTheHitIsPending) {
    const AccumulatorT<float> start = ray(vec3(0.1f), 0.8f);
    const ContextBlockValue v = ContextBlockValue::of(0.2f, 0.2f, 0.2f, 0.6f, false);  // T 0.48
    AccumulatorT<float> pending = start;
    EXPECT_FALSE(mergeUnit(pending, v, MergeLimits<float>{kEps, true}));
    expectSameBits(pending, start);  // untouched
    AccumulatorT<float> found = start;
    EXPECT_TRUE(mergeUnit(found, v, MergeLimits<float>{kEps, false}));
    EXPECT_EQ(found.transmittance, 0.8f * 0.6f);
}

TEST(BlockMerge, AUnitInWhichTheRayTerminatesIsIntegrated) {
    const AccumulatorT<float> start = ray(vec3(0.5f), 0.01f);
    const ContextBlockValue v = ContextBlockValue::of(0.2f, 0.2f, 0.2f, 0.3f, false);  // T 0.003
    AccumulatorT<float> a = start;
    EXPECT_FALSE(mergeUnit(a, v, MergeLimits<float>{kEps, false}));
    expectSameBits(a, start);
    EXPECT_TRUE(mergeUnit(a, v, MergeLimits<float>{0.0f, false}));  // eps 0: never terminates
}

TEST(BlockMerge, MiddleBlocksStopAtTheFirstUnknownOrOtherRegionValue) {
    const ContextBlockValue a = ContextBlockValue::of(0.1f, 0.2f, 0.3f, 0.95f, false);
    const ContextBlockValue b = ContextBlockValue::of(0.05f, 0.0f, 0.1f, 0.9f, false);
    const ContextBlockValue c = ContextBlockValue::of(0.3f, 0.3f, 0.3f, 0.9f, false);
    const std::vector<ContextBlockValue> list = {a, b, ContextBlockValue{}, c};
    const MergeLimits<float> limits{kEps, true};
    AccumulatorT<float> acc = ray(vec3(0.0f), 1.0f);
    EXPECT_EQ(mergeMiddleBlocks(acc, list.data(), 4, false, limits), 2);
    AccumulatorT<float> expected = ray(vec3(0.0f), 1.0f);
    ASSERT_TRUE(mergeUnit(expected, a, limits));
    ASSERT_TRUE(mergeUnit(expected, b, limits));
    expectSameBits(acc, expected);

    const std::vector<ContextBlockValue> mixed = {
        a, ContextBlockValue::of(0.1f, 0.1f, 0.1f, 0.9f, true)};
    AccumulatorT<float> context = ray(vec3(0.0f), 1.0f);
    EXPECT_EQ(mergeMiddleBlocks(context, mixed.data(), 2, false, limits), 1);
    AccumulatorT<float> focal = ray(vec3(0.0f), 1.0f);
    EXPECT_EQ(mergeMiddleBlocks(focal, mixed.data(), 2, true, limits), 0);
    expectSameBits(focal, ray(vec3(0.0f), 1.0f));
    EXPECT_EQ(mergeMiddleBlocks(focal, mixed.data(), 0, false, limits), 0);
}

TEST(BlockMerge, MiddleBlocksStopBeforeTheBlockThatCrossesAThreshold) {
    std::vector<ContextBlockValue> list;
    for (const float t : {0.9f, 0.8f, 0.5f, 0.9f}) {  // the ray's T: 0.9, 0.72, 0.36, 0.324
        list.push_back(ContextBlockValue::of(0.05f, 0.05f, 0.05f, t, false));
    }
    AccumulatorT<float> pending = ray(vec3(0.0f), 1.0f);
    EXPECT_EQ(mergeMiddleBlocks(pending, list.data(), 4, false, MergeLimits<float>{kEps, true}), 2);
    EXPECT_EQ(pending.transmittance, 0.9f * 0.8f);
    AccumulatorT<float> found = ray(vec3(0.0f), 1.0f);
    EXPECT_EQ(mergeMiddleBlocks(found, list.data(), 4, false, MergeLimits<float>{kEps, false}), 4);
    AccumulatorT<float> near = ray(vec3(0.0f), 1.0f);
    EXPECT_EQ(mergeMiddleBlocks(near, list.data(), 4, false, MergeLimits<float>{0.4f, false}), 2);
}

TEST(BlockMerge, MiddleBlocksGiveMergeUnitsDecisionsAndBitsOnRandomLists) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    for (int trial = 0; trial < 2000; ++trial) {
        std::vector<ContextBlockValue> list(1 + static_cast<std::size_t>(u01(rng) * 20.0f));
        for (ContextBlockValue& v : list) {
            const float r = u01(rng);
            v = r < 0.05f ? ContextBlockValue{}
                          : ContextBlockValue::of(0.3f * u01(rng), 0.3f * u01(rng), 0.3f * u01(rng),
                                                  0.6f + 0.4f * u01(rng), r < 0.1f);
        }
        const MergeLimits<float> limits{u01(rng) < 0.3f ? 0.0f : 0.3f * u01(rng), u01(rng) < 0.5f};
        const AccumulatorT<float> start = ray(vec3(0.1f * u01(rng)), 0.5f + 0.5f * u01(rng));
        AccumulatorT<float> stretch = start;
        const auto n = static_cast<std::int64_t>(list.size());
        const std::int64_t merged = mergeMiddleBlocks(stretch, list.data(), n, false, limits);
        AccumulatorT<float> oneByOne = start;
        std::int64_t count = 0;
        while (count < n && list[static_cast<std::size_t>(count)].known() &&
               !list[static_cast<std::size_t>(count)].focal() &&
               mergeUnit(oneByOne, list[static_cast<std::size_t>(count)], limits)) {
            ++count;
        }
        ASSERT_EQ(merged, count) << "trial " << trial;
        expectSameBits(stretch, oneByOne);
    }
}

}  // namespace
}  // namespace focal::kernel
