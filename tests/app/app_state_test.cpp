// AppState transitions and background loading (issue 6 items 3-4): the window default from the
// header or the histogram (W/L 0/0 as in the liver series), the cursor moving the slices, a
// failed or cancelled load leaving the current volume, progress reaching the UI thread.
#include "app/core/app_state.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "app/core/load_task.h"
#include "renderer/slice_sampler.h"
#include "renderer/synthetic/analytic_volumes.h"

namespace focal::app {
namespace {

// Half air (-1000), half soft tissue spread over 0..99 HU.
VolumePtr airAndTissue(VolumeInfo info = {}) {
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(20, 10, 10), dvec3(1.0, 1.0, 2.0));
    std::vector<std::int16_t> v(2000);
    for (std::size_t n = 0; n < v.size(); ++n) {
        v[n] = n % 2 == 0 ? std::int16_t(-1000) : std::int16_t((n / 2) % 100);
    }
    return Volume::fromInt16(g, std::move(v), std::move(info));
}

LoadResult waitFor(LoadTask& task) {
    for (int n = 0; n < 2000; ++n) {
        if (auto r = task.poll()) {
            return *r;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ADD_FAILURE() << "load did not finish";
    return {};
}

TEST(WindowDefault, HeaderWindowWinsOverTheHistogram) {
    VolumeInfo info;
    info.windowCenter = 35.0;
    info.windowWidth = 350.0;
    const auto v = airAndTissue(info);
    EXPECT_EQ(defaultWindow(*v, computeHistogram(*v, 256)), (WindowLevel{350.0, 35.0}));
}

TEST(WindowDefault, ZeroHeaderWindowUsesTheTissuePercentiles) {
    const auto v = airAndTissue();  // header W/L 0/0
    const Histogram h = computeHistogram(*v, 512);
    std::uint64_t total = 0;
    for (auto c : h.counts) {
        total += c;
    }
    EXPECT_EQ(total, v->voxelCount());
    const WindowLevel w = defaultWindow(*v, h);
    // The air half is excluded: the window covers the 0..99 HU tissue, not -1000..99.
    const double lo = w.level - 0.5 * w.width;
    const double hi = w.level + 0.5 * w.width;
    EXPECT_GT(lo, -10.0);
    EXPECT_LT(lo, 10.0);
    EXPECT_GT(hi, 90.0);
    EXPECT_LT(hi, 110.0);
}

TEST(AppState, InstallCentresCursorAndSlicesAndClickMovesOtherViews) {
    AppState s;
    installVolume(s, {airAndTissue(), computeHistogram(*airAndTissue(), 64), "x", "/tmp/x"});
    ASSERT_TRUE(s.hasVolume());
    EXPECT_EQ(s.recentFiles.front(), "/tmp/x");
    const Volume& v = *s.data.volume;
    EXPECT_LT(glm::length(s.edit.cursorWorldMm - v.centreWorld()), 1e-9);
    setCursor(s, v.worldFromIndex(dvec3(3, 7, 8)));
    EXPECT_EQ(s.sliceState(SliceView::Axial).slice, 8);
    EXPECT_EQ(s.sliceState(SliceView::Coronal).slice, 7);
    EXPECT_EQ(s.sliceState(SliceView::Sagittal).slice, 3);
    // A point far outside is clamped to the volume box.
    setCursor(s, dvec3(1e6, 0.0, 0.0));
    EXPECT_LE(v.indexFromWorld(s.edit.cursorWorldMm).x, 19.5 + 1e-9);
    EXPECT_EQ(s.sliceState(SliceView::Sagittal).slice, 19);
}

TEST(LoadTask, LoadsInTheBackgroundWithProgressAndHistogram) {
    LoadTask task;
    task.start("phantom:fake", [](const std::string&, const ProgressCallback& progress) {
        reportProgress(progress, 0.5, "reading");
        return airAndTissue();
    });
    const LoadResult r = waitFor(task);
    ASSERT_TRUE(r.loaded.volume);
    EXPECT_TRUE(r.error.empty());
    EXPECT_EQ(r.loaded.name, "phantom:fake");
    std::uint64_t total = 0;
    for (auto c : r.loaded.histogram.counts) {
        total += c;
    }
    EXPECT_EQ(total, r.loaded.volume->voxelCount());
    EXPECT_FALSE(task.running());
}

TEST(LoadTask, FailureIsAMessageAndCancelStops) {
    LoadTask task;
    task.start("/data/broken.nrrd", [](const std::string& p, const ProgressCallback&) -> VolumePtr {
        throw std::runtime_error(p + ": truncated gzip data");
    });
    const LoadResult failed = waitFor(task);
    EXPECT_FALSE(failed.loaded.volume);
    EXPECT_EQ(failed.error, "/data/broken.nrrd: truncated gzip data");

    std::atomic<bool> started{false};
    task.start("slow", [&](const std::string&, const ProgressCallback& progress) -> VolumePtr {
        started = true;
        for (int n = 0; n < 100000; ++n) {
            reportProgress(progress, n * 1e-5, "slow");
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        return airAndTissue();
    });
    while (!started) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    task.cancel();
    const LoadResult cancelled = waitFor(task);
    EXPECT_TRUE(cancelled.cancelled);
    EXPECT_FALSE(cancelled.loaded.volume);
}

TEST(LoadTask, DisplayNameIsTheLastComponent) {
    EXPECT_EQ(displayName("/a/b/liver_ct/"), "liver_ct");
    EXPECT_EQ(displayName("/a/b/c.nrrd"), "c.nrrd");
    EXPECT_EQ(displayName("phantom"), "phantom");
}

}  // namespace
}  // namespace focal::app
