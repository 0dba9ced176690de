// Golden-image comparison of the golden and paper-figure tests: a 128^2 float image against
// tests/golden/<name>.pfm, premultiplied RGBA, bit for bit unless the caller states a tolerance
// (the CPU renderer is deterministic for one binary: METHOD §8). FOCAL_UPDATE_GOLDEN=1 rewrites it.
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

// maxAbs: the largest |difference| allowed in any channel, alpha included (0: identical bits).
inline void compareWithGolden(const Image& img, const std::string& name, float maxAbs = 0.0f) {
    const std::filesystem::path file =
        std::filesystem::path(FOCAL_SOURCE_DIR) / "tests" / "golden" / (name + ".pfm");
    const char* update = std::getenv("FOCAL_UPDATE_GOLDEN");
    if (update != nullptr && std::string(update) == "1") {
        io::writePfm(file, img, io::PfmChannels::Rgba);
        GTEST_SKIP() << "golden image rewritten: " << file << " (look at it before committing)";
    }
    ASSERT_TRUE(std::filesystem::exists(file))
        << file << " missing: run with FOCAL_UPDATE_GOLDEN=1";
    const Image ref = io::readPfm(file);
    ASSERT_EQ(ref.width(), img.width());
    ASSERT_EQ(ref.height(), img.height());
    double worst = 0.0;
    std::size_t differing = 0;
    for (std::size_t i = 0; i < img.pixels().size(); ++i) {
        bool differs = false;
        for (int c = 0; c < 4; ++c) {
            const float a = img.pixels()[i][c];
            const float b = ref.pixels()[i][c];
            const double d = std::fabs(static_cast<double>(a) - static_cast<double>(b));
            worst = std::max(worst, std::isfinite(d) ? d : 1e30);
            differs = differs || !(a == b);
        }
        differing += differs ? 1 : 0;
    }
    if (maxAbs == 0.0f) {
        EXPECT_EQ(differing, 0u) << name << ": " << differing
                                 << " pixels differ from the golden, the largest by " << worst;
    } else {
        EXPECT_LE(worst, static_cast<double>(maxAbs))
            << name << ": " << differing << " pixels differ";
    }
}

}  // namespace focal::test
