// Golden-image comparison of the golden and paper-figure tests (issue 4 and 5 "Tests"): a 128^2
// float image against tests/golden/<name>.pfm within RMSE 2e-3 and max error 0.1 per channel;
// FOCAL_UPDATE_GOLDEN=1 rewrites the file instead (to be looked at before committing).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "io/image_io.h"
#include "renderer/core/image.h"

namespace focal::test {

inline void compareWithGolden(const Image& img, const std::string& name) {
    const std::filesystem::path file =
        std::filesystem::path(FOCAL_SOURCE_DIR) / "tests" / "golden" / (name + ".pfm");
    const char* update = std::getenv("FOCAL_UPDATE_GOLDEN");
    if (update != nullptr && std::string(update) == "1") {
        io::writePfm(file, img, io::PfmChannels::Rgb);
        GTEST_SKIP() << "golden image rewritten: " << file << " (look at it before committing)";
    }
    ASSERT_TRUE(std::filesystem::exists(file))
        << file << " missing: run with FOCAL_UPDATE_GOLDEN=1";
    const Image ref = io::readPfm(file);
    ASSERT_EQ(ref.width(), img.width());
    ASSERT_EQ(ref.height(), img.height());
    double se = 0.0, maxAbs = 0.0;
    for (std::size_t i = 0; i < img.pixels().size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            const double d = static_cast<double>(img.pixels()[i][c]) - ref.pixels()[i][c];
            se += d * d;
            maxAbs = std::max(maxAbs, std::abs(d));
        }
    }
    const double rmse = std::sqrt(se / static_cast<double>(img.pixels().size() * 3));
    EXPECT_LE(rmse, 2e-3) << name;
    EXPECT_LE(maxAbs, 0.1) << name;
}

}  // namespace focal::test
