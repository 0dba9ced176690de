// Adaptive interactive quality (app/core/adaptive_quality.h): the level rule, the frame after an
// interaction and the time-per-ray average, and the render service's single level while the user
// interacts. METHOD: none (docs/GUI.md). No timing: the service's tests set targets all or nothing
// fits.
#include "app/core/adaptive_quality.h"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <optional>
#include <thread>
#include <vector>

#include "app/core/render_service.h"
#include "renderer/synthetic/phantom.h"
#include "tests/app/full_frame.h"

namespace focal::app {
namespace {

TEST(AdaptiveQuality, InteractiveLevelIsTheFinestThatFitsTheTarget) {
    // 64 x 64 at 2^-7 ms a ray (exact): full 32 ms, 1/2 8 ms, 1/3 (21 x 21) 3.45 ms.
    const double msPerRay = 0.0078125;
    EXPECT_EQ(interactiveLevel(msPerRay, 64, 64, 5.0), 3);
    EXPECT_EQ(interactiveLevel(msPerRay, 64, 64, 8.0), 2);
    EXPECT_EQ(interactiveLevel(msPerRay, 64, 64, 31.9), 2);
    EXPECT_EQ(interactiveLevel(msPerRay, 64, 64, 32.0), 1);
}

TEST(AdaptiveQuality, FullQualityWhenTheFullFrameFits) {
    EXPECT_EQ(interactiveLevel(1e-6, 1920, 1080, 33.3), 1);
}

TEST(AdaptiveQuality, NothingFitsGivesTheCoarsestLevelThatKeeps16Pixels) {
    EXPECT_EQ(interactiveLevel(1.0, 256, 256, 1.0), 8);  // 32 px a side
    EXPECT_EQ(interactiveLevel(1.0, 64, 64, 1.0), 4);    // 1/6 would leave 10 px
    EXPECT_EQ(interactiveLevel(1.0, 20, 200, 1.0), 1);   // 1/2 would leave 10 px
}

TEST(AdaptiveQuality, AnUnknownTimePerRayGivesTheCoarsestLevel) {
    EXPECT_EQ(interactiveLevel(0.0, 256, 256, 1e9), 8);
    EXPECT_EQ(interactiveLevel(std::numeric_limits<double>::quiet_NaN(), 256, 256, 1e9), 8);
}

TEST(AdaptiveQuality, AfterAnInteractionTheGpuDrawsTheFullFrameAloneWhenItFits) {
    EXPECT_EQ(settleLevels(true, 1e-6, 256, 256, 33.0), std::vector<int>({1}));
    // 256^2 at 1e-3 ms a ray is 65.5 ms: one coarse level (1/2: 16.4 ms) first.
    EXPECT_EQ(settleLevels(true, 1e-3, 256, 256, 33.0), std::vector<int>({2, 1}));
}

TEST(AdaptiveQuality, AfterAnInteractionTheCpuKeepsItsProgressiveLevels) {
    EXPECT_EQ(settleLevels(false, 1e-6, 256, 256, 33.0), progressiveLevels(256, 256));
    EXPECT_EQ(settleLevels(true, 0.0, 256, 256, 33.0), progressiveLevels(256, 256));
}

TEST(AdaptiveQuality, TheTimePerRayIsAnExponentialAverage) {
    RayTimeEstimate e;
    EXPECT_EQ(e.msPerRay(), 0.0);
    e.add(10.0, 1000);  // the first frame is taken as it is
    EXPECT_DOUBLE_EQ(e.msPerRay(), 0.01);
    e.add(20.0, 1000);
    EXPECT_DOUBLE_EQ(e.msPerRay(),
                     RayTimeEstimate::kWeight * 0.02 + (1.0 - RayTimeEstimate::kWeight) * 0.01);
    const double before = e.msPerRay();
    e.add(0.0, 1000);  // nothing measured
    e.add(5.0, 0);
    EXPECT_EQ(e.msPerRay(), before);
    e.reset();
    EXPECT_EQ(e.msPerRay(), 0.0);
}

RenderRequest phantomRequest(int size) {
    RenderRequest r;
    r.volume =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(48, 48, 16))).ct;
    r.camera = anchorCamera(r.volume->centreWorld(), r.volume->boundingRadiusMm());
    r.width = size;
    r.height = size;
    r.scene.focal = FocalShape(Pose{r.volume->centreWorld(), {1, 0, 0, 0}, dvec3(30.0)}, Sphere{});
    r.backend = RenderBackend::Cpu;
    return r;
}

// Every frame the service delivers for `r`'s serial until it is idle (the newest of each check).
std::vector<RenderedFrame> framesUntilIdle(RenderService& svc, const RenderRequest& r) {
    const std::uint64_t serial = svc.request(r);
    std::vector<RenderedFrame> out;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        const bool busy = svc.busy();
        if (std::optional<RenderedFrame> f = svc.takeFrame()) {
            if (f->serial == serial) {
                out.push_back(std::move(*f));
            }
        } else if (!busy) {
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return out;
}

TEST(AdaptiveQualityService, AnInteractionRendersOneLevelAndItsEndTheFullFrame) {
    RenderService svc;
    RenderRequest r = phantomRequest(128);
    r.targetFrameMs = 1e-9;  // nothing fits: the coarsest level, and only that
    r.interacting = true;
    std::vector<RenderedFrame> frames = framesUntilIdle(svc, r);
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(frames[0].downscale, interactiveLevel(0.0, 128, 128, r.targetFrameMs));
    EXPECT_EQ(frames[0].width, 128 / frames[0].downscale);
    EXPECT_TRUE(frames[0].interacting);

    r.camera.eyeMm.x += 5.0;  // still dragging; the time per ray is measured now: all fits
    r.targetFrameMs = 1e9;
    frames = framesUntilIdle(svc, r);
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(frames[0].downscale, 1);

    r.camera.eyeMm.x += 5.0;
    r.interacting = false;  // let go: full quality
    const RenderedFrame full = test::waitForFullFrame(svc, r);
    EXPECT_FALSE(full.interacting);
    EXPECT_EQ(full.width, 128);
}

}  // namespace
}  // namespace focal::app
