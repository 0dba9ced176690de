// `focal render VOLUME --preset P.json ...`: headless render to PNG (and PFM), with the frame's
// statistics as JSON (METHOD §4, §7). frame_ms is render() alone (not loading, features, bricks);
// a sidecar of another volume warns; its recorded label volume is loaded (docs/GUI.md).
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli/backend.h"
#include "app/cli/cli_common.h"
#include "app/cli/command_options.h"
#include "app/core/preset_lookup.h"
#include "app/core/preset_scene.h"
#include "io/image_io.h"
#include "io/preset_io.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"

namespace focal::cli {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void parseSize(const std::string& s, int& w, int& h) {
    const auto x = s.find('x');
    int pw = 0, ph = 0;
    if (x == std::string::npos || std::sscanf(s.c_str(), "%dx%d", &pw, &ph) != 2 || pw < 1 ||
        ph < 1 || pw > 16384 || ph > 16384) {
        throw std::invalid_argument("--size: expected WxH with 1 <= W, H <= 16384, got '" + s +
                                    "'");
    }
    w = pw;
    h = ph;
}

}  // namespace

int runRender(const RenderOptions& given) {
    RenderOptions o = given;  // --preset NAME becomes the file it names, reported as such
    o.preset = app::resolvePreset(given.preset).string();
    std::optional<tbb::global_control> threads;
    if (o.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(o.threads));
    }
    io::PresetLoad loaded = io::loadPreset(o.preset, o.overrides);
    for (const std::string& w : loaded.warnings) {
        std::fprintf(stderr, "focal: warning: %s\n", w.c_str());
    }
    io::Preset& p = loaded.preset;
    const std::optional<io::SessionLabels> recorded = recordedLabels(p);
    // A missing recorded label file fails before the (possibly slow) volume load.
    if (o.labels.empty() && recorded && recorded->source == io::SessionLabels::Source::File) {
        requireSessionLabelFile(o.preset, *recorded);
    }
    RenderSettings& s = p.settings;
    if (!o.mode.empty()) {
        const auto m = contextModeFromString(o.mode);
        if (!m) {
            throw std::invalid_argument("--mode: expected one of " + validNames<ContextMode>() +
                                        ", got '" + o.mode + "'");
        }
        s.context.mode = *m;
    }
    if (o.stepMm > 0.0) {
        s.sampling.stepMm = static_cast<float>(o.stepMm);
        s.sampling.stepAuto = false;
    }
    if (o.reference) {
        s.sampling.reference = true;
    }
    for (const std::string& w : s.validate()) {
        std::fprintf(stderr, "focal: warning: %s (%s)\n", w.c_str(), o.preset.c_str());
    }
    int width = p.image.width, height = p.image.height;
    if (!o.size.empty()) {
        parseSize(o.size, width, height);
    }

    const auto tLoad = std::chrono::steady_clock::now();
    io::LoadOptions lo;
    lo.progress = terminalProgress();
    const VolumePtr volume = io::loadVolume(o.volume, lo);
    printReaderWarnings(stderr, *volume, o.verbose, "focal: warning: ");
    // A workbench sidecar reproduces its screenshot only on the volume it was saved on.
    const std::string mismatch = sessionVolumeWarning(o.preset, p, o.volume, *volume);
    if (!mismatch.empty()) {
        std::fprintf(stderr, "focal: warning: %s\n", mismatch.c_str());
    }
    // --labels wins; else the sidecar's session.label_volume, so label objects match as they did.
    std::vector<std::string> labelWarnings;
    const VolumePtr labels =
        resolveSessionLabels(o.labels, o.preset, recorded, o.volume, *volume, labelWarnings);
    for (const std::string& w : labelWarnings) {
        std::fprintf(stderr, "focal: warning: %s\n", w.c_str());
    }
    const double loadMs = msSince(tLoad);

    const PresetScene scene(p, volume, labels.get(), width, height, terminalProgress());
    const RenderInputs& in = scene.inputs();
    const double featuresMs = scene.featuresMs();
    const double bricksMs = scene.bricksMs();

    ChosenRenderer chosen = chooseRenderer(
        o.backend, GlTextureWords{o.glVolumeFormat, o.glGradientFormat, o.glHardwareFilter});
    if (!chosen.note.empty() && o.backend != "cpu") {
        std::fprintf(stderr, "focal: %s\n", chosen.note.c_str());
    }
    // The frame reads the GPU's features where GL draws them (bit-identical to the CPU's, METHOD
    // §2, tested in gl_features_test); their timings are reported beside the CPU's.
    const GpuFeatureTimes gpuFeatures = useGpuFeatures(chosen, *volume, p.features, s);
    Image image(width, height);
    FrameStats stats;
    std::vector<double> frameMs;
    const int repeat = std::max(1, o.repeat);
    for (int i = 0; i < repeat; ++i) {
        chosen.renderer->render(in, s, PixelRegion::whole(), image, stats);
        frameMs.push_back(stats.frameMs);
    }
    const std::string backend = chosen.lastBackend();
    if (backend.rfind("cpu (fall-back", 0) == 0) {
        std::fprintf(stderr, "focal: GL backend: %s\n", backend.c_str());
    }
    std::vector<double> sorted = frameMs;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];

    if (!o.out.empty()) {
        io::writePng(o.out, image, p.image.background);
    }
    if (!o.pfm.empty()) {
        io::writePfm(o.pfm, image);
    }
    const FrameCounters& c = stats.counters;
    std::ostringstream js;
    js << "{\n";
    js << "  \"volume\": \"" << o.volume << "\",\n";
    js << "  \"preset\": \"" << o.preset << "\",\n";
    js << "  \"context_mode\": \"" << toString(s.context.mode) << "\",\n";
    js << "  \"focal\": " << (in.focalShape && s.focal.enabled ? "true" : "false") << ",\n";
    js << "  \"reference\": " << (s.sampling.reference ? "true" : "false") << ",\n";
    js << "  \"backend\": " << jsonString(backend) << ",\n";
    js << "  \"gl_renderer\": " << jsonString(chosen.glDescription) << ",\n";
    if (chosen.gl) {
        js << "  \"gl_textures\": {\"volume\": " << jsonString(o.glVolumeFormat)
           << ", \"gradient\": " << jsonString(o.glGradientFormat)
           << ", \"hardware_filter\": " << (o.glHardwareFilter ? "true" : "false") << "},\n";
    }
    js << "  \"width\": " << width << ",\n  \"height\": " << height << ",\n";
    js << "  \"step_mm\": " << jsonNumber(resolvedStepMm(s, volume->minSpacingMm())) << ",\n";
    js << "  \"frame_ms\": " << jsonNumber(median) << ",\n";
    js << "  \"frame_ms_all\": [";
    for (std::size_t i = 0; i < frameMs.size(); ++i) {
        js << (i ? ", " : "") << jsonNumber(frameMs[i]);
    }
    js << "],\n";
    js << "  \"setup_ms\": " << jsonNumber(stats.setupMs) << ",\n";
    js << "  \"trace_ms\": " << jsonNumber(stats.traceMs) << ",\n";
    js << "  \"load_ms\": " << jsonNumber(loadMs) << ",\n";
    js << "  \"features_ms\": " << jsonNumber(featuresMs) << ",\n";
    if (gpuFeatures.used) {
        js << "  \"gpu_features\": {\"gradient_ms\": " << jsonNumber(gpuFeatures.gradientMs)
           << ", \"mask_ms\": " << jsonNumber(gpuFeatures.maskMs) << "},\n";
    } else if (chosen.gl) {
        js << "  \"gpu_features\": " << jsonString("not used: " + gpuFeatures.note) << ",\n";
    }
    js << "  \"bricks_ms\": " << jsonNumber(bricksMs) << ",\n";
    js << "  \"rays_cast\": " << c.raysCast << ",\n";
    js << "  \"samples\": " << c.cellsSampled << ",\n";
    js << "  \"samples_skipped\": " << c.cellsSkipped << ",\n";
    js << "  \"samples_terminated\": " << c.cellsTerminated << ",\n";
    js << "  \"bricks_visited\": " << c.bricksVisited << ",\n";
    js << "  \"bricks_skipped\": " << c.bricksSkipped << ",\n";
    js << "  \"bricks_visible\": " << stats.bricksVisible << ",\n";
    js << "  \"bricks_total\": " << stats.bricksTotal << ",\n";
    js << "  \"iso_refinements\": " << c.isoRefinements << ",\n";
    js << "  \"samples_per_second\": "
       << jsonNumber(median > 0.0 ? static_cast<double>(c.cellsSampled) / (median * 1e-3) : 0.0)
       << "\n}\n";
    if (!o.stats.empty()) {
        std::ofstream f(o.stats);
        f << js.str();
        if (!f) {
            throw io::IoError(o.stats, "could not write the stats file");
        }
    } else {
        std::fprintf(stderr, "%s", js.str().c_str());
    }
    return 0;
}

}  // namespace focal::cli
