// FeatureVolumes accessors, quantised gradient, contour, cache laziness/keys/thread safety, 1 vs 8
// threads identical bytes, cancellation. METHOD §0 (clamped trilinear), §2, §7 (build only once).
// Quantisation bound: |g_stored - g| <= scale/2 (+ float rounding) per component, scale =
// max|g|/32767.
#include "renderer/features/feature_volumes.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "renderer/features/brick_grid.h"
#include "renderer/features/gradient.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "renderer/synthetic/phantom.h"

namespace focal {
namespace {

const FeatureRequest kAll{true, true, true};

VolumePtr smallPhantom(bool noise = true) {
    synthetic::PhantomOptions po;
    po.dims = ivec3(64, 64, 16);
    po.spacingMm = dvec3(2.8, 2.8, 9.4);
    po.noise = noise;
    return synthetic::makeAbdominalPhantom(po).ct;
}

TEST(FeatureVolumes, QuantisedGradientIsWithinHalfAStepOfTheFloatGradient) {
    const VolumePtr v = smallPhantom();
    FeatureSettings s;
    s.sigmaMm = 1.0;
    const auto f = FeatureVolumes::build(v, s, FeatureRequest{true, false, false});
    ASSERT_TRUE(f->hasGradient());
    EXPECT_FALSE(f->hasMask());
    const std::vector<vec3> ref = computeGradientField(*v, GradientOperator::ZuckerHummel, 1.0);
    EXPECT_FLOAT_EQ(f->gradientScale(), f->maxMagnitude() / 32767.0f);
    // half a step, plus the float rounding of g / scale and q * scale
    const float bound = 0.5f * f->gradientScale() + 2e-6f * f->maxMagnitude();
    for (std::size_t n = 0; n < ref.size(); ++n) {
        const vec3 d = glm::abs(f->gradientAtLinear(n) - ref[n]);
        ASSERT_LE(std::max({d.x, d.y, d.z}), bound) << n;
        ASSERT_FLOAT_EQ(f->magnitudeData()[n], glm::length(ref[n])) << n;
    }
}

TEST(FeatureVolumes, TrilinearAccessorsMatchVoxelsAndClampToTheEdge) {
    const VolumePtr v = smallPhantom(false);
    const auto f = FeatureVolumes::build(v, {}, kAll);
    const ivec3 n = v->dims();
    for (const ivec3 p : {ivec3(0, 0, 0), ivec3(10, 20, 5), ivec3(n.x - 1, n.y - 1, n.z - 1)}) {
        const vec3 q(p);
        EXPECT_EQ(f->magnitudeAt(q), f->magnitudeAtVoxel(p.x, p.y, p.z));
        EXPECT_EQ(f->gradientAt(q), f->gradientAtVoxel(p.x, p.y, p.z));
        EXPECT_EQ(f->contourAt(q), f->contourAtVoxel(p.x, p.y, p.z));
        EXPECT_EQ(f->maskAt(q), f->maskAtVoxel(p.x, p.y, p.z) ? 1.0f : 0.0f);
        EXPECT_EQ(f->maskNearest(q + vec3(0.49f, -0.49f, 0.3f)), f->maskAtVoxel(p.x, p.y, p.z));
    }
    // clamp-to-edge outside the grid and NaN coordinates read the border voxel
    EXPECT_EQ(f->magnitudeAt(vec3(-3.0f, -0.4f, -9.0f)), f->magnitudeAtVoxel(0, 0, 0));
    EXPECT_EQ(f->magnitudeAt(vec3(NAN, 0.0f, 0.0f)), f->magnitudeAtVoxel(0, 0, 0));
    EXPECT_EQ(f->gradientAt(vec3(1e9f)), f->gradientAtVoxel(n.x - 1, n.y - 1, n.z - 1));
    // the midpoint of two voxels is their mean (nested lerp)
    const float a = f->magnitudeAtVoxel(10, 20, 5);
    const float b = f->magnitudeAtVoxel(11, 20, 5);
    EXPECT_FLOAT_EQ(f->magnitudeAt(vec3(10.5f, 20.0f, 5.0f)), a + 0.5f * (b - a));
    for (float x = 0.0f; x < 8.0f; x += 0.37f) {
        const float m = f->maskAt(vec3(20.0f + x, 30.0f, 7.5f));
        EXPECT_GE(m, 0.0f);
        EXPECT_LE(m, 1.0f);
    }
}

TEST(FeatureVolumes, ContourHoldsTheValueOrTheMagnitudeOnMaskVoxelsOnly) {
    const VolumePtr v = smallPhantom(false);
    FeatureSettings s;
    const auto f = FeatureVolumes::build(v, s, kAll);
    s.contourSource = ContourSource::GradientMagnitude;
    const auto g = FeatureVolumes::build(v, s, kAll);
    ASSERT_GT(f->boundaryVoxels(), 0u);
    for (std::size_t n = 0; n < v->voxelCount(); ++n) {
        const bool m = f->maskData()[n] != 0;
        ASSERT_EQ(f->contourData()[n], m ? v->valueAt(n) : 0.0f);
        ASSERT_EQ(g->contourData()[n], m ? f->magnitudeData()[n] : 0.0f);
    }
    EXPECT_NEAR(f->boundaryFraction(),
                static_cast<double>(f->boundaryVoxels()) / static_cast<double>(v->voxelCount()),
                1e-12);
}

TEST(FeatureVolumes, EpsilonFollowsTheMethodRule) {
    const VolumePtr v = smallPhantom(false);
    const auto f = FeatureVolumes::build(v, {}, FeatureRequest{false, true, false});
    const double want =
        1e-6 * (static_cast<double>(v->maxValue()) - v->minValue()) / v->minSpacingMm();
    EXPECT_FLOAT_EQ(f->epsilon(), static_cast<float>(want));
}

std::vector<std::uint8_t> bytesOf(const FeatureVolumes& f, const BrickGrid& bricks) {
    std::vector<std::uint8_t> out;
    const auto append = [&](const void* p, std::size_t n) {
        const auto* b = static_cast<const std::uint8_t*>(p);
        out.insert(out.end(), b, b + n);
    };
    const std::size_t count = static_cast<std::size_t>(f.dims().x) * f.dims().y * f.dims().z;
    append(f.magnitudeData(), count * sizeof(float));
    append(f.gradientPart()->quantised.data(), count * 6);
    append(f.maskData(), count);
    append(f.contourData(), count * sizeof(float));
    for (int id = 0; id < bricks.brickCount(); ++id) {
        const BrickInfo& b = bricks.brick(id);
        append(&b.minValue, 4);
        append(&b.maxValue, 4);
        append(&b.maxMagnitude, 4);
        out.push_back(b.anyMask ? 1 : 0);
    }
    return out;
}

TEST(FeatureVolumes, OneAndEightThreadsGiveIdenticalBytes) {
    const VolumePtr v = smallPhantom(true);
    FeatureSettings s;
    s.sigmaMm = 1.5;
    s.tauMode = TauMode::Percentile;
    s.tau = 85.0;
    s.hysteresis = true;
    s.tauLow = 60.0;
    std::vector<std::uint8_t> one, eight;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        const auto f = FeatureVolumes::build(v, s, kAll);
        one = bytesOf(*f, BrickGrid::build(*v, f.get()));
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 8);
        const auto f = FeatureVolumes::build(v, s, kAll);
        eight = bytesOf(*f, BrickGrid::build(*v, f.get()));
    }
    ASSERT_EQ(one.size(), eight.size());
    EXPECT_TRUE(one == eight);
}

