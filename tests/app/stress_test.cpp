// `focal stress` machinery: scenes are deterministic, the checker finds a planted NaN, the
// reproducer round trip (preset + NRRD + case.txt, NaN voxels re-planted) fails again, and a
// regression scene the search found (skipping on vs off differ). METHOD §4, §7, §8.
// Choices: scenes at --size 16 so the test stays fast under ASan + UBSan.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/cli/stress_scenes.h"
#include "io/preset_io.h"
#include "tests/app/stress_1707_volume.h"
#include "tests/test_util.h"

namespace focal::cli {
namespace {

bool anyFailureContains(const StressCheck& c, const std::string& what) {
    for (const std::string& f : c.failures) {
        if (f.find(what) != std::string::npos) {
            return true;
        }
    }
    return false;
}

std::size_t namedIndexOf(const std::string& caseName) {
    for (std::size_t i = 0; i < namedSceneCount(); ++i) {
        if (makeNamedScene(i, 16).name.find("/" + caseName + "/") != std::string::npos) {
            return i;
        }
    }
    ADD_FAILURE() << "no named case " << caseName;
    return 0;
}

TEST(StressScenes, SameSeedAndIndexGiveTheSameScene) {
    for (std::uint64_t i : {0u, 7u, 123u}) {
        const StressScene a = makeRandomScene(42, i, 16);
        const StressScene b = makeRandomScene(42, i, 16);
        EXPECT_EQ(io::presetToJson(a.preset), io::presetToJson(b.preset));
        EXPECT_EQ(a.volume->contentHash(), b.volume->contentHash());
        EXPECT_EQ(a.nonFinite.size(), b.nonFinite.size());
    }
    EXPECT_NE(io::presetToJson(makeRandomScene(42, 0, 16).preset),
              io::presetToJson(makeRandomScene(42, 1, 16).preset));
    EXPECT_EQ(makeSceneByName("random/42/7", 16).name, "random/42/7");
}

TEST(StressScenes, NamedListCoversEveryModePair) {
    ASSERT_GE(namedSceneCount(), 15u);
    bool seen[5][3] = {};
    for (std::size_t i = 0; i < 15; ++i) {
        const RenderSettings& s = makeNamedScene(i, 16).preset.settings;
        seen[static_cast<int>(s.context.mode)][static_cast<int>(s.focal.mode)] = true;
    }
    for (auto& row : seen) {
        for (bool b : row) {
            EXPECT_TRUE(b);
        }
    }
}

TEST(StressChecker, PassesTheBaselineAndFindsAPlantedNaN) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 8);
    StressChecker checker(8);
    StressScene sc = makeNamedScene(0, 16);
    const StressCheck clean = checker.check(sc);
    EXPECT_TRUE(clean.ok()) << (clean.failures.empty() ? "" : clean.failures.front());
    EXPECT_GT(clean.pixelsChecked, 0u);
    sc.injectPixel = 3;
    const StressCheck dirty = checker.check(sc);
    EXPECT_FALSE(dirty.ok());
    EXPECT_TRUE(anyFailureContains(dirty, "non-finite"));
    EXPECT_TRUE(anyFailureContains(dirty, "differ"));  // the other renders have no NaN there
}

TEST(StressReproducer, InjectedFaultFailsAgainWhenReplayed) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 8);
    StressChecker checker(8);
    StressScene sc = makeNamedScene(1, 16);
    sc.injectPixel = 0;
    const StressCheck first = checker.check(sc);
    ASSERT_FALSE(first.ok());
    test::TempDir tmp;
    writeReproducer(sc, first, tmp / "case");
    const StressScene back = loadReproducer(tmp / "case");
    EXPECT_EQ(back.name, sc.name);
    EXPECT_EQ(back.injectPixel, 0);
    EXPECT_EQ(io::presetToJson(back.preset), io::presetToJson(sc.preset));
    const StressCheck again = checker.check(back);
    EXPECT_FALSE(again.ok());
    EXPECT_TRUE(anyFailureContains(again, "non-finite"));
}

TEST(StressReproducer, NonFiniteVoxelsSurviveTheLoaderPolicy) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 8);
    const StressScene sc = makeNamedScene(namedIndexOf("nan-inf-voxels"), 16);
    ASSERT_FALSE(sc.nonFinite.empty());
    test::TempDir tmp;
    writeReproducer(sc, StressCheck{}, tmp / "case");
    const StressScene back = loadReproducer(tmp / "case");
    ASSERT_EQ(back.volume->voxelCount(), sc.volume->voxelCount());
    for (const auto& [index, value] : sc.nonFinite) {
        const float v = back.volume->valueAt(index);
        EXPECT_TRUE(std::isnan(value) ? std::isnan(v) : v == value) << index;
    }
    for (std::size_t i = 0; i < sc.volume->voxelCount(); ++i) {
        const float a = sc.volume->valueAt(i);
        const float b = back.volume->valueAt(i);
        ASSERT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << i;
    }
    StressChecker checker(8);
    const StressCheck c = checker.check(back);
    EXPECT_TRUE(c.ok()) << (c.failures.empty() ? "" : c.failures.front());
}

