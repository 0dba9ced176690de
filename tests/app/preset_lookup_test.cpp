// Preset lookup by name: the installed presets beside the executable (a moved prefix included),
// the source tree's only from the build tree, paths left alone, and the unknown-name message.
// METHOD: none (docs/DEVELOPING.md, "Install and package").
#include "app/core/preset_lookup.h"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "app/cli/commands.h"
#include "tests/test_util.h"

namespace focal::app {
namespace {
namespace fs = std::filesystem;

void touch(const fs::path& file) {
    fs::create_directories(file.parent_path());
    std::ofstream(file) << "{}\n";
}

const PresetLayout kInstalledOnly{"../share/focal/presets", "", ""};

TEST(PresetLookup, InstalledPresetsAreFoundBesideTheExecutable) {
    test::TempDir tmp;
    touch(tmp / "prefix/share/focal/presets/liver-dvr.json");
    const auto dirs = presetSearchDirs(tmp / "prefix/bin/focal", kInstalledOnly);
    ASSERT_EQ(dirs.size(), 1u);
    EXPECT_EQ(dirs[0], tmp / "prefix/share/focal/presets");
    EXPECT_EQ(resolvePreset("liver-dvr", dirs), tmp / "prefix/share/focal/presets/liver-dvr.json");
}

TEST(PresetLookup, AMovedPrefixFindsItsOwnPresets) {
    test::TempDir tmp;
    touch(tmp / "a/share/focal/presets/liver-dvr.json");
    fs::rename(tmp / "a", tmp / "b");
    const auto dirs = presetSearchDirs(tmp / "b/bin/focal", kInstalledOnly);
    EXPECT_EQ(resolvePreset("liver-dvr", dirs), tmp / "b/share/focal/presets/liver-dvr.json");
}

TEST(PresetLookup, SourcePresetsAreSearchedOnlyFromTheBuildTree) {
    test::TempDir tmp;
    fs::create_directories(tmp / "build/app");
    const PresetLayout layout{"../share/focal/presets", tmp / "build", tmp / "src/presets"};
    const auto fromBuild = presetSearchDirs(tmp / "build/app/focal", layout);
    ASSERT_EQ(fromBuild.size(), 2u);
    EXPECT_EQ(fromBuild[1], tmp / "src/presets");
    const auto installed = presetSearchDirs(tmp / "prefix/bin/focal", layout);
    ASSERT_EQ(installed.size(), 1u);
    EXPECT_EQ(installed[0], tmp / "prefix/share/focal/presets");
    // A folder that only starts like the build folder is not inside it.
    EXPECT_EQ(presetSearchDirs(tmp / "build-other/app/focal", layout).size(), 1u);
}

TEST(PresetLookup, InstalledPresetsComeBeforeTheSourceTree) {
    test::TempDir tmp;
    touch(tmp / "build/share/focal/presets/liver-dvr.json");
    touch(tmp / "src/presets/liver-dvr.json");
    touch(tmp / "src/presets/liver-iso.json");
    const PresetLayout layout{"../share/focal/presets", tmp / "build", tmp / "src/presets"};
    const auto dirs = presetSearchDirs(tmp / "build/bin/focal", layout);
    EXPECT_EQ(resolvePreset("liver-dvr", dirs), tmp / "build/share/focal/presets/liver-dvr.json");
    EXPECT_EQ(resolvePreset("liver-iso", dirs), tmp / "src/presets/liver-iso.json");
}

TEST(PresetLookup, PathsAreReadAsGiven) {
    const std::vector<fs::path> none;
    EXPECT_TRUE(isPresetName("liver-dvr"));
    EXPECT_FALSE(isPresetName(""));
    for (const std::string path : {"presets/liver-dvr.json", "liver-dvr.json", "./liver-dvr",
                                   "/abs/liver-dvr", "shot.session.json"}) {
        EXPECT_FALSE(isPresetName(path)) << path;
        EXPECT_EQ(resolvePreset(path, none), fs::path(path));
    }
}

TEST(PresetLookup, AnUnknownNameListsTheFoldersSearchedAndTheNamesAvailable) {
    test::TempDir tmp;
    touch(tmp / "one/liver-dvr.json");
    touch(tmp / "one/liver-iso.json");
    touch(tmp / "one/notes.txt");
    try {
        resolvePreset("liver-dvrr", {tmp / "one", tmp / "two"});
        FAIL() << "an unknown name must throw";
    } catch (const std::invalid_argument& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'liver-dvrr'"), std::string::npos) << m;
        EXPECT_NE(m.find((tmp / "one").string() + ","), std::string::npos) << m;
        EXPECT_NE(m.find((tmp / "two").string() + " (missing)"), std::string::npos) << m;
        EXPECT_NE(m.find("available: liver-dvr, liver-iso ("), std::string::npos) << m;
    }
}

TEST(PresetLookup, ThisBuildTreeFindsTheSourcePresetsByName) {
    const fs::path file = resolvePreset("liver-dvr");
    EXPECT_TRUE(fs::is_regular_file(file)) << file;
    EXPECT_EQ(file.filename(), "liver-dvr.json");
}

TEST(PresetLookup, RenderTakesAPresetName) {
    test::TempDir tmp;
    const fs::path png = tmp / "x.png";
    EXPECT_EQ(
        cli::runHeadless({"render", "phantom:24x24x12", "--preset", "liver-dvr", "--size", "16x16",
                          "--out", png.string(), "--stats", (tmp / "s.json").string()}),
        0);
    EXPECT_TRUE(fs::is_regular_file(png));
    EXPECT_THROW(cli::runHeadless({"render", "phantom:24x24x12", "--preset", "no-such-preset",
                                   "--size", "16x16", "--out", png.string()}),
                 std::invalid_argument);
}

}  // namespace
}  // namespace focal::app
