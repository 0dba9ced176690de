// `focal compare` end to end on a small phantom: every output file is written, identical presets
// give zero error (PSNR null), a coarser step gives a positive error, and the side-by-side image
// is three images wide. METHOD §4 metrics.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "io/image_io.h"
#include "tests/test_util.h"

namespace focal::cli {
namespace {

std::string slurp(const std::filesystem::path& p) {
    std::ifstream f(p);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

// The number after "key": in the metrics JSON (or NaN when it is null / absent).
double field(const std::string& json, const std::string& key) {
    const auto at = json.find("\"" + key + "\": ");
    if (at == std::string::npos) {
        return std::nan("");
    }
    const std::string rest = json.substr(at + key.size() + 4);
    if (rest.rfind("null", 0) == 0) {
        return std::nan("");
    }
    return std::stod(rest);
}

TEST(CompareCommand, WritesImagesDifferenceAndMetrics) {
    test::TempDir dir;
    const auto preset = dir / "a.json";
    std::ofstream(preset) << R"({"version": 1, "image": {"width": 24, "height": 20},
        "camera": {"placement": "fit"}, "sampling": {"step_mm": 2.0, "jitter": false},
        "context": {"mode": "dvr", "tf": "ct-bone"}, "focal": {"enabled": false}})";
    const auto same = dir / "same";
    ASSERT_EQ(runHeadless({"compare", preset.string(), preset.string(), "--volume",
                           "phantom:32x32x8", "--out", same.string(), "--repeat", "1"}),
              0);
    for (const char* f : {"a.png", "b.png", "a.pfm", "b.pfm", "diff.pfm", "diff.png",
                          "side_by_side.png", "metrics.json"}) {
        EXPECT_TRUE(std::filesystem::exists(same / f)) << f;
    }
    const std::string m = slurp(same / "metrics.json");
    EXPECT_GT(field(m, "covered_pixels"), 0.0) << m;
    EXPECT_EQ(field(m, "rmse"), 0.0) << m;
    EXPECT_EQ(field(m, "max_abs"), 0.0);
    EXPECT_TRUE(std::isnan(field(m, "psnr_db")));  // +inf is written as null
    EXPECT_NEAR(field(m, "ssim"), 1.0, 1e-12);
    const io::Rgba8Image side = io::readPng(same / "side_by_side.png");
    EXPECT_EQ(side.width, 72);
    EXPECT_EQ(side.height, 20);
    const Image a = io::readPfm(same / "a.pfm");
    EXPECT_EQ(a.width(), 24);

    const auto diff = dir / "diff";
    ASSERT_EQ(runHeadless({"compare", preset.string(), preset.string(), "--volume",
                           "phantom:32x32x8", "--out", diff.string(), "--repeat", "1", "--set-b",
                           "sampling.step_mm=8", "--size", "16x16"}),
              0);
    const std::string d = slurp(diff / "metrics.json");
    EXPECT_GT(field(d, "rmse"), 0.0) << d;
    EXPECT_GE(field(d, "max_abs"), field(d, "rmse"));
    EXPECT_EQ(field(d, "width"), 16.0);
    EXPECT_LT(field(d, "ssim"), 1.0);  // 16 x 16 holds an 11 x 11 window
}

}  // namespace
}  // namespace focal::cli
