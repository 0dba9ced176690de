// Focal benchmark (METHOD §7), liver CT 512^2 (else the phantom, loudly):
// context-off spheres of 40/100/250 px; 50 scripted 5-px incremental moves of a 100-px sphere
// (also split by where the rays are) and a full frame, boundary context at its default (auto)
// step. Anchor camera, LUTs baked once.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "io/volume_loader.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/focal/focal_footprint.h"
#include "renderer/synthetic/phantom.h"

namespace {

using namespace focal;

constexpr int kSize = 512;

struct Setup {
    std::string volumeName;
    VolumePtr volume;
    FeatureVolumesPtr features;  // mask + gradient: what boundary context with ks > 0 reads
    BrickGrid bricks;
    TransferFunction contextTf = tfPresetSoftTissue();
    TransferFunction focalTf = tfPresetContrastVessels();
    std::unique_ptr<TfLut> contextLut, focalLut;
    Camera camera;
    double mmPerPixelAtCentre = 1.0;  // at the target's depth

    RenderInputs inputs(const FocalShape* shape) const {
        RenderInputs in;
        in.volume = volume.get();
        in.camera = &camera;
        in.features = features.get();
        in.bricks = bricks.empty() ? nullptr : &bricks;
        in.contextTf = &contextTf;
        in.focalTf = &focalTf;
        in.contextLut = contextLut.get();
        in.focalLut = focalLut.get();
        in.focalShape = shape;
        return in;
    }

    // A sphere at the volume centre (the camera target) whose screen bound is diameterPx wide.
    FocalShape sphere(double diameterPx, dvec3 offsetMm = dvec3(0.0)) const {
        const double d = camera.distanceMm();
        const double halfHeight = std::tan(0.5 * camera.fovYDeg * 3.14159265358979323846 / 180.0);
        const double spread = std::atan(diameterPx / kSize * halfHeight);
        const double radius = d * std::sin(spread);
        return FocalShape(Pose{volume->centreWorld() + offsetMm, {1, 0, 0, 0}, dvec3(2.0 * radius)},
                          Sphere{});
    }
};

// The workbench's defaults: boundary context with its default (auto) step, 0.25 x s_min.
RenderSettings workbenchDefaults() {
    RenderSettings s;
    s.sampling.stepAuto = true;
    return s;
}

const Setup& setup() {
    static const Setup s = [] {
        Setup x;
        const char* env = std::getenv("FOCAL_DATA_DIR");
        const std::string dir =
            std::string(env != nullptr ? env : "/work/shared/data") + "/liver_ct_3dircadb1_17";
        if (std::filesystem::is_directory(dir)) {
            x.volume = io::loadVolume(dir);
            x.volumeName = "liver";
        } else {
            std::fprintf(stderr,
                         "SKIPPED LOUDLY: %s not found (set FOCAL_DATA_DIR); benchmarking the "
                         "256x256x60 phantom instead\n",
                         dir.c_str());
            x.volume = synthetic::makeAbdominalPhantom({}).ct;
            x.volumeName = "phantom";
        }
        const RenderSettings defaults;  // boundary context, ks = 1: mask + gradient
        x.features = FeatureVolumes::build(x.volume, FeatureSettings{}, requiredFeatures(defaults));
        x.bricks = BrickGrid::build(*x.volume, x.features.get(), defaults.skip.brickSize);
        x.contextLut = std::make_unique<TfLut>(x.contextTf);
        x.focalLut = std::make_unique<TfLut>(x.focalTf);
        x.camera = anchorCamera(x.volume->centreWorld(), x.volume->boundingRadiusMm());
        x.mmPerPixelAtCentre = 2.0 * x.camera.distanceMm() *
                               std::tan(0.5 * x.camera.fovYDeg * 3.14159265358979323846 / 180.0) /
                               kSize;
        const ivec3 n = x.volume->dims();
        std::fprintf(stderr, "volume %s: %d x %d x %d voxels, %.3f mm min spacing\n",
                     x.volumeName.c_str(), n.x, n.y, n.z, x.volume->minSpacingMm());
        return x;
    }();
    return s;
}

double median(std::vector<double> v) {
    if (v.empty()) {
        return 0.0;
    }
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

double cpuMs() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);  // all threads of the process
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
           static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

void report(benchmark::State& state, const std::vector<double>& ms, double cpu0,
            const FrameStats& last, std::uint64_t rays) {
    const double med = median(ms);
    state.counters["median_ms"] = med;
    state.counters["frames_per_s"] = med > 0.0 ? 1e3 / med : 0.0;
    state.counters["cpu_ms_per_frame"] =
        ms.empty() ? 0.0 : (cpuMs() - cpu0) / static_cast<double>(ms.size());
    state.counters["rays"] = static_cast<double>(rays);
    state.counters["setup_ms"] = last.setupMs;
    state.counters["Mcells_last"] = static_cast<double>(last.counters.cellsSampled) * 1e-6;
}

// Context off: only the pixels whose rays meet the sphere, only over its interval.
void bmContextOff(benchmark::State& state) {
    const Setup& s = setup();
    const FocalShape shape = s.sphere(static_cast<double>(state.range(0)));
    RenderSettings settings;
    settings.context.mode = ContextMode::Off;
    CpuRenderer r;
    Image img(kSize, kSize);
    FrameStats st;
    std::vector<double> ms;
    const double cpu0 = cpuMs();
    for (auto _ : state) {
        r.render(s.inputs(&shape), settings, img, st);
        state.SetIterationTime(st.frameMs * 1e-3);
        ms.push_back(st.frameMs);
    }
    report(state, ms, cpu0, st, st.counters.raysCast);
    state.counters["bound_px"] = shape.screenBounds(s.camera, kSize, kSize).width();
    state.SetLabel(s.volumeName);
}

// The scripted moves' sphere offsets: 5 px at the target's depth, right, down, left, up, right,
// 10 each, in the screen plane (offsets[0] = 0, the starting place).
std::vector<dvec3> moveOffsets(const Setup& s) {
    const CameraFrame cf = cameraFrame(s.camera, kSize, kSize);
    const double stepMm = 5.0 * s.mmPerPixelAtCentre;
    const dvec3 dirs[] = {cf.right, -cf.upOrtho, -cf.right, cf.upOrtho, cf.right};
    std::vector<dvec3> offsets(1, dvec3(0.0));
    for (const dvec3& d : dirs) {
        for (int i = 0; i < 10; ++i) {
            offsets.push_back(offsets.back() + stepMm * d);
        }
    }
    return offsets;
}

// The scripted moves' state: a renderer and the full-quality image of the 100-px sphere at the
// first offset, which each move recasts from; next() is the sphere at the following offset.
struct MoveScript {
    std::vector<dvec3> offsets;
    CpuRenderer r;
    Image img{kSize, kSize};
    FrameStats st;
    FocalShape previous;
    std::size_t k = 1;

