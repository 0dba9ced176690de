// RenderService: a tau or hysteresis change builds only a mask and renders a fresh build's bytes; a
// newer request abandons a feature build or a render at its next check; an abandoned recast
// leaves the next frame exact. METHOD §7. No timing here: that is render_service_bench.cpp.
#include "app/core/render_service.h"

#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "renderer/core/image.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/synthetic/phantom.h"
#include "tests/app/full_frame.h"

namespace focal::app {
namespace {

VolumePtr phantom(ivec3 dims) {
    return synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(dims)).ct;
}

// The boundary context with its silhouette term: gradient and mask; sigma 1 mm smooths first.
RenderRequest boundaryRequest(const VolumePtr& volume, int size) {
    RenderRequest r;
    r.volume = volume;
    r.camera = anchorCamera(volume->centreWorld(), volume->boundingRadiusMm());
    r.width = size;
    r.height = size;
    r.scene.settings.context.mode = ContextMode::Boundary;
    r.scene.settings.context.boundary.ks = 1.0f;
    r.scene.features.sigmaMm = 1.0;
    r.scene.focal = FocalShape(Pose{volume->centreWorld(), {1, 0, 0, 0}, dvec3(30.0)}, Sphere{});
    return r;
}

// What `focal render` would make of the request: features built from nothing, one frame.
std::vector<std::uint8_t> directRender(const RenderRequest& r) {
    const FeatureRequest need = requiredFeatures(r.scene.settings);
    const FeatureVolumesPtr features = FeatureVolumes::build(r.volume, r.scene.features, need);
    const BrickGrid bricks =
        BrickGrid::build(*r.volume, features.get(), r.scene.settings.skip.brickSize);
    RenderInputs in;
    in.volume = r.volume.get();
    in.camera = &r.camera;
    in.features = features.get();
    in.bricks = &bricks;
    in.contextTf = &r.scene.contextTf;
    in.focalTf = &r.scene.focalTf;
    in.focalShape = &r.scene.focal;
    Image img(r.width, r.height);
    FrameStats st;
    CpuRenderer().render(in, r.scene.settings, img, st);
    return img.toRgba8(r.background);
}

// Polls status() until it starts with `prefix`; false after 60 s.
bool waitForStatus(const RenderService& svc, const std::string& prefix) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        if (svc.status().rfind(prefix, 0) == 0) {
            return true;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return false;
}

TEST(RenderService, ATauChangeDoesNotRecomputeTheGradient) {
    RenderService svc;
    RenderRequest r = boundaryRequest(phantom(ivec3(48, 48, 16)), 96);
    test::waitForFullFrame(svc, r);
    const FeatureCache::Stats first = svc.featureCache()->stats();
    EXPECT_EQ(first.smoothingBuilds, 1);
    EXPECT_EQ(first.magnitudeBuilds, 1);
    EXPECT_EQ(first.gradientBuilds, 1);
    EXPECT_EQ(first.maskBuilds, 1);

    r.scene.features.tau = 15.0;  // the tau slider
    const RenderedFrame tau = test::waitForFullFrame(svc, r);
    FeatureCache::Stats st = svc.featureCache()->stats();
    EXPECT_EQ(st.smoothingBuilds, 1);
    EXPECT_EQ(st.magnitudeBuilds, 1);
    EXPECT_EQ(st.gradientBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 2);
    EXPECT_EQ(tau.rgba, directRender(r));  // the picture of features built from nothing

    r.scene.features.hysteresis = true;  // hysteresis on, then its low threshold
    test::waitForFullFrame(svc, r);
    r.scene.features.tauLow = 5.0;
    const RenderedFrame hyst = test::waitForFullFrame(svc, r);
    st = svc.featureCache()->stats();
    EXPECT_EQ(st.gradientBuilds, 1);
    EXPECT_EQ(st.magnitudeBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 4);
    EXPECT_EQ(hyst.rgba, directRender(r));

    r.scene.features.sigmaMm = 2.0;  // sigma: nothing of sigma 1 applies
    test::waitForFullFrame(svc, r);
    st = svc.featureCache()->stats();
    EXPECT_EQ(st.smoothingBuilds, 2);
    EXPECT_EQ(st.magnitudeBuilds, 2);
    EXPECT_EQ(st.gradientBuilds, 2);
    EXPECT_EQ(st.maskBuilds, 5);

    r.scene.features.sigmaMm = 1.0;  // and back: every part is still cached
    const int hits = st.hits;
    test::waitForFullFrame(svc, r);
    st = svc.featureCache()->stats();
    EXPECT_EQ(st.maskBuilds, 5);
    EXPECT_EQ(st.hits, hits + 1);
}

TEST(RenderService, ANewerRequestAbandonsAFeatureBuildAtItsNextCheck) {
    RenderService svc;
    // Large enough that smoothing at sigma 3 mm takes a while on any machine.
    RenderRequest a = boundaryRequest(phantom(ivec3(160, 160, 64)), 64);
    a.scene.features.sigmaMm = 3.0;
    const std::uint64_t serialA = svc.request(a);
    ASSERT_TRUE(waitForStatus(svc, "smoothing"));
    RenderRequest b = a;
    b.scene.features.sigmaMm = 0.0;  // the slider moved on
    const RenderedFrame frame = test::waitForFullFrame(svc, b);
    EXPECT_GT(frame.serial, serialA);
    const RenderService::StartRecord start = svc.lastStart();
    EXPECT_EQ(start.serial, frame.serial);
    EXPECT_GE(start.latencyMs, 0.0);
    // A built and kept nothing: every part there is B's (sigma 0: no smoothing at all).
    const FeatureCache::Stats st = svc.featureCache()->stats();
    EXPECT_EQ(st.smoothingBuilds, 0);
    EXPECT_EQ(st.magnitudeBuilds, 1);
    EXPECT_EQ(st.maskBuilds, 1);
    EXPECT_TRUE(svc.lastError().empty()) << svc.lastError();
}

TEST(RenderService, ANewerRequestAbandonsARenderBetweenTiles) {
    RenderService svc;
    RenderRequest a = boundaryRequest(phantom(ivec3(48, 48, 16)), 160);
    a.scene.features.sigmaMm = 0.0;
    test::waitForFullFrame(svc, a);  // features and bricks built: what follows only renders
    // The reference mode (double, h = s_min / 16) takes seconds for a full frame.
    a.scene.settings.sampling.reference = true;
    const std::uint64_t serialA = svc.request(a);
    ASSERT_TRUE(waitForStatus(svc, "rendering full"));
    RenderRequest b = a;
    b.scene.settings.sampling.reference = false;
    const std::uint64_t serialB = svc.request(b);
    std::vector<std::pair<std::uint64_t, int>> seen;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        if (std::optional<RenderedFrame> f = svc.takeFrame()) {
            seen.emplace_back(f->serial, f->downscale);
            if (f->serial == serialB && f->downscale == 1) {
                EXPECT_EQ(f->rgba, directRender(b));
                break;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_FALSE(seen.empty());
    EXPECT_EQ(seen.back(), std::make_pair(serialB, 1));
    for (const auto& [serial, downscale] : seen) {
        EXPECT_FALSE(serial == serialA && downscale == 1) << "A's full frame was finished";
    }
    EXPECT_EQ(svc.lastStart().serial, serialB);
}

TEST(RenderService, AnAbandonedRecastLeavesTheNextFrameExact) {
    RenderService svc;
    RenderRequest r = boundaryRequest(phantom(ivec3(48, 48, 16)), 128);
    test::waitForFullFrame(svc, r);
    // Focal moves sent faster than they are recast: most are abandoned part way.
    for (int i = 0; i < 12; ++i) {
        Pose p = r.scene.focal.pose();
        p.centreMm += dvec3(1.5, -1.0, 0.5);
        r.scene.focal.setPose(p);
        svc.request(r);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    Pose p = r.scene.focal.pose();
    p.centreMm.x += 2.0;
    r.scene.focal.setPose(p);
    const RenderedFrame last = test::waitForFullFrame(svc, r);
    EXPECT_TRUE(last.incremental);          // still a recast of the kept image ...
    EXPECT_EQ(last.rgba, directRender(r));  // ... and exactly a full render
}

}  // namespace
}  // namespace focal::app
