// Feature extraction benchmark: |g|, quantised gradient + NMS mask and bricks, per stage,
// for the phantom (256x256x60) and the liver CT (512x512x119), 1 and 2 threads, and cancel latency.
// METHOD §2, §7. Stage times come from FeatureVolumes::BuildTimings; peak RSS is the process VmHWM.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "io/volume_loader.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/synthetic/phantom.h"

namespace {

using namespace focal;

double peakRssMiB() {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("VmHWM:", 0) == 0) {
            return std::stod(line.substr(6)) / 1024.0;
        }
    }
    return 0.0;
}

// CPU time of the whole process (all TBB workers), ms: on a shared, loaded machine this is the work
// done, where the wall time also holds the waiting for a core.
double processCpuMs() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    const auto ms = [](const timeval& t) {
        return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_usec) / 1e3;
    };
    return ms(u.ru_utime) + ms(u.ru_stime);
}

const VolumePtr& phantomVolume() {
    static const VolumePtr v = synthetic::makeAbdominalPhantom({}).ct;
    return v;
}

// The liver CT from ../shared/data when the loader can read it, else a 512x512x119 phantom.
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
            po.spacingMm = dvec3(0.35, 0.35, 1.26);
            return synthetic::makeAbdominalPhantom(po).ct;
        }
    }();
    return v;
}

void runFeatures(benchmark::State& state, const VolumePtr& volume, const FeatureSettings& s) {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                static_cast<std::size_t>(state.range(0)));
    FeatureVolumes::BuildTimings sum;
    double bricksMs = 0.0;
    double memMiB = 0.0;
    double boundary = 0.0;
    double cpuMs = 0.0;
    for (auto _ : state) {
        const double c0 = processCpuMs();
        FeatureVolumes::BuildTimings t;
        const auto f = FeatureVolumes::build(volume, s, FeatureRequest{true, true}, {}, &t);
        const auto t0 = std::chrono::steady_clock::now();
        const BrickGrid g = BrickGrid::build(*volume, f.get());
        bricksMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count();
        benchmark::DoNotOptimize(g.brickCount());
        cpuMs += processCpuMs() - c0;
        sum.smoothingMs += t.smoothingMs;
        sum.magnitudeMs += t.magnitudeMs;
        sum.percentileMs += t.percentileMs;
        sum.vectorsAndMaskMs += t.vectorsAndMaskMs;
        sum.hysteresisMs += t.hysteresisMs;
        memMiB = static_cast<double>(f->memoryBytes()) / (1024.0 * 1024.0);
        boundary = 100.0 * f->boundaryFraction();
    }
    const double n = static_cast<double>(state.iterations());
    state.counters["proc_cpu_ms"] = cpuMs / n;
    state.counters["smooth_ms"] = sum.smoothingMs / n;
    state.counters["mag_ms"] = sum.magnitudeMs / n;
    state.counters["pct_ms"] = sum.percentileMs / n;
    state.counters["vec_nms_ms"] = sum.vectorsAndMaskMs / n;
    state.counters["hyst_ms"] = sum.hysteresisMs / n;
    state.counters["bricks_ms"] = bricksMs / n;
    state.counters["feat_MiB"] = memMiB;
    state.counters["boundary_pct"] = boundary;
    state.counters["peak_rss_MiB"] = peakRssMiB();
    state.counters["Mvoxels"] = static_cast<double>(volume->voxelCount()) / 1e6;
}

void BM_FeaturesPhantom(benchmark::State& state) {
    runFeatures(state, phantomVolume(), {});
}
void BM_FeaturesLiver(benchmark::State& state) {
    runFeatures(state, liverVolume(), {});
}

FeatureSettings smoothedSettings() {
    FeatureSettings s;
    s.sigmaMm = 1.0;
    s.tauMode = TauMode::Percentile;
    s.tau = 80.0;
    return s;
}
void BM_FeaturesPhantomSigma1P80(benchmark::State& state) {
    runFeatures(state, phantomVolume(), smoothedSettings());
}
void BM_FeaturesLiverSigma1P80(benchmark::State& state) {
    runFeatures(state, liverVolume(), smoothedSettings());
}
void BM_FeaturesLiverSigma1Hysteresis(benchmark::State& state) {
    FeatureSettings s = smoothedSettings();
    s.tau = 90.0;
    s.tauLow = 70.0;
    s.hysteresis = true;
    runFeatures(state, liverVolume(), s);
}

// Time from a cancel request (the callback returns false from then on) to Cancelled reaching the
// caller.
void BM_CancelLatencyLiver(benchmark::State& state) {
    const VolumePtr& v = liverVolume();
    double worstMs = 0.0;
    for (auto _ : state) {
        std::atomic<bool> stop{false};
        std::atomic<std::int64_t> stopAtNs{0};
        const ProgressCallback cb = [&](double, const std::string&) { return !stop.load(); };
        std::thread canceller([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(150 + 100 * state.range(0)));
            stopAtNs = std::chrono::steady_clock::now().time_since_epoch().count();
            stop = true;
        });
        FeatureSettings s = smoothedSettings();
        try {
            FeatureVolumes::build(v, s, FeatureRequest{true, true}, cb);
        } catch (const Cancelled&) {
        }
        const auto end = std::chrono::steady_clock::now().time_since_epoch().count();
        canceller.join();
        if (stopAtNs.load() != 0) {
            worstMs = std::max(worstMs, static_cast<double>(end - stopAtNs.load()) / 1e6);
        }
    }
    state.counters["cancel_latency_ms"] = worstMs;
}

}  // namespace

BENCHMARK(BM_FeaturesPhantom)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime();
BENCHMARK(BM_FeaturesPhantomSigma1P80)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime();
BENCHMARK(BM_FeaturesLiver)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK(BM_FeaturesLiverSigma1P80)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK(BM_FeaturesLiverSigma1Hysteresis)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();
BENCHMARK(BM_CancelLatencyLiver)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
