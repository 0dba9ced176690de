// Latency from a slider change to the start of the new work: a RenderService on the liver CT (else
// a phantom of its size) gets a tau change while the older request is in a given stage. METHOD §7.
// The time is RenderService::lastStart(): from request() to the worker taking the request up.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/core/render_service.h"
#include "io/volume_loader.h"
#include "renderer/synthetic/phantom.h"

namespace {

using namespace focal;
using app::RenderRequest;
using app::RenderService;

const VolumePtr& liverVolume() {
    static const VolumePtr v = [] {
        const char* env = std::getenv("FOCAL_DATA_DIR");
        const std::string dir =
            std::string(env != nullptr ? env : "/work/shared/data") + "/liver_ct_3dircadb1_17";
        try {
            return io::loadVolume(dir);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "liver CT not loaded (%s): using a 512x512x119 phantom\n",
                         e.what());
            synthetic::PhantomOptions po;
            po.dims = ivec3(512, 512, 119);
            po.spacingMm = dvec3(0.743, 0.743, 1.6);
            return synthetic::makeAbdominalPhantom(po).ct;
        }
    }();
    return v;
}

// The workbench's default scene on the liver with the features a user tunes: sigma 1 mm, tau at the
// 80th percentile, hysteresis down to the 60th; the 3D view of a 1280 x 800 window (460 x 380 px).
RenderRequest viewRequest() {
    RenderRequest r;
    r.volume = liverVolume();
    r.camera = anchorCamera(r.volume->centreWorld(), r.volume->boundingRadiusMm());
    r.width = 460;
    r.height = 380;
    r.scene.features.sigmaMm = 1.0;
    r.scene.features.tauMode = TauMode::Percentile;
    r.scene.features.tau = 80.0;
    r.scene.features.hysteresis = true;
    r.scene.features.tauLow = 60.0;
    r.scene.focal = FocalShape(
        Pose{r.volume->centreWorld(), {1, 0, 0, 0}, dvec3(0.5 * r.volume->boundingRadiusMm())},
        Sphere{});
    return r;
}

// CPU time of the whole process (the render thread and TBB's workers), ms: on a machine that other
// work keeps busy, the render thread (nice 10) waits for a core, and this is the work it did.
double processCpuMs() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    const auto ms = [](const timeval& t) {
        return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_usec) / 1e3;
    };
    return ms(u.ru_utime) + ms(u.ru_stime);
}

bool waitFor(const std::function<bool()>& done, double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
        if (done()) {
            return true;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return false;
}

std::optional<app::RenderedFrame> waitFull(RenderService& svc, std::uint64_t serial) {
    std::optional<app::RenderedFrame> full;
    waitFor(
        [&] {
            if (std::optional<app::RenderedFrame> f = svc.takeFrame()) {
                if (f->serial == serial && f->downscale == 1) {
                    full = std::move(f);
                }
            }
            return full.has_value();
        },
        600.0);
    return full;
}

// The stages, by the status text the service shows while in them.
const char* const kStages[] = {
    "smoothing", "gradient magnitude", "percentile",    "boundary mask",  "hysteresis",
    "bricks",    "rendering 1/4",      "rendering 1/2", "rendering full", "rendering focal"};

struct Trial {
    double latencyMs = -1.0;  // -1: the stage was not reached
    double cpuMs = 0.0;       // process CPU time in that interval
    std::string statusSeen;   // the service's status when the slider moved
};

// One trial: the old request reaches `stage`, 10 ms later the tau slider moves.
Trial supersedeIn(const std::string& stage) {
    Trial trial;
    RenderService svc;
    RenderRequest a = viewRequest();
    if (stage == "rendering focal") {
        // A focal move of an image whose features are built: the recast is what runs.
        waitFull(svc, svc.request(a));
        Pose p = a.scene.focal.pose();
        p.centreMm.x += 8.0;
        a.scene.focal.setPose(p);
    }
    svc.request(a);
    if (!waitFor([&] { return svc.status().rfind(stage, 0) == 0; }, 600.0)) {
        return trial;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    trial.statusSeen = svc.status();
    RenderRequest b = a;
    b.scene.features.tau = 85.0;
    const double cpu0 = processCpuMs();
    const std::uint64_t serialB = svc.request(b);
    waitFor([&] { return svc.lastStart().serial == serialB; }, 600.0);
    trial.cpuMs = processCpuMs() - cpu0;
    trial.latencyMs = svc.lastStart().latencyMs;
    return trial;  // the destructor then stops B at its next check
}

void BM_SliderChangeToNewWork(benchmark::State& state) {
    const std::string stage = kStages[state.range(0)];
    liverVolume();
    std::vector<double> ms;
    std::vector<double> cpu;
    for (auto _ : state) {
        for (int n = 0; n < 3; ++n) {
            const Trial t = supersedeIn(stage);
            std::fprintf(stderr,
                         "%-18s superseded at \"%s\": new work began after %.2f ms (%.2f ms "
                         "CPU)\n",
                         stage.c_str(), t.statusSeen.c_str(), t.latencyMs, t.cpuMs);
            if (t.latencyMs >= 0.0) {
                ms.push_back(t.latencyMs);
                cpu.push_back(t.cpuMs);
            }
        }
    }
    std::sort(cpu.begin(), cpu.end());
    state.counters["median_cpu_ms"] = cpu.empty() ? -1.0 : cpu[cpu.size() / 2];
    std::sort(ms.begin(), ms.end());
    state.SetLabel(stage);
    state.counters["trials"] = static_cast<double>(ms.size());
    state.counters["median_ms"] = ms.empty() ? -1.0 : ms[ms.size() / 2];
    state.counters["max_ms"] = ms.empty() ? -1.0 : ms.back();
}

}  // namespace

BENCHMARK(BM_SliderChangeToNewWork)
    ->DenseRange(0, 9)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
