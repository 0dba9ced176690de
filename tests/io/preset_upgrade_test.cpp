// Schema upgrades: the runner applies each step from the file's version up to the newest, once
// and in order; newer, missing and malformed versions are refused; the steps match kPresetVersion.
// METHOD: none (presets/README.md, version).
#include "io/preset_upgrade.h"

#include <gtest/gtest.h>

#include <array>

#include "io/io_error.h"
#include "io/preset_io.h"

namespace focal::io::detail {
namespace {

// Test steps: each records its version in "trace" and renames a key, as a real step would.
void v1ToV2(nlohmann::ordered_json& d) {
    d["trace"].push_back(1);
    if (d.contains("colour")) {
        d["color"] = d["colour"];
        d.erase("colour");
    }
}
void v2ToV3(nlohmann::ordered_json& d) {
    d["trace"].push_back(2);
}
constexpr std::array<SchemaStep, 2> kTestSteps{&v1ToV2, &v2ToV3};

std::string upgradeError(const std::string& text) {
    auto d = nlohmann::ordered_json::parse(text);
    try {
        upgradeSchema(d, "u.json", kTestSteps);
    } catch (const IoError& e) {
        return e.what();
    }
    return "";
}

TEST(PresetUpgrade, AVersionOneDocumentRunsEveryStepInOrder) {
    auto d = nlohmann::ordered_json::parse(R"({"version": 1, "colour": 5})");
    upgradeSchema(d, "u.json", kTestSteps);
    EXPECT_EQ(d["version"], 3);
    EXPECT_EQ(d["trace"], nlohmann::ordered_json::parse("[1, 2]"));
    EXPECT_FALSE(d.contains("colour"));
    EXPECT_EQ(d["color"], 5);
}

TEST(PresetUpgrade, ALaterDocumentRunsOnlyTheStepsAfterItsVersion) {
    auto d = nlohmann::ordered_json::parse(R"({"version": 2, "colour": 5})");
    upgradeSchema(d, "u.json", kTestSteps);
    EXPECT_EQ(d["version"], 3);
    EXPECT_EQ(d["trace"], nlohmann::ordered_json::parse("[2]"));
    EXPECT_EQ(d["colour"], 5);  // the v1 -> v2 rename did not run
}

TEST(PresetUpgrade, TheNewestVersionIsLeftAsItIs) {
    auto d = nlohmann::ordered_json::parse(R"({"version": 3, "colour": 5})");
    const auto before = d;
    upgradeSchema(d, "u.json", kTestSteps);
    EXPECT_EQ(d, before);
}

TEST(PresetUpgrade, ANewerVersionIsRefusedNamingFileAndVersion) {
    EXPECT_EQ(upgradeError(R"({"version": 4})"),
              "u.json: version: 4 is newer than this build reads (up to 3); open it with a newer "
              "focal");
}

TEST(PresetUpgrade, MissingOrMalformedVersionsAreRefused) {
    EXPECT_EQ(upgradeError(R"({"name": "x"})"),
              "u.json: version: missing (expected an integer from 1 to 3)");
    EXPECT_EQ(upgradeError(R"({"version": 0})"),
              "u.json: version: expected an integer from 1 to 3, got 0");
    EXPECT_EQ(upgradeError(R"({"version": 1.5})"),
              "u.json: version: expected an integer from 1 to 3, got 1.5");
}

// Raising kPresetVersion without its step would make every older file unreadable.
TEST(PresetUpgrade, EveryVersionHasItsStep) {
    EXPECT_EQ(presetUpgradeSteps().size() + 1, static_cast<std::size_t>(kPresetVersion));
    for (const SchemaStep step : presetUpgradeSteps()) {
        EXPECT_NE(step, nullptr);
    }
}

}  // namespace
}  // namespace focal::io::detail