TEST(FeatureCache, BuildsLazilyAndOnlyWhatASettingChangeAffects) {
    const VolumePtr v = smallPhantom(false);
    FeatureCache cache;
    FeatureSettings s;
    const auto a = cache.get(v, s, FeatureRequest{false, true, false});
    EXPECT_TRUE(a->hasMask());
    EXPECT_FALSE(a->hasGradient());
    EXPECT_FALSE(a->hasContour());
    auto st = cache.stats();
    EXPECT_EQ(st.magnitudeBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 1);
    EXPECT_EQ(st.gradientBuilds, 0);
    // the same request again (a camera/TF/focal change asks exactly this): nothing is built
    const auto b = cache.get(v, s, FeatureRequest{false, true, false});
    EXPECT_EQ(b->maskData(), a->maskData());
    EXPECT_EQ(cache.stats().hits, 1);
    // tau changes: only a new mask, the same |g|
    FeatureSettings t = s;
    t.tau = 10.0;
    const auto c = cache.get(v, t, FeatureRequest{false, true, false});
    st = cache.stats();
    EXPECT_EQ(st.magnitudeBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 2);
    EXPECT_EQ(c->magnitudeData(), a->magnitudeData());
    EXPECT_NE(c->maskData(), a->maskData());
    // the gradient and the contour are added when first asked, on top of the cached parts
    const auto d = cache.get(v, s, kAll);
    st = cache.stats();
    EXPECT_EQ(st.gradientBuilds, 1);
    EXPECT_EQ(st.contourBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 2);
    EXPECT_EQ(d->maskData(), a->maskData());
    // sigma changes everything
    FeatureSettings u = s;
    u.sigmaMm = 1.0;
    cache.get(v, u, FeatureRequest{false, true, false});
    EXPECT_EQ(cache.stats().magnitudeBuilds, 2);
    // another volume with the same settings builds its own
    cache.get(smallPhantom(true), s, FeatureRequest{false, true, false});
    EXPECT_EQ(cache.stats().magnitudeBuilds, 3);
    // an empty request builds nothing
    const auto e = cache.get(v, s, FeatureRequest{});
    EXPECT_EQ(cache.stats().magnitudeBuilds, 3);
    (void)e;
}