TEST(StressReproducer, OneSliceVolumeReplaysFromTheRawCopy) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 8);
    StressScene sc = makeNamedScene(namedIndexOf("one-slice"), 16);
    ASSERT_EQ(sc.volume->dims().z, 1);
    sc.injectPixel = 1;
    StressChecker checker(8);
    const StressCheck first = checker.check(sc);
    ASSERT_FALSE(first.ok());
    test::TempDir tmp;
    writeReproducer(sc, first, tmp / "case");
    const StressScene back = loadReproducer(tmp / "case");  // io refuses one slice as 2-D
    EXPECT_EQ(back.volume->contentHash(), sc.volume->contentHash());
    EXPECT_FALSE(checker.check(back).ok());
}

TEST(StressSearch, FirstRandomScenesPass) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 8);
    StressChecker checker(8);
    for (std::uint64_t i = 0; i < 40; ++i) {
        const StressScene sc = makeRandomScene(3, i, 16);
        const StressCheck c = checker.check(sc);
        EXPECT_TRUE(c.ok()) << sc.name << ": " << (c.failures.empty() ? "" : c.failures.front());
    }
}

// Found by `focal stress --seed 1 --count 2000` (scene random/1/1707): a focal cylinder containing
// the volume and the eye, a 1x1 orthographic image, boundary context: the centre ray was empty
// with skipping on and coloured with skipping off (METHOD §7 promises the same bits). Replayed from
// its frozen reproducer (tests/stress/random-1-1707 and its voxels in stress_1707_volume.h,
// written by writeReproducer), so a change of the scene generator cannot swap the scene;
// FOCAL_UPDATE_REPRODUCERS=1 rewrites both.
TEST(StressRegression, Random1707SkippingOnAndOffAgree) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 8);
    StressChecker checker(8);
    const std::filesystem::path frozen =
        std::filesystem::path(FOCAL_SOURCE_DIR) / "tests" / "stress" / "random-1-1707";
    test::TempDir tmp;
    const std::filesystem::path dir = tmp.path() / "random-1-1707";
    const char* update = std::getenv("FOCAL_UPDATE_REPRODUCERS");
    if (update != nullptr && std::string(update) == "1") {
        const StressScene generated = makeRandomScene(1, 1707, 32);
        writeReproducer(generated, checker.check(generated), dir);
        std::filesystem::create_directories(frozen);
        for (const char* f : {"case.txt", "preset.json"}) {
            std::filesystem::copy_file(dir / f, frozen / f,
                                       std::filesystem::copy_options::overwrite_existing);
        }
        const std::string cmd =
            std::string("python3 ") + FOCAL_SOURCE_DIR + "/scripts/embed_bytes.py " +
            FOCAL_SOURCE_DIR +
            "/tests/app/stress_1707_volume.h focal::cli::frozen1707 "
            "kVolumeNrrd=" +
            (dir / "volume.nrrd").string() + " kVolumeRaw=" + (dir / "volume.raw").string() +
            " && clang-format -i " + FOCAL_SOURCE_DIR + "/tests/app/stress_1707_volume.h";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        GTEST_SKIP() << "reproducer rewritten: " << frozen << " and tests/app/stress_1707_volume.h";
    }
    ASSERT_TRUE(std::filesystem::exists(frozen / "case.txt")) << frozen << " missing";
    std::filesystem::create_directories(dir);
    for (const char* f : {"case.txt", "preset.json"}) {
        std::filesystem::copy_file(frozen / f, dir / f);
    }
    auto write = [&](const char* name, const unsigned char* data, std::size_t size) {
        std::ofstream out(dir / name, std::ios::binary);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
        ASSERT_TRUE(out.good()) << name;
    };
    write("volume.nrrd", frozen1707::kVolumeNrrd, sizeof frozen1707::kVolumeNrrd);
    write("volume.raw", frozen1707::kVolumeRaw, sizeof frozen1707::kVolumeRaw);
    const StressScene sc = loadReproducer(dir);
    const StressCheck c = checker.check(sc);
    EXPECT_TRUE(c.ok()) << sc.name << ": " << (c.failures.empty() ? "" : c.failures.front());
}

}  // namespace
}  // namespace focal::cli
