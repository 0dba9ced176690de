// Render benchmark (docs/RENDERING.md): 512x512 frames of the phantom and the liver CT, each
// context mode from presets/ (plus the anchor frame), three views; counters: samples/s, % cells
// skipped, RMSE / max error vs the reference mode on a central 64x64 crop (METHOD §4 metrics).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "io/preset_io.h"
#include "io/volume_loader.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/eval/image_metrics.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/synthetic/phantom.h"

namespace {

using namespace focal;

const VolumePtr& volumeNamed(const std::string& name) {
    static std::map<std::string, VolumePtr> cache;
    auto it = cache.find(name);
    if (it != cache.end()) {
        return it->second;
    }
    VolumePtr v;
    if (name == "phantom") {
        v = synthetic::makeAbdominalPhantom({}).ct;
    } else {
        const char* env = std::getenv("FOCAL_DATA_DIR");
        const std::string dir =
            std::string(env != nullptr ? env : "/work/shared/data") + "/liver_ct_3dircadb1_17";
        v = io::loadVolume(dir);
    }
    return cache.emplace(name, v).first->second;
}

// One prepared scene: volume, features and bricks for the preset's settings, camera per view.
struct Prepared {
    io::Preset preset;
    VolumePtr volume;
    FeatureVolumesPtr features;
    BrickGrid bricks;
    Camera camera;
    std::optional<FocalShape> shape;
    std::unique_ptr<TfLut> contextLut, focalLut;
    bool errorDone = false;
    double rmse = 0.0, maxAbs = 0.0;

    RenderInputs inputs() const {
        RenderInputs in;
        in.volume = volume.get();
        in.camera = &camera;
        in.features = features.get();
        in.bricks = bricks.empty() ? nullptr : &bricks;
        in.contextTf = &preset.contextTf;
        in.focalTf = &preset.focalTf;
        in.contextLut = contextLut.get();
        in.focalLut = focalLut.get();
        in.focalShape = shape ? &*shape : nullptr;
        return in;
    }
};

Prepared& prepared(const std::string& volumeName, const std::string& presetFile, int view) {
    static std::map<std::string, std::unique_ptr<Prepared>> cache;
    const std::string key = volumeName + "|" + presetFile + "|" + std::to_string(view);
    auto it = cache.find(key);
    if (it != cache.end()) {
        return *it->second;
    }
    auto p = std::make_unique<Prepared>();
    p->preset = io::loadPreset(std::string(FOCAL_SOURCE_DIR) + "/presets/" + presetFile).preset;
    p->volume = volumeNamed(volumeName);
    const RenderSettings& s = p->preset.settings;
    p->features = FeatureVolumes::build(p->volume, FeatureSettings{}, requiredFeatures(s));
    p->bricks = BrickGrid::build(*p->volume, p->features.get(), s.skip.brickSize);
    p->camera = io::resolveCamera(p->preset, *p->volume, 1.0);
    if (view == 1) {
        p->camera = anchorCamera(p->volume->centreWorld(), p->volume->boundingRadiusMm());
    } else if (view == 2) {
        p->camera = orbit(p->camera, 1.5707963267948966, 0.35);  // lateral, from above
    }
    if (p->preset.focalShape) {
        p->shape = io::resolveFocalShape(*p->preset.focalShape, *p->volume);
    }
    p->contextLut = std::make_unique<TfLut>(p->preset.contextTf);
    p->focalLut = std::make_unique<TfLut>(p->preset.focalTf);
    return *cache.emplace(key, std::move(p)).first->second;
}

void bmRender(benchmark::State& state, std::string volumeName, std::string presetFile, int view) {
    Prepared& p = prepared(volumeName, presetFile, view);
    const int size = 512;
    CpuRenderer r;
    Image img(size, size);
    FrameStats st;
    std::vector<double> ms;
    auto cpuMs = [] {
        rusage u{};
        getrusage(RUSAGE_SELF, &u);  // all threads of the process
        return (static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
                static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3);
    };
    const double cpu0 = cpuMs();
    for (auto _ : state) {
        r.render(p.inputs(), p.preset.settings, img, st);
        state.SetIterationTime(st.frameMs * 1e-3);
        ms.push_back(st.frameMs);
    }
    const double cpuPerFrame = ms.empty() ? 0.0 : (cpuMs() - cpu0) / static_cast<double>(ms.size());
    std::sort(ms.begin(), ms.end());
    const double median = ms.empty() ? 0.0 : ms[ms.size() / 2];
    if (!p.errorDone) {
        // Reference (double, h = s_min/16, exact TF, nothing skipped) on the central 64x64 crop.
        RenderSettings ref = p.preset.settings;
        ref.sampling.reference = true;
        const PixelRegion crop{size / 2 - 32, size / 2 - 32, size / 2 + 32, size / 2 + 32};
        Image full(size, size), refImg(size, size);
        FrameStats s2;
        r.render(p.inputs(), p.preset.settings, crop, full, s2);
        r.render(p.inputs(), ref, crop, refImg, s2);
        Image a(64, 64), b(64, 64);
        for (int y = 0; y < 64; ++y) {
            for (int x = 0; x < 64; ++x) {
                a.at(x, y) = full.at(crop.x0 + x, crop.y0 + y);
                b.at(x, y) = refImg.at(crop.x0 + x, crop.y0 + y);
            }
        }
        const ImageMetrics m = compareImages(a, b);
        p.rmse = m.rmse;
        p.maxAbs = m.maxAbs;
        p.errorDone = true;
    }
    const FrameCounters& c = st.counters;
    const double cells = static_cast<double>(c.cellsSampled + c.cellsSkipped + c.cellsTerminated);
    state.counters["median_ms"] = median;
    state.counters["cpu_ms_per_frame"] = cpuPerFrame;  // all threads; robust to a loaded machine
    state.counters["Msamples"] = static_cast<double>(c.cellsSampled) * 1e-6;
    state.counters["Msamples_per_s"] =
        median > 0.0 ? static_cast<double>(c.cellsSampled) / (median * 1e3) : 0.0;
    state.counters["skipped_pct"] =
        cells > 0.0 ? 100.0 * static_cast<double>(c.cellsSkipped) / cells : 0.0;
    state.counters["terminated_pct"] =
        cells > 0.0 ? 100.0 * static_cast<double>(c.cellsTerminated) / cells : 0.0;
    state.counters["rays"] = static_cast<double>(c.raysCast);
    state.counters["rmse_ref_x255"] = p.rmse * 255.0;
    state.counters["maxerr_ref_x255"] = p.maxAbs * 255.0;
}

const char* kViews[] = {"preset", "anchor", "lateral"};

int registerAll() {
    for (const char* vol : {"phantom", "liver"}) {
        benchmark::RegisterBenchmark((std::string("render/") + vol + "/anchor-vtk").c_str(),
                                     bmRender, std::string(vol), std::string("anchor-vtk.json"), 0)
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond)
            ->Iterations(9);
        for (const char* mode : {"boundary", "dmip", "iso", "dvr", "off"}) {
            for (int view = 0; view < 3; ++view) {
                const std::string name =
                    std::string("render/") + vol + "/" + mode + "/" + kViews[view];
                benchmark::RegisterBenchmark(name.c_str(), bmRender, std::string(vol),
                                             std::string("liver-") + mode + ".json", view)
                    ->UseManualTime()
                    ->Unit(benchmark::kMillisecond)
                    ->Iterations(5);
            }
        }
    }
    return 0;
}
const int kRegistered = registerAll();

}  // namespace