TEST(FeatureCache, KeepsOnlyTheMostRecentPartsOfEachKind) {
    const VolumePtr v = smallPhantom(false);
    FeatureCache cache;
    FeatureSettings s;
    for (int t = 1; t <= 6; ++t) {
        s.tau = t;
        cache.get(v, s, FeatureRequest{false, true, false});
    }
    EXPECT_EQ(cache.stats().maskBuilds, 6);
    s.tau = 6.0;  // recent: still cached
    cache.get(v, s, FeatureRequest{false, true, false});
    EXPECT_EQ(cache.stats().maskBuilds, 6);
    s.tau = 1.0;  // the oldest was dropped: built again, |g| still shared
    const auto f = cache.get(v, s, FeatureRequest{false, true, false});
    EXPECT_EQ(cache.stats().maskBuilds, 7);
    EXPECT_EQ(cache.stats().magnitudeBuilds, 1);
    EXPECT_FLOAT_EQ(f->tauAbsolute(), 1.0f);
}

TEST(FeatureCache, ConcurrentGetsReturnTheSameParts) {
    const VolumePtr v = smallPhantom(false);
    FeatureCache cache;
    std::vector<FeatureVolumesPtr> got(4);
    std::vector<std::thread> threads;
    for (int n = 0; n < 4; ++n) {
        threads.emplace_back([&, n] { got[static_cast<std::size_t>(n)] = cache.get(v, {}, kAll); });
    }
    for (auto& t : threads)
        t.join();
    for (const auto& g : got) {
        EXPECT_EQ(g->maskData(), got[0]->maskData());
        EXPECT_EQ(g->magnitudeData(), got[0]->magnitudeData());
    }
    // later gets share them
    EXPECT_EQ(cache.get(v, {}, kAll)->contourData(), got[0]->contourData());
}

TEST(FeatureVolumes, CancellationThrowsAndLeavesTheCacheEmpty) {
    const VolumePtr v = smallPhantom(true);
    FeatureCache cache;
    std::atomic<int> calls{0};
    const ProgressCallback stopSoon = [&](double, const std::string&) { return ++calls < 3; };
    FeatureSettings s;
    s.sigmaMm = 1.0;
    EXPECT_THROW(cache.get(v, s, kAll, stopSoon), Cancelled);
    EXPECT_EQ(cache.stats().magnitudeBuilds, 0);
    EXPECT_EQ(cache.stats().maskBuilds, 0);
    EXPECT_THROW(
        FeatureVolumes::build(v, s, kAll, [](double, const std::string&) { return false; }),
        Cancelled);
    // and it still builds afterwards, reporting monotone fractions in [0, 1]
    double last = -1.0;
    bool monotone = true;
    const auto f = cache.get(v, s, kAll, [&](double x, const std::string&) {
        monotone = monotone && x >= last && x <= 1.0;
        last = x;
        return true;
    });
    EXPECT_TRUE(monotone);
    EXPECT_EQ(last, 1.0);
    EXPECT_TRUE(f->hasContour());
}

TEST(FeatureSettings, EnumsRoundTrip) {
    for (const TauMode m : {TauMode::Absolute, TauMode::Percentile}) {
        EXPECT_EQ(tauModeFromString(toString(m)), m);
    }
    for (const ContourSource c : {ContourSource::Value, ContourSource::GradientMagnitude}) {
        EXPECT_EQ(contourSourceFromString(toString(c)), c);
    }
    EXPECT_FALSE(tauModeFromString("relative").has_value());
    FeatureSettings a, b;
    EXPECT_TRUE(a == b);
    b.tauLow = 1.0;
    EXPECT_FALSE(a == b);
}

}  // namespace
}  // namespace focal
