// BrickGrid: per-brick range / max |g| / any-mask equal brute force over the one-voxel apron and
// cover every trilinear sample in the brick (the renderer's brick walks are held to skipping off
// by tests/renderer/skipping_test.cpp). METHOD §7. Random points are seeded (std::mt19937).
#include "renderer/features/brick_grid.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "renderer/features/feature_volumes.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "renderer/synthetic/phantom.h"

namespace focal {
namespace {

VolumePtr phantom(ivec3 dims) {
    synthetic::PhantomOptions po;
    po.dims = dims;
    po.spacingMm = dvec3(179.2 / dims.x, 179.2 / dims.y, 150.0 / dims.z);
    return synthetic::makeAbdominalPhantom(po).ct;
}

TEST(BrickGrid, SummariesEqualBruteForceOverTheApron) {
    const VolumePtr v = phantom(ivec3(37, 29, 19));  // not multiples of the brick size
    const auto f = FeatureVolumes::build(v, {}, FeatureRequest{false, true});
    for (const int bs : {8, 5}) {
        const BrickGrid g = BrickGrid::build(*v, f.get(), bs);
        EXPECT_EQ(g.brickCounts(), (v->dims() + bs - 1) / bs);
        EXPECT_TRUE(g.hasMagnitude());
        EXPECT_TRUE(g.hasMask());
        for (int id = 0; id < g.brickCount(); ++id) {
            const ivec3 b = g.brickCoord(id);
            const ivec3 lo = glm::max(b * bs - 1, ivec3(0));
            const ivec3 hi = glm::min(b * bs + bs, v->dims() - 1);
            float mn = 1e30f, mx = -1e30f, mg = 0.0f;
            bool any = false;
            for (int k = lo.z; k <= hi.z; ++k)
                for (int j = lo.y; j <= hi.y; ++j)
                    for (int i = lo.x; i <= hi.x; ++i) {
                        mn = std::min(mn, v->value(i, j, k));
                        mx = std::max(mx, v->value(i, j, k));
                        mg = std::max(mg, f->magnitudeAtVoxel(i, j, k));
                        any = any || f->maskAtVoxel(i, j, k);
                    }
            const BrickInfo& info = g.brick(id);
            ASSERT_EQ(info.minValue, mn) << id;
            ASSERT_EQ(info.maxValue, mx) << id;
            ASSERT_EQ(info.maxMagnitude, mg) << id;
            ASSERT_EQ(info.anyMask, any) << id;
        }
    }
    const BrickGrid bare = BrickGrid::build(*v, nullptr);
    EXPECT_FALSE(bare.hasMagnitude());
    EXPECT_FALSE(bare.hasMask());
    EXPECT_FALSE(bare.brick(0).anyMask);
}

TEST(BrickGrid, EverySampleInABrickIsWithinItsRange) {
    const VolumePtr v = phantom(ivec3(40, 33, 17));
    const auto f = FeatureVolumes::build(v, {}, FeatureRequest{false, true});
    const BrickGrid g = BrickGrid::build(*v, f.get());
    std::mt19937 rng(11);
    const Box3 box = v->indexBox();
    std::uniform_real_distribution<float> ux(box.lo.x, box.hi.x), uy(box.lo.y, box.hi.y),
        uz(box.lo.z, box.hi.z);
    for (int n = 0; n < 20000; ++n) {
        const vec3 p(ux(rng), uy(rng), uz(rng));
        const BrickInfo& b = g.brick(g.brickId(g.brickOf(p).x, g.brickOf(p).y, g.brickOf(p).z));
        const float s = v->sample(p);
        ASSERT_GE(s, b.minValue);
        ASSERT_LE(s, b.maxValue);
        ASSERT_LE(f->magnitudeAt(p), b.maxMagnitude);
        if (f->maskAt(p) > 0.0f) {
            ASSERT_TRUE(b.anyMask);
        }
    }
}

// What caches of tables derived from a grid key on: a copy and a rebuild of the same inputs equal
// the grid, a grid of other voxels, brick size or parts does not.
TEST(BrickGrid, EqualityIsByValue) {
    const VolumePtr v = phantom(ivec3(37, 29, 19));
    const auto f = FeatureVolumes::build(v, {}, FeatureRequest{false, true});
    const BrickGrid g = BrickGrid::build(*v, f.get());
    const BrickGrid copy = g;
    EXPECT_TRUE(copy == g);
    EXPECT_TRUE(BrickGrid::build(*v, f.get()) == g);
    EXPECT_FALSE(BrickGrid::build(*v, f.get(), 5) == g);
    EXPECT_FALSE(BrickGrid::build(*v, nullptr) == g);
    std::vector<std::int16_t> voxels = v->int16Voxels();
    voxels[voxels.size() / 2] = -3000;  // below anything the phantom holds: a new minimum
    const VolumePtr w = Volume::fromInt16(v->geometry(), std::move(voxels));
    EXPECT_FALSE(BrickGrid::build(*w, f.get()) == g);
    EXPECT_TRUE(BrickGrid() == BrickGrid());
    EXPECT_FALSE(BrickGrid() == g);
}

}  // namespace
}  // namespace focal
