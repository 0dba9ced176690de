// BrickGrid: per-brick range / max |g| / any-mask equal brute force over the one-voxel apron, cover
// every trilinear sample in the brick; the DDA yields consecutive spans covering [tIn, tOut)
// exactly. METHOD §7. Random rays are seeded (std::mt19937) so failures reproduce.
#include "renderer/features/brick_grid.h"

#include <gtest/gtest.h>

#include <random>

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
    const auto f = FeatureVolumes::build(v, {}, FeatureRequest{false, true, false});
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
    const auto f = FeatureVolumes::build(v, {}, FeatureRequest{false, true, false});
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

void checkSpans(const BrickGrid& g, vec3 o, vec3 d, float tIn, float tOut) {
    float t = tIn;
    int spans = 0;
    int lastId = -1;
    BrickIterator it(g, o, d, tIn, tOut);
    for (BrickSpan s; it.next(s);) {
        ASSERT_EQ(s.t0, t) << "gap or overlap";
        ASSERT_GT(s.t1, s.t0) << "empty span";
        ASSERT_NE(s.brickId, lastId) << "the same brick twice in a row";
        ASSERT_GE(s.brickId, 0);
        ASSERT_LT(s.brickId, g.brickCount());
        // the span's middle lies in its brick (up to float rounding at a plane: 1e-3 voxel)
        const vec3 mid = o + (0.5f * (s.t0 + s.t1)) * d;
        const ivec3 b = g.brickCoord(s.brickId);
        for (int a = 0; a < 3; ++a) {
            const float lo = g.planeIndex(b[a]) - 1e-3f;
            const float hi = g.planeIndex(b[a] + 1) + 1e-3f;
            if (b[a] > 0) {
                ASSERT_GE(mid[a], lo) << a;
            }
            if (b[a] < g.brickCounts()[a] - 1) {
                ASSERT_LE(mid[a], hi) << a;
            }
        }
        t = s.t1;
        lastId = s.brickId;
        ++spans;
    }
    if (tOut > tIn) {
        ASSERT_EQ(t, tOut) << "does not reach tOut";
        ASSERT_GE(spans, 1);
    } else {
        ASSERT_EQ(spans, 0);
    }
}

TEST(BrickIterator, SpansAreConsecutiveAndCoverTheRayExactly) {
    const VolumePtr v = phantom(ivec3(45, 38, 21));
    const BrickGrid g = BrickGrid::build(*v, nullptr);
    const Box3 box = v->indexBox();
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    std::normal_distribution<float> nd(0.0f, 1.0f);
    for (int n = 0; n < 3000; ++n) {
        // a world-like ray mapped to index space: d not unit (anisotropic scale per axis)
        const vec3 centre = box.lo + (box.hi - box.lo) * vec3(u01(rng), u01(rng), u01(rng));
        vec3 dir(nd(rng), nd(rng), nd(rng));
        if (n % 5 == 0)
            dir[n % 3] = 0.0f;  // axis-parallel in one axis
        if (n % 7 == 0)
            dir = vec3(0.0f), dir[n % 3] = -1.0f;  // along an axis
        dir = glm::normalize(dir) * vec3(1.0f / 0.7f, 1.0f / 0.7f, 1.0f / 2.5f);
        vec3 o = centre - 40.0f * dir;
        if (n % 11 == 0) {  // origin exactly on a brick plane
            o.x = g.planeIndex(2);
        }
        const Ray r{o, dir};
        const Interval hit = clipRayToBox(r, box);
        if (hit.empty())
            continue;
        checkSpans(g, o, dir, hit.t0, hit.t1);
        checkSpans(g, o, dir, hit.t0 + 0.3f * (hit.t1 - hit.t0), hit.t1);  // starting inside
    }
    checkSpans(g, vec3(0.0f), vec3(1.0f, 0.0f, 0.0f), 5.0f, 5.0f);  // empty interval
}

TEST(BrickIterator, AxisRayVisitsEachBrickOnceInOrder) {
    const VolumePtr v = phantom(ivec3(40, 16, 16));
    const BrickGrid g = BrickGrid::build(*v, nullptr);
    std::vector<int> ids;
    forEachBrickSpan(g, vec3(-0.5f, 3.0f, 12.0f), vec3(2.0f, 0.0f, 0.0f), 0.0f, 20.0f,
                     [&](const BrickSpan& s) {
                         ids.push_back(s.brickId);
                         return true;
                     });
    ASSERT_EQ(ids.size(), 5u);
    for (int b = 0; b < 5; ++b)
        EXPECT_EQ(g.brickCoord(ids[static_cast<std::size_t>(b)]), ivec3(b, 0, 1));
    int calls = 0;
    forEachBrickSpan(g, vec3(-0.5f, 3.0f, 12.0f), vec3(2.0f, 0.0f, 0.0f), 0.0f, 20.0f,
                     [&](const BrickSpan&) { return ++calls < 2; });
    EXPECT_EQ(calls, 2);  // stops when asked
}

}  // namespace
}  // namespace focal
