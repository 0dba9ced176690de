// `focal stress --seed S --count N [--size S] [--inject-nan] [--out DIR] | --replay DIR`: runs the
// named adversarial scenes and N seeded random ones through the checker (METHOD §4, §7, §8).
// Exit codes: 0 every scene passed, 3 a failure was found (its reproducer is under --out).
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "app/cli/command_options.h"
#include "app/cli/stress_scenes.h"

namespace focal::cli {
namespace {

constexpr int kFailureExit = 3;

// The scene being checked, for the crash handler (a crash cannot be caught, but it can be named).
char g_currentCase[256] = "";

extern "C" void stressCrashHandler(int sig) {
    const char prefix[] = "\nfocal stress: crashed (signal) in scene ";
    ssize_t ignored = write(2, prefix, sizeof prefix - 1);
    ignored = write(2, g_currentCase, std::strlen(g_currentCase));
    const char hint[] = " (rerun it alone with --case)\n";
    ignored = write(2, hint, sizeof hint - 1);
    (void)ignored;
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void setCurrent(const std::string& name) {
    std::snprintf(g_currentCase, sizeof g_currentCase, "%s", name.c_str());
}

std::string dirName(std::string name) {
    std::replace(name.begin(), name.end(), '/', '_');
    return name;
}

void printFailures(const StressCheck& c) {
    for (const std::string& f : c.failures) {
        std::printf("    %s\n", f.c_str());
    }
}

int runReplay(const StressOptions& o, StressChecker& checker) {
    namespace fs = std::filesystem;
    std::vector<fs::path> dirs;
    const fs::path root(o.replay);
    if (fs::exists(root / "preset.json")) {
        dirs.push_back(root);
    } else if (fs::is_directory(root)) {
        for (const auto& e : fs::directory_iterator(root)) {
            if (e.is_directory() && fs::exists(e.path() / "preset.json")) {
                dirs.push_back(e.path());
            }
        }
        std::sort(dirs.begin(), dirs.end());
    }
    if (dirs.empty()) {
        throw std::invalid_argument(
            "--replay: no reproducer (preset.json + volume.nrrd + "
            "case.txt) in '" +
            o.replay + "'");
    }
    int failed = 0;
    for (const fs::path& d : dirs) {
        const StressScene sc = loadReproducer(d);
        setCurrent(sc.name);
        const StressCheck c = checker.check(sc);
        std::printf("replay %s (%s): %s\n", d.string().c_str(), sc.name.c_str(),
                    c.ok() ? "passes" : "FAILS");
        printFailures(c);
        failed += c.ok() ? 0 : 1;
    }
    std::printf("replayed %zu reproducer(s), %d fail\n", dirs.size(), failed);
    return failed > 0 ? kFailureExit : 0;
}

}  // namespace

int runStress(const StressOptions& o) {
    for (int sig : {SIGSEGV, SIGFPE, SIGILL, SIGABRT, SIGBUS}) {
        std::signal(sig, stressCrashHandler);
    }
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                static_cast<std::size_t>(std::max(1, o.threads)));
    StressChecker checker(std::max(1, o.threads));
    if (!o.replay.empty()) {
        return runReplay(o, checker);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t named = o.caseName.empty() && !o.noNamed ? namedSceneCount() : 0;
    const auto random = static_cast<std::uint64_t>(o.caseName.empty() ? std::max(0LL, o.count) : 0);
    const std::uint64_t total = o.caseName.empty() ? named + random : 1;
    std::uint64_t failures = 0;
    std::uint64_t pixels = 0;
    std::uint64_t renders = 0;
    for (std::uint64_t i = 0; i < total; ++i) {
        StressScene sc;
        try {
            sc = !o.caseName.empty() ? makeSceneByName(o.caseName, o.size)
                 : i < named         ? makeNamedScene(static_cast<std::size_t>(i), o.size)
                                     : makeRandomScene(o.seed, i - named, o.size);
        } catch (const std::exception& e) {
            if (!o.caseName.empty()) {
                throw;  // a bad --case
            }
            // The generator made a scene its own preset round trip refuses: a bug to report.
            ++failures;
            std::printf("FAIL scene %llu: generator: %s\n", static_cast<unsigned long long>(i),
                        e.what());
            continue;
        }
        if (o.injectNan && i == 0) {
            const auto w = static_cast<long long>(sc.preset.image.width);
            const auto h = static_cast<long long>(sc.preset.image.height);
            sc.injectPixel = (h / 2) * w + w / 2;
            std::printf("inject-nan: planting NaN in pixel %lld of %s\n", sc.injectPixel,
                        sc.name.c_str());
        }
        setCurrent(sc.name);
        const StressCheck c = checker.check(sc);
        pixels += c.pixelsChecked;
        renders += c.renders;
        if ((i + 1) % 1000 == 0) {
            std::fprintf(stderr, "focal stress: %llu / %llu scenes, %llu failing\n",
                         static_cast<unsigned long long>(i + 1),
                         static_cast<unsigned long long>(total),
                         static_cast<unsigned long long>(failures));
        }
        if (c.ok()) {
            continue;
        }
        ++failures;
        std::printf("FAIL %s\n", sc.name.c_str());
        printFailures(c);
        if (!o.out.empty()) {
            const std::filesystem::path dir = std::filesystem::path(o.out) / dirName(sc.name);
            try {
                writeReproducer(sc, c, dir);
                const StressCheck again = checker.check(loadReproducer(dir));
                std::printf("    reproducer: %s (replayed: %s)\n", dir.string().c_str(),
                            again.ok() ? "passes, NOT reproduced" : "fails again");
            } catch (const std::exception& e) {
                std::printf("    reproducer: %s could not be written or read back: %s\n",
                            dir.string().c_str(), e.what());
            }
        }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "focal stress: seed %llu, size %d, %llu scenes (%zu named, %llu random), %llu renders, "
        "%llu pixels checked, %llu failing, %.2f s (%.1f scenes/s), %d threads vs 1\n",
        static_cast<unsigned long long>(o.seed), o.size, static_cast<unsigned long long>(total),
        named, static_cast<unsigned long long>(total - named),
        static_cast<unsigned long long>(renders), static_cast<unsigned long long>(pixels),
        static_cast<unsigned long long>(failures), seconds,
        seconds > 0.0 ? static_cast<double>(total) / seconds : 0.0, std::max(1, o.threads));
    return failures > 0 ? kFailureExit : 0;
}

}  // namespace focal::cli
