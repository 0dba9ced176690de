// Terminal progress bar and process statistics for the headless subcommands.
// The bar is drawn only on a TTY so that logs and tests see clean stderr.
// METHOD: none.
#include "app/cli/cli_common.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>

namespace focal::cli {

ProgressCallback terminalProgress() {
    if (isatty(STDERR_FILENO) == 0) {
        return {};
    }
    struct State {
        std::chrono::steady_clock::time_point last{};
        std::string stage;
    };
    auto state = std::make_shared<State>();
    return [state](double fraction, const std::string& stage) {
        const auto now = std::chrono::steady_clock::now();
        if (stage == state->stage && fraction < 1.0 &&
            now - state->last < std::chrono::milliseconds(100)) {
            return true;
        }
        state->last = now;
        state->stage = stage;
        const int width = 30;
        const int filled = static_cast<int>(fraction * width + 0.5);
        std::fprintf(stderr, "\r%-24.24s [%.*s%*s] %3d%%", stage.c_str(), filled,
                     "##############################", width - filled, "",
                     static_cast<int>(fraction * 100.0 + 0.5));
        if (fraction >= 1.0) {
            std::fprintf(stderr, "\n");
        }
        std::fflush(stderr);
        return true;
    };
}

double peakRssMiB() {
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        if (key == "VmHWM:") {
            double kib = 0.0;
            status >> kib;
            return kib / 1024.0;
        }
        std::string rest;
        std::getline(status, rest);
    }
    return 0.0;
}

}  // namespace focal::cli
