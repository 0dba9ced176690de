// Settings remembered between runs (docs/GUI.md): the XDG path rule, a round trip through the
// file, and a corrupt or half-bad file giving warnings and defaults, never an exception.
// Files only under a TempDir; environment variables restored per scope.
#include "app/core/settings_store.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <fstream>

#include "tests/test_util.h"

namespace focal::app {
namespace {

// Sets an environment variable for one scope.
class ScopedEnv {
public:
    ScopedEnv(const char* name, const char* value) : m_name(name) {
        if (const char* old = std::getenv(name)) {
            m_old = old;
            m_had = true;
        }
        if (value != nullptr) {
            setenv(name, value, 1);
        } else {
            unsetenv(name);
        }
    }
    ~ScopedEnv() {
        if (m_had) {
            setenv(m_name, m_old.c_str(), 1);
        } else {
            unsetenv(m_name);
        }
    }

private:
    const char* m_name;
    std::string m_old;
    bool m_had = false;
};

TEST(SettingsStore, PathFollowsXdgThenHome) {
    {
        ScopedEnv xdg("XDG_CONFIG_HOME", "/cfg");
        EXPECT_EQ(userSettingsPath(), std::filesystem::path("/cfg/focal/settings.json"));
    }
    ScopedEnv xdg("XDG_CONFIG_HOME", "");
    ScopedEnv home("HOME", "/home/u");
    EXPECT_EQ(userSettingsPath(), std::filesystem::path("/home/u/.config/focal/settings.json"));
}

TEST(SettingsStore, RoundTripThroughTheFile) {
    test::TempDir dir;
    const auto path = dir / "focal/settings.json";
    std::vector<std::string> warnings;
    EXPECT_EQ(loadUserSettings(path, warnings).windowWidth, 1280);  // first run: defaults
    EXPECT_TRUE(warnings.empty());
    io::UserSettings u;
    u.windowWidth = 1500;
    u.recentFiles = {"phantom:64x64x16"};
    u.panelsOpen["Transfer functions"] = true;
    u.windowPreset = "bone";
    ASSERT_EQ(saveUserSettings(path, u), "");
    const io::UserSettings back = loadUserSettings(path, warnings);
    EXPECT_TRUE(warnings.empty());
    EXPECT_EQ(back.windowWidth, 1500);
    EXPECT_EQ(back.recentFiles, u.recentFiles);
    EXPECT_TRUE(back.panelsOpen.at("Transfer functions"));
    EXPECT_EQ(back.windowPreset, "bone");
}

TEST(SettingsStore, CorruptFileGivesAWarningAndDefaults) {
    test::TempDir dir;
    const auto path = dir / "settings.json";
    for (const char* text : {"{\"window_width\": 12", "\x01\x02garbage", "[]", ""}) {
        std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
        std::vector<std::string> warnings;
        const io::UserSettings u = loadUserSettings(path, warnings);
        EXPECT_EQ(u.windowWidth, 1280) << text;
        EXPECT_TRUE(u.recentFiles.empty());
        ASSERT_EQ(warnings.size(), 1u) << text;
        EXPECT_NE(warnings[0].find("settings.json"), std::string::npos);
    }
    // A directory where the file should be: a warning, not an exception.
    std::filesystem::create_directories(dir / "d.json");
    std::vector<std::string> warnings;
    EXPECT_EQ(loadUserSettings(dir / "d.json", warnings).windowHeight, 800);
    EXPECT_EQ(warnings.size(), 1u);
}

}  // namespace
}  // namespace focal::app
