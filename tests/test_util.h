// Test helpers: a per-test temporary directory (removed afterwards) and the real-data directory
// with a loud skip when it is absent. No test writes outside its own temp directory.
// METHOD: none.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>

namespace focal::test {

// A fresh directory under the system temp dir, unique to this process and test; removed by the
// destructor.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return m_path; }
    std::filesystem::path operator/(const std::string& name) const { return m_path / name; }

private:
    std::filesystem::path m_path;
};

// $FOCAL_DATA_DIR, else the configured default (../shared/data beside the source tree), if it
// exists.
std::optional<std::filesystem::path> dataDir();

}  // namespace focal::test

// Skips the test (reported by ctest as skipped, never passed) when ../shared/data is absent.
#define FOCAL_REQUIRE_DATA(var)                                                                  \
    const auto var##_opt = ::focal::test::dataDir();                                             \
    if (!var##_opt) {                                                                            \
        GTEST_SKIP() << "SKIPPED LOUDLY: real CT data not found (set FOCAL_DATA_DIR or provide " \
                        "../shared/data)";                                                       \
    }                                                                                            \
    const std::filesystem::path var = *var##_opt
