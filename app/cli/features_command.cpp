// `focal features IN --out DIR`: builds |g|, the boundary mask and the brick grid, writes |g| and
// the mask as NRRD with the input's geometry, prints the boundary fraction, the time per stage and
// peak memory. METHOD §2, §7. --tau takes value/mm, or a percentile as "p90" / "90%".
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "app/cli/cli_common.h"
#include "app/cli/command_options.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"

namespace focal::cli {
namespace {

// "12.5" -> absolute value/mm; "p90" or "90%" -> percentile; "auto" or "auto:K" -> K times the
// estimated noise of |g| (K = 0 or absent: the default k). Throws std::invalid_argument.
std::pair<TauMode, double> parseTau(const std::string& text) {
    std::string t = text;
    TauMode mode = TauMode::Absolute;
    if (t == "auto") {
        return {TauMode::Auto, 0.0};
    }
    if (t.rfind("auto:", 0) == 0) {
        mode = TauMode::Auto;
        t = t.substr(5);
    } else if (!t.empty() && (t.front() == 'p' || t.front() == 'P')) {
        mode = TauMode::Percentile;
        t = t.substr(1);
    } else if (!t.empty() && t.back() == '%') {
        mode = TauMode::Percentile;
        t.pop_back();
    }
    std::size_t used = 0;
    double value = 0.0;
    try {
        value = std::stod(t, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != t.size() || t.empty() || !(value >= 0.0) ||
        (mode == TauMode::Percentile && value > 100.0)) {
        throw std::invalid_argument(
            "--tau '" + text +
            "': expected a value/mm >= 0, a percentile p0..p100 / 0..100%, or auto / auto:K");
    }
    return {mode, value};
}

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int runFeatures(const FeaturesOptions& o) {
    std::optional<tbb::global_control> threads;
    if (o.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(o.threads));
    }
    FeatureSettings s;
    const auto op = gradientOperatorFromString(o.op);
    if (!op) {
        throw std::invalid_argument("--operator '" + o.op + "': expected zh, central or sobel");
    }
    s.gradientOperator = *op;
    if (!(o.sigmaMm >= 0.0)) {
        throw std::invalid_argument("--sigma must be >= 0 mm");
    }
    s.sigmaMm = o.sigmaMm;
    std::tie(s.tauMode, s.tau) = parseTau(o.tau);
    if (!o.tauLow.empty()) {
        const auto [lowMode, low] = parseTau(o.tauLow);
        if (lowMode != s.tauMode) {
            throw std::invalid_argument("--tau-low must use the same form as --tau");
        }
        s.hysteresis = true;
        s.tauLow = low;
    }
    if (o.brickSize < 1) {
        throw std::invalid_argument("--brick must be >= 1");
    }

    const auto t0 = std::chrono::steady_clock::now();
    io::LoadOptions load;
    load.progress = terminalProgress();
    const VolumePtr v = io::loadVolume(o.input, load);
    printReaderWarnings(stderr, *v, o.verbose, "focal: warning: ");
    const double loadMs = msSince(t0);

    FeatureVolumes::BuildTimings t;
    const auto f = FeatureVolumes::build(v, s, FeatureRequest{false, true}, terminalProgress(), &t);
    const auto tb = std::chrono::steady_clock::now();
    const BrickGrid bricks = BrickGrid::build(*v, f.get(), o.brickSize);
    const double bricksMs = msSince(tb);

    const auto tw = std::chrono::steady_clock::now();
    std::filesystem::create_directories(o.outDir);
    const std::filesystem::path dir(o.outDir);
    const std::size_t n = v->voxelCount();
    {
        VolumeInfo info;
        info.valueUnit = v->info().valueUnit + "/mm";
        info.description =
            "gradient magnitude |g| (" + std::string(toString(s.gradientOperator)) + ")";
        io::writeNrrd(*Volume::fromFloat(v->geometry(), f->magnitudePart()->values, info),
                      (dir / "gradient_magnitude.nrrd").string());
    }
    {
        std::vector<std::int16_t> mask(n);
        for (std::size_t i = 0; i < n; ++i) {
            mask[i] = static_cast<std::int16_t>(f->maskData()[i]);
        }
        VolumeInfo info;
        info.valueUnit = "1";
        info.description = "boundary mask (NMS, METHOD 2)";
        io::writeNrrd(*Volume::fromInt16(v->geometry(), std::move(mask), info),
                      (dir / "boundary_mask.nrrd").string());
    }
    const double writeMs = msSince(tw);

    int skippable = 0;
    for (int id = 0; id < bricks.brickCount(); ++id) {
        skippable += bricks.brick(id).anyMask ? 0 : 1;
    }
    const ivec3 d = v->dims();
    std::printf("input: %s  %d x %d x %d  (%.1f Mvoxels)\n", o.input.c_str(), d.x, d.y, d.z,
                static_cast<double>(n) / 1e6);
    std::printf("operator: %s  sigma: %.3g mm  tau: %.4g %s/mm (%s %g)%s\n",
                toString(s.gradientOperator), s.sigmaMm, static_cast<double>(f->tauAbsolute()),
                v->info().valueUnit.c_str(), toString(s.tauMode), s.tau,
                s.hysteresis ? "  hysteresis on" : "");
    if (s.tauMode == TauMode::Auto) {
        // What the automatic tau rests on, so that a surprising mask can be traced to its cause.
        const double unit =
            static_cast<double>(f->noiseSigma()) * static_cast<double>(f->noiseGain());
        const double tau = static_cast<double>(f->tauAbsolute());
        std::printf("noise: sigma_n %.4g %s, operator gain %.4g /mm: tau = %.3g x %.4g %s/mm",
                    static_cast<double>(f->noiseSigma()), v->info().valueUnit.c_str(),
                    static_cast<double>(f->noiseGain()), unit > 0.0 ? tau / unit : 0.0, unit,
                    v->info().valueUnit.c_str());
        if (s.hysteresis) {
            std::printf(", low %.4g %s/mm", static_cast<double>(f->tauLowAbsolute()),
                        v->info().valueUnit.c_str());
        }
        std::printf("\n");
    }
    std::printf("epsilon: %.3g  max |g|: %.4g %s/mm\n", static_cast<double>(f->epsilon()),
                static_cast<double>(f->maxMagnitude()), v->info().valueUnit.c_str());
    std::printf("boundary: %.2f %%  (%llu voxels)\n", 100.0 * f->boundaryFraction(),
                static_cast<unsigned long long>(f->boundaryVoxels()));
    std::printf("bricks: %d of %d without a mask voxel (%d^3)\n", skippable, bricks.brickCount(),
                o.brickSize);
    std::printf(
        "time (ms): load %.0f  smoothing %.0f  |g| %.0f  percentile %.0f  mask %.0f  "
        "hysteresis %.0f  bricks %.0f  write %.0f\n",
        loadMs, t.smoothingMs, t.magnitudeMs, t.percentileMs, t.vectorsAndMaskMs, t.hysteresisMs,
        bricksMs, writeMs);
    std::printf("features: %.1f MiB (%.1f B/voxel)  peak memory: %.0f MiB\n",
                static_cast<double>(f->memoryBytes()) / (1024.0 * 1024.0),
                static_cast<double>(f->memoryBytes()) / static_cast<double>(n), peakRssMiB());
    std::printf("wrote: %s/{gradient_magnitude,boundary_mask}.nrrd\n", o.outDir.c_str());
    return 0;
}

}  // namespace focal::cli