    template <typename Inputs>
    MoveScript(const Setup& s, const Inputs& inputs, const RenderSettings& settings)
        : offsets(moveOffsets(s)), previous(s.sphere(100.0, offsets[0])) {
        r.render(inputs(&previous), settings, img, st);
    }
    FocalShape next(const Setup& s) { return s.sphere(100.0, offsets[k++ % offsets.size()]); }
};

// 50 scripted 5-px moves of a 100-px sphere over boundary context: each iteration recasts the
// old and the new footprint into the previous full-quality image (an incremental frame). Arg 1:
// with the workbench's ContextBlockCache (the context blocks no focal interval cuts, and the focal
// blocks inside both intervals, are merged from it), 0: without (every recast ray re-integrates
// its whole context and focal interval).
void bmIncrementalMove(benchmark::State& state) {
    const Setup& s = setup();
    ContextBlockCache cache;
    ContextBlockCache* cachePtr = state.range(0) != 0 ? &cache : nullptr;
    auto inputs = [&](const FocalShape* shape) {
        RenderInputs in = s.inputs(shape);
        in.contextCache = cachePtr;
        return in;
    };
    // boundary context (the workbench's default) or, arg 2 = 1, dmip context, default step
    RenderSettings settings = workbenchDefaults();
    if (state.range(1) != 0) {
        settings.context.mode = ContextMode::Dmip;
    }
    MoveScript m(s, inputs, settings);
    FrameStats& st = m.st;
    const std::uint64_t fullRays = st.counters.raysCast;
    std::vector<double> cached;
    std::vector<double> focalCached;
    std::vector<double> pieces;
    std::vector<double> ms;
    std::vector<double> rays;
    const double cpu0 = cpuMs();
    for (auto _ : state) {
        const FocalShape next = m.next(s);
        m.r.recastFocal(inputs(&next), settings, &m.previous, m.img, st);
        cached.push_back(static_cast<double>(st.counters.contextBlocksCached));
        focalCached.push_back(static_cast<double>(st.counters.focalBlocksCached));
        pieces.push_back(static_cast<double>(st.counters.cutPiecesCached));
        state.SetIterationTime(st.frameMs * 1e-3);
        ms.push_back(st.frameMs);
        rays.push_back(static_cast<double>(st.counters.raysCast));
        m.previous = next;
    }
    report(state, ms, cpu0, st, static_cast<std::uint64_t>(median(rays)));
    state.counters["full_frame_rays"] = static_cast<double>(fullRays);
    state.counters["blocks_cached"] = median(cached);
    state.counters["focal_blocks_cached"] = median(focalCached);
    state.counters["cut_pieces_cached"] = median(pieces);
    state.counters["cache_MiB"] = static_cast<double>(cache.memoryBytes()) / (1024.0 * 1024.0);
    state.counters["move_px"] = 5.0;
    state.SetLabel(s.volumeName);
}

// A full boundary context + focal dvr frame with the 100-px sphere; Arg 1: filling the
// workbench's ContextBlockCache as it goes (its cost on a full frame), 0: without.
void bmFullFrame(benchmark::State& state) {
    const Setup& s = setup();
    const FocalShape shape = s.sphere(100.0);
    RenderSettings settings = workbenchDefaults();  // boundary context; arg 2 = 1: dmip
    if (state.range(1) != 0) {
        settings.context.mode = ContextMode::Dmip;
    }
    ContextBlockCache cache;
    RenderInputs in = s.inputs(&shape);
    in.contextCache = state.range(0) != 0 ? &cache : nullptr;
    CpuRenderer r;
    Image img(kSize, kSize);
    FrameStats st;
    std::vector<double> ms;
    const double cpu0 = cpuMs();
    for (auto _ : state) {
        r.render(in, settings, img, st);
        state.SetIterationTime(st.frameMs * 1e-3);
        ms.push_back(st.frameMs);
    }
    report(state, ms, cpu0, st, st.counters.raysCast);
    state.counters["cache_MiB"] = static_cast<double>(cache.memoryBytes()) / (1024.0 * 1024.0);
    state.SetLabel(s.volumeName);
}

// Where a move's work is: the same 50 moves as bmIncrementalMove (with the cache), each recast
// split into the rays that meet both the old and the new sphere, the new one only, or the old one
// only (three masked renders, which together recast what recastFocal does: the cache is per
// pixel). Per move: ms, rays, M cells and merged pieces of each group.
void bmMoveWhere(benchmark::State& state) {
    const Setup& s = setup();
    ContextBlockCache cache;
    auto inputs = [&](const FocalShape* shape) {
        RenderInputs in = s.inputs(shape);
        in.contextCache = &cache;
        return in;
    };
    const RenderSettings settings = workbenchDefaults();
    MoveScript m(s, inputs, settings);
    FrameStats& st = m.st;
    constexpr int kGroups = 3;  // both footprints, the new one only, the old one only
    double ms[kGroups] = {}, cells[kGroups] = {}, rays[kGroups] = {}, pieces[kGroups] = {};
    for (auto _ : state) {
        const FocalShape next = m.next(s);
        const PixelMask before = focalFootprint(&m.previous, s.camera, kSize, kSize);
        const PixelMask after = focalFootprint(&next, s.camera, kSize, kSize);
        const PixelMask both = PixelMask::unite(before, after);
        std::vector<PixelMask> group(kGroups, PixelMask(both.domain()));
        for (int y = both.domain().y0; y < both.domain().y1; ++y) {
            for (int x = both.domain().x0; x < both.domain().x1; ++x) {
                const bool b = before.test(x, y);
                const bool a = after.test(x, y);
                if (a || b) {
                    group[a && b ? 0 : (a ? 1 : 2)].set(x, y);
                }
            }
        }
        double moveMs = 0.0;
        for (int g = 0; g < kGroups; ++g) {
            m.r.render(inputs(&next), settings, group[static_cast<std::size_t>(g)], m.img, st);
            ms[g] += st.frameMs;
            moveMs += st.frameMs;
            cells[g] += static_cast<double>(st.counters.cellsSampled);
            rays[g] += static_cast<double>(st.counters.raysCast);
            pieces[g] += static_cast<double>(st.counters.cutPiecesCached);
        }
        state.SetIterationTime(moveMs * 1e-3);
        m.previous = next;
    }
    const double n = static_cast<double>(state.iterations());
    const char* names[kGroups] = {"both", "new_only", "old_only"};
    for (int g = 0; g < kGroups; ++g) {
        const std::string name = names[g];
        state.counters[name + "_ms"] = ms[g] / n;
        state.counters[name + "_rays"] = rays[g] / n;
        state.counters[name + "_Mcells"] = cells[g] / n * 1e-6;
        state.counters[name + "_pieces_cached"] = pieces[g] / n;
    }
    state.SetLabel(s.volumeName);
}

BENCHMARK(bmContextOff)
    ->Name("focal/context_off_sphere_px")
    ->Arg(40)
    ->Arg(100)
    ->Arg(250)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(500);
BENCHMARK(bmIncrementalMove)
    ->Name("focal/boundary_move_5px_sphere_100px_incremental_cache")
    ->Args({0, 0})
    ->Args({1, 0})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(50);
// The same moves over dmip context (its cache keeps dmip block maxima and the focal blocks).
BENCHMARK(bmIncrementalMove)
    ->Name("focal/dmip_move_5px_sphere_100px_incremental_cache")
    ->Args({0, 1})
    ->Args({1, 1})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(50);
BENCHMARK(bmFullFrame)
    ->Name("focal/boundary_full_frame_sphere_100px_cache")
    ->Args({0, 0})
    ->Args({1, 0})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK(bmFullFrame)
    ->Name("focal/dmip_full_frame_sphere_100px_cache")
    ->Args({0, 1})
    ->Args({1, 1})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

BENCHMARK(bmMoveWhere)
    ->Name("focal/boundary_move_where_the_rays_are")
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(50);

}  // namespace
