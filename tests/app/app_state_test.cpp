// AppState transitions and background loading (docs/GUI.md): the window default from
// the header or the histogram (W/L 0/0 as in the liver series), the cursor moving the slices, a
// failed or cancelled load (volume or label volume) keeping the current state, the UI scale.
#include "app/core/app_state.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "app/core/load_task.h"
#include "app/core/ui_scale.h"
#include "io/volume_loader.h"
#include "renderer/sampling/slice_sampler.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "tests/test_util.h"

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
    installVolume(s, {airAndTissue(), computeHistogram(*airAndTissue(), 64), "x", "/tmp/x", {}});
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

// A label file for the tests: int16 voxels on `geometry`, value (i + j) % 3 (labels 0, 1, 2).
std::string writeLabels(const test::TempDir& dir, const std::string& name,
                        const VolumeGeometry& geometry) {
    std::vector<std::int16_t> v(std::size_t(geometry.dims.x) * std::size_t(geometry.dims.y) *
                                std::size_t(geometry.dims.z));
    for (std::size_t n = 0; n < v.size(); ++n) {
        const std::size_t i = n % std::size_t(geometry.dims.x);
        const std::size_t j = (n / std::size_t(geometry.dims.x)) % std::size_t(geometry.dims.y);
        v[n] = std::int16_t((i + j) % 3);
    }
    const std::string path = (dir / name).string();
    io::writeNrrd(*Volume::fromInt16(geometry, std::move(v)), path);
    return path;
}

// A state with the phantom loaded as the workbench loads it (its built-in labels included).
AppState phantomState(const std::string& spec) {
    LoadTask task;
    task.start(
        spec, [](const std::string& p, const ProgressCallback&) { return io::loadVolume(p); },
        builtInLabels);
    LoadResult r = waitFor(task);
    AppState state;
    installVolume(state, std::move(r.loaded));
    return state;
}

LoadResult loadLabels(const AppState& state, const std::string& path) {
    LoadTask task;
    task.start(path, labelVolumeLoader(state.data.volume));
    return waitFor(task);
}

TEST(LabelVolume, ThePhantomComesWithItsNamedLabelsOnItsGrid) {
    const AppState state = phantomState("phantom:16x16x4");
    const LoadedLabels& labels = state.data.labels;
    ASSERT_TRUE(labels.volume);
    const VolumeGeometry& a = labels.volume->geometry();
    const VolumeGeometry& b = state.data.volume->geometry();
    EXPECT_EQ(a.dims, b.dims);
    EXPECT_EQ(a.spacingMm, b.spacingMm);
    EXPECT_EQ(a.originMm, b.originMm);
    EXPECT_EQ(labels.name, "phantom labels");
    ASSERT_FALSE(labels.present.empty());
    EXPECT_EQ(labels.present.front().label, 0);
    EXPECT_EQ(labels.present.front().name, "air");
    // The CT is io's phantom itself (the sidecar hash of a workbench run stays `focal render`'s).
    EXPECT_EQ(state.data.volume->contentHash(), io::loadVolume("phantom:16x16x4")->contentHash());
    // Any other volume comes without labels.
    EXPECT_FALSE(builtInLabels("/data/ct.nrrd", state.data.volume).volume);
}

TEST(LabelVolume, ALoadedLabelFileBecomesCurrentWithItsValues) {
    test::TempDir dir;
    AppState state = phantomState("phantom:16x16x4");
    const std::string path = writeLabels(dir, "organs.nrrd", state.data.volume->geometry());
    const std::uint64_t version = state.sceneVersion;
    state.lastError = "an older error";
    EXPECT_EQ(applyLabelLoad(state, loadLabels(state, path), state.data.volume.get()), "");
    ASSERT_TRUE(state.data.labels.volume);
    EXPECT_EQ(state.data.labels.name, "organs.nrrd");
    EXPECT_EQ(state.data.labels.path, path);
    ASSERT_EQ(state.data.labels.present.size(), 3u);
    EXPECT_EQ(state.data.labels.present[2].label, 2);
    EXPECT_GT(state.sceneVersion, version);  // the 3D view re-renders with the labels
    EXPECT_TRUE(state.lastError.empty());
    clearLabels(state);
    EXPECT_FALSE(state.data.labels.volume);
    EXPECT_TRUE(state.data.labels.present.empty());
}

TEST(LabelVolume, AFailedLabelLoadNamesTheFileAndKeepsVolumeAndLabels) {
    test::TempDir dir;
    AppState state = phantomState("phantom:16x16x4");
    const VolumePtr volume = state.data.volume;
    const VolumePtr labels = state.data.labels.volume;
    ASSERT_TRUE(labels);
    VolumeGeometry small = volume->geometry();
    small.dims = ivec3(8, 8, 4);
    VolumeGeometry shifted = volume->geometry();
    shifted.spacingMm *= 1.5;
    const std::string missing = (dir / "missing.nrrd").string();
    const std::string wrongDims = writeLabels(dir, "small.nrrd", small);
    const std::string wrongGeometry = writeLabels(dir, "shifted.nrrd", shifted);
    const std::string floats = (dir / "floats.nrrd").string();
    io::writeNrrd(
        *Volume::fromFloat(volume->geometry(), std::vector<float>(volume->voxelCount(), 0.5f)),
        floats);
    const struct {
        std::string path;
        const char* problem;
    } cases[] = {{missing, "missing.nrrd"},
                 {wrongDims, "label grid is 8 x 8 x 4 but the CT is 16 x 16 x 4"},
                 {wrongGeometry, "label geometry differs from the CT"},
                 {floats, "non-integer"}};
    for (const auto& c : cases) {
        const std::string error = applyLabelLoad(state, loadLabels(state, c.path), volume.get());
        EXPECT_NE(error.find(c.path), std::string::npos) << error;
        EXPECT_NE(error.find(c.problem), std::string::npos) << error;
        EXPECT_EQ(state.lastError, error);
        EXPECT_EQ(state.data.volume, volume);
        EXPECT_EQ(state.data.labels.volume, labels) << c.path;
    }
    // A good file that finishes after another volume was installed is not put on it.
    const std::string good = writeLabels(dir, "good.nrrd", volume->geometry());
    LoadResult late = loadLabels(state, good);
    installVolume(state, {airAndTissue(), {}, "other", "/tmp/other", {}});
    const std::string error = applyLabelLoad(state, std::move(late), volume.get());
    EXPECT_NE(error.find("the volume changed"), std::string::npos) << error;
    EXPECT_FALSE(state.data.labels.volume);  // the new volume came without labels
}

