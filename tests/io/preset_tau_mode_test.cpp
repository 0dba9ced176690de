// Presets and the automatic tau: `features.tau_mode: auto` with its k survives a round trip, and
// a wrong mode is an error naming the field and the values it takes. docs/FEATURES.md
// ("Automatic tau"), presets/README.md.
#include <gtest/gtest.h>

#include <string>

#include "io/io_error.h"
#include "io/preset_io.h"

namespace focal::test {
namespace {

TEST(PresetTauMode, AutoWithItsKRoundTrips) {
    io::Preset p;
    p.features.tauMode = TauMode::Auto;
    p.features.tau = 3.5;
    p.features.hysteresis = true;
    p.features.tauLow = 1.5;
    const io::PresetLoad back = io::parsePreset(io::presetToJson(p), "p.json");
    EXPECT_EQ(back.preset.features.tauMode, TauMode::Auto);
    EXPECT_EQ(back.preset.features.tau, 3.5);
    EXPECT_EQ(back.preset.features.tauLow, 1.5);
    EXPECT_NE(io::presetToJson(p).find("\"tau_mode\": \"auto\""), std::string::npos);
}

TEST(PresetTauMode, AutoWithTheDefaultKAcceptsATauLow) {
    const io::PresetLoad p = io::parsePreset(
        R"({"version": 1, "features": {"tau_mode": "auto", "hysteresis": true, "tau_low": 2}})",
        "p.json");
    EXPECT_EQ(p.preset.features.tauMode, TauMode::Auto);
    EXPECT_EQ(p.preset.features.tau, 0.0);
}

TEST(PresetTauMode, AWrongModeNamesTheFieldAndTheValues) {
    try {
        io::parsePreset(R"({"version": 1, "features": {"tau_mode": "automatic"}})", "p.json");
        FAIL() << "no error";
    } catch (const io::IoError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("features.tau_mode"), std::string::npos) << m;
        EXPECT_NE(m.find("auto"), std::string::npos) << m;
        EXPECT_NE(m.find("automatic"), std::string::npos) << m;
    }
}

}  // namespace
}  // namespace focal::test
