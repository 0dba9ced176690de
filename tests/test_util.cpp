// Test helpers (see the header).
// The temp directory name carries the pid and the test name, so parallel ctest runs never collide.
// METHOD: none.
#include "tests/test_util.h"

#include <unistd.h>

#include <cstdlib>
#include <system_error>

namespace focal::test {

TempDir::TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "focal";
    for (char& c : name) {
        if (c == '/') {
            c = '_';
        }
    }
    m_path = std::filesystem::temp_directory_path() /
             ("focal-test-" + std::to_string(getpid()) + "-" + name);
    std::filesystem::remove_all(m_path);
    std::filesystem::create_directories(m_path);
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(m_path, ec);
}

std::optional<std::filesystem::path> dataDir() {
    std::filesystem::path dir;
    if (const char* env = std::getenv("FOCAL_DATA_DIR"); env != nullptr && *env != '\0') {
        dir = env;
    } else {
        dir = FOCAL_DEFAULT_DATA_DIR;
    }
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
        return std::nullopt;
    }
    return dir;
}

}  // namespace focal::test