TEST(UiScale, ScaleOneOneAndAHalfAndTwo) {
    // Scale 1: points are pixels, no content scale.
    UiScale s = computeUiScale(ivec2(1280, 800), ivec2(1280, 800), 1.0f);
    EXPECT_FLOAT_EQ(s.ui, 1.0f);
    EXPECT_TRUE(s.pointsArePixels());
    EXPECT_EQ(pixelSizeOf(s, dvec2(460.0, 379.0)), ivec2(460, 379));
    EXPECT_EQ(scaledWindowSize(ivec2(1280, 800), s, ivec2(0)), ivec2(1280, 800));
    // 1.5 on X11 / Windows: points are pixels, the UI itself grows, and so does the window.
    s = computeUiScale(ivec2(1280, 800), ivec2(1280, 800), 1.5f);
    EXPECT_FLOAT_EQ(s.ui, 1.5f);
    EXPECT_EQ(pixelSizeOf(s, dvec2(460.0, 379.0)), ivec2(460, 379));
    EXPECT_EQ(pointsFromPixels(s, dvec2(40.0, -10.0)), dvec2(40.0, -10.0));
    EXPECT_EQ(scaledWindowSize(ivec2(1280, 800), s, ivec2(0)), ivec2(1920, 1200));
    EXPECT_EQ(scaledWindowSize(ivec2(1280, 800), s, ivec2(1600, 1000)), ivec2(1600, 1000));
    EXPECT_EQ(logicalWindowSize(ivec2(1920, 1200), s), ivec2(1280, 800));
    // 1.5 where the system scales the framebuffer (Wayland): the UI stays at 1, images render
    // at 1.5 pixels per point, a mouse motion in pixels is 2/3 as many points.
    s = computeUiScale(ivec2(1280, 800), ivec2(1920, 1200), 1.5f);
    EXPECT_FLOAT_EQ(s.ui, 1.0f);
    EXPECT_FALSE(s.pointsArePixels());
    EXPECT_EQ(pixelSizeOf(s, dvec2(460.0, 379.0)), ivec2(690, 569));
    EXPECT_EQ(scaledWindowSize(ivec2(1280, 800), s, ivec2(0)), ivec2(1280, 800));
    // 2 on a Retina display: framebuffer twice the window, content scale 2.
    s = computeUiScale(ivec2(1280, 800), ivec2(2560, 1600), 2.0f);
    EXPECT_FLOAT_EQ(s.ui, 1.0f);
    EXPECT_EQ(s.pixelsPerPoint, dvec2(2.0));
    EXPECT_EQ(pixelSizeOf(s, dvec2(460.0, 379.0)), ivec2(920, 758));
    EXPECT_EQ(pointsFromPixels(s, dvec2(40.0, 0.0)), dvec2(20.0, 0.0));
    // 2 on X11 (Xft.dpi 192), and the same through the override on a scale-1 monitor.
    s = computeUiScale(ivec2(2560, 1600), ivec2(2560, 1600), 2.0f);
    EXPECT_FLOAT_EQ(s.ui, 2.0f);
    EXPECT_EQ(pixelSizeOf(s, dvec2(920.0, 758.0)), ivec2(920, 758));
    s = computeUiScale(ivec2(1280, 800), ivec2(1280, 800), 1.0f, 2.0f);
    EXPECT_FLOAT_EQ(s.ui, 2.0f);
    EXPECT_EQ(scaledWindowSize(ivec2(1280, 800), s, ivec2(2560, 1600)), ivec2(2560, 1600));
    // Below 1 keeps ImGui's sizes; a minimised window (0 x 0) counts as 1 pixel per point.
    EXPECT_FLOAT_EQ(computeUiScale(ivec2(800, 600), ivec2(800, 600), 0.75f).ui, 1.0f);
    EXPECT_EQ(computeUiScale(ivec2(0, 0), ivec2(0, 0), 1.0f).pixelsPerPoint, dvec2(1.0));
}

TEST(UiScale, OverrideIsParsedAndBadValuesAreReported) {
    std::string error;
    EXPECT_FALSE(parseUiScaleOverride(nullptr, error).has_value());
    EXPECT_TRUE(error.empty());
    EXPECT_FALSE(parseUiScaleOverride("", error).has_value());
    EXPECT_EQ(parseUiScaleOverride("2", error), 2.0f);
    EXPECT_EQ(parseUiScaleOverride("1.5", error), 1.5f);
    for (const char* bad : {"two", "2x", "0.1", "9", "nan"}) {
        EXPECT_FALSE(parseUiScaleOverride(bad, error).has_value()) << bad;
        EXPECT_NE(error.find("FOCAL_UI_SCALE"), std::string::npos) << bad;
        EXPECT_NE(error.find(bad), std::string::npos) << bad;
    }
}

}  // namespace
}  // namespace focal::app
