// FeatureVolumes accessors, quantised gradient, cache laziness/keys/thread safety, 1 vs 8
// threads identical bytes, cancellation. METHOD §0 (clamped trilinear), §2, §7 (build only once).
// Quantisation bound: |g_stored - g| <= scale/2 (+ float rounding) per component, scale =
// max|g|/32767.
#include "renderer/features/feature_volumes.h"

#include <gtest/gtest.h>
#include <malloc.h>
#include <tbb/global_control.h>

#include <atomic>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "renderer/features/brick_grid.h"
#include "renderer/features/gradient.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "renderer/synthetic/phantom.h"

namespace focal {
namespace {

const FeatureRequest kAll{true, true};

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
    const auto f = FeatureVolumes::build(v, s, FeatureRequest{true, false});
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

TEST(FeatureVolumes, BoundaryFractionIsTheMaskVoxelsOverAllVoxels) {
    const VolumePtr v = smallPhantom(false);
    const auto f = FeatureVolumes::build(v, {}, kAll);
    ASSERT_GT(f->boundaryVoxels(), 0u);
    EXPECT_NEAR(f->boundaryFraction(),
                static_cast<double>(f->boundaryVoxels()) / static_cast<double>(v->voxelCount()),
                1e-12);
}

TEST(FeatureVolumes, EpsilonFollowsTheMethodRule) {
    const VolumePtr v = smallPhantom(false);
    const auto f = FeatureVolumes::build(v, {}, FeatureRequest{false, true});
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
    const auto a = cache.get(v, s, FeatureRequest{false, true});
    EXPECT_TRUE(a->hasMask());
    EXPECT_FALSE(a->hasGradient());
    auto st = cache.stats();
    EXPECT_EQ(st.magnitudeBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 1);
    EXPECT_EQ(st.gradientBuilds, 0);
    // the same request again (a camera/TF/focal change asks exactly this): nothing is built
    const auto b = cache.get(v, s, FeatureRequest{false, true});
    EXPECT_EQ(b->maskData(), a->maskData());
    EXPECT_EQ(cache.stats().hits, 1);
    // tau changes: only a new mask, the same |g|
    FeatureSettings t = s;
    t.tau = 10.0;
    const auto c = cache.get(v, t, FeatureRequest{false, true});
    st = cache.stats();
    EXPECT_EQ(st.magnitudeBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 2);
    EXPECT_EQ(c->magnitudeData(), a->magnitudeData());
    EXPECT_NE(c->maskData(), a->maskData());
    // the gradient is added when first asked, on top of the cached parts
    const auto d = cache.get(v, s, kAll);
    st = cache.stats();
    EXPECT_EQ(st.gradientBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 2);
    EXPECT_EQ(d->maskData(), a->maskData());
    // sigma changes everything
    FeatureSettings u = s;
    u.sigmaMm = 1.0;
    cache.get(v, u, FeatureRequest{false, true});
    EXPECT_EQ(cache.stats().magnitudeBuilds, 2);
    // another volume with the same settings builds its own
    cache.get(smallPhantom(true), s, FeatureRequest{false, true});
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
        cache.get(v, s, FeatureRequest{false, true});
    }
    EXPECT_EQ(cache.stats().maskBuilds, 6);
    s.tau = 6.0;  // recent: still cached
    cache.get(v, s, FeatureRequest{false, true});
    EXPECT_EQ(cache.stats().maskBuilds, 6);
    s.tau = 1.0;  // the oldest was dropped: built again, |g| still shared
    const auto f = cache.get(v, s, FeatureRequest{false, true});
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
    EXPECT_EQ(cache.get(v, {}, kAll)->maskData(), got[0]->maskData());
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
    EXPECT_TRUE(f->hasMask());
}

// Heap bytes in use: every glibc arena, mmapped chunks included. -1 under AddressSanitizer, whose
// allocator glibc does not see.
long long heapBytesInUse() {
#if defined(__SANITIZE_ADDRESS__)
    return -1;
#else
    const struct mallinfo2 m = mallinfo2();
    return static_cast<long long>(m.uordblks + m.hblkhd);
#endif
}

TEST(FeatureVolumes, EveryPassAsksItsCallbackAtLeastEvery64thOfItsWork) {
    // One thread: the checks then fall exactly where the work is counted.
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const VolumePtr v = smallPhantom(true);
    FeatureSettings s;
    s.sigmaMm = 1.0;
    s.tauMode = TauMode::Percentile;
    s.tau = 85.0;
    s.hysteresis = true;
    s.tauLow = 60.0;
    std::map<std::string, std::vector<double>> calls;
    FeatureVolumes::build(v, s, kAll, [&](double f, const std::string& stage) {
        calls[stage].push_back(f);
        return true;
    });
    for (const char* stage :
         {"smoothing", "gradient magnitude", "boundary mask", "percentile", "hysteresis"}) {
        const std::vector<double>& f = calls[stage];
        ASSERT_GE(f.size(), 65u) << stage;
        // the fraction moves by at most 1/64 of the stage's range between two calls
        const double bound = (f.back() - f.front()) / 64.0 + 1e-12;
        for (std::size_t i = 1; i < f.size(); ++i) {
            ASSERT_LE(f[i] - f[i - 1], bound) << stage << " call " << i;
        }
    }
}

TEST(FeatureCache, ASupersededBuildStopsAtItsNextCheckAndFreesItsMemory) {
    synthetic::PhantomOptions po;
    po.dims = ivec3(96, 96, 48);
    po.spacingMm = dvec3(1.9, 1.9, 3.1);
    const VolumePtr v = synthetic::makeAbdominalPhantom(po).ct;
    const auto voxels = static_cast<long long>(v->voxelCount());
    FeatureCache cache;
    FeatureSettings s;
    s.sigmaMm = 1.0;
    cache.get(v, s, kAll);  // what the view shows before the sigma slider moves
    const FeatureCache::Stats before = cache.stats();
    const long long baseline = heapBytesInUse();
    // The sigma change is superseded during its mask pass, when every part has been allocated.
    FeatureSettings t = s;
    t.sigmaMm = 2.0;
    int maskCalls = 0;
    int callsAfterStop = 0;
    bool stopped = false;
    long long atStop = 0;
    const ProgressCallback superseded = [&](double, const std::string& stage) {
        if (stopped) {
            ++callsAfterStop;
            return false;
        }
        if (stage == "boundary mask" && ++maskCalls == 4) {
            stopped = true;
            atStop = heapBytesInUse();
            return false;
        }
        return true;
    };
    EXPECT_THROW(cache.get(v, t, kAll, superseded), Cancelled);
    ASSERT_TRUE(stopped);
    EXPECT_EQ(callsAfterStop, 0);  // it stopped at that check: no later pass began
    const FeatureCache::Stats after = cache.stats();
    EXPECT_EQ(after.smoothingBuilds, before.smoothingBuilds);
    EXPECT_EQ(after.magnitudeBuilds, before.magnitudeBuilds);
    EXPECT_EQ(after.gradientBuilds, before.gradientBuilds);
    EXPECT_EQ(after.maskBuilds, before.maskBuilds);
    if (baseline >= 0) {
        // smoothed field 4, |g| 4, gradient 6 and mask 1 byte a voxel were held at the stop ...
        EXPECT_GE(atStop - baseline, 14 * voxels);
        // ... and none of it afterwards
        EXPECT_LT(heapBytesInUse() - baseline, voxels / 4);
    }
    // the view's own parts are still cached
    cache.get(v, s, kAll);
    EXPECT_EQ(cache.stats().hits, before.hits + 1);
}

TEST(FeatureCache, ATauOrHysteresisChangeBuildsOnlyAMaskFromTheKeptParts) {
    const VolumePtr v = smallPhantom(true);
    FeatureCache cache;
    FeatureSettings s;
    s.sigmaMm = 1.0;
    cache.get(v, s, kAll);
    FeatureCache::Stats st = cache.stats();
    EXPECT_EQ(st.smoothingBuilds, 1);
    FeatureSettings t = s;
    t.tau = 20.0;
    const auto tau = cache.get(v, t, kAll);
    t.hysteresis = true;
    t.tauLow = 10.0;
    const auto hyst = cache.get(v, t, kAll);
    st = cache.stats();
    EXPECT_EQ(st.smoothingBuilds, 1);
    EXPECT_EQ(st.magnitudeBuilds, 1);
    EXPECT_EQ(st.gradientBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 3);
    // the same bytes as building from nothing
    const std::size_t n = v->voxelCount();
    const auto expectSameParts = [n](const FeatureVolumes& cached, const FeatureVolumes& fresh) {
        EXPECT_EQ(std::memcmp(cached.maskData(), fresh.maskData(), n), 0);
        EXPECT_EQ(std::memcmp(cached.magnitudeData(), fresh.magnitudeData(), n * sizeof(float)), 0);
        EXPECT_TRUE(cached.gradientPart()->quantised == fresh.gradientPart()->quantised);
    };
    FeatureSettings tauOnly = s;
    tauOnly.tau = 20.0;
    expectSameParts(*tau, *FeatureVolumes::build(v, tauOnly, kAll));
    expectSameParts(*hyst, *FeatureVolumes::build(v, t, kAll));
    // an operator change keeps only the smoothed field; exactly the requested parts come back
    t.gradientOperator = GradientOperator::Sobel;
    const auto sobel = cache.get(v, t, FeatureRequest{false, true});
    st = cache.stats();
    EXPECT_EQ(st.smoothingBuilds, 1);
    EXPECT_EQ(st.magnitudeBuilds, 2);
    EXPECT_FALSE(sobel->hasGradient());
    EXPECT_FALSE(cache.get(v, s, FeatureRequest{false, true})->hasGradient());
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
