// `focal compare A.json B.json --volume V --out DIR`: renders both presets (each with its session's
// label volume) on one volume; writes both, a signed (PFM) and a viewable difference, side by side,
// metrics.json (METHOD §4: RMSE, max, PSNR, SSIM, alpha error, covered pixels; ms: median render).
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "app/cli/cli_common.h"
#include "app/cli/command_options.h"
#include "app/core/compare.h"
#include "app/core/preset_lookup.h"
#include "io/image_io.h"
#include "io/preset_io.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/eval/image_metrics.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"

namespace focal::cli {
namespace {

struct Rendered {
    io::Preset preset;
    Image image;
    double medianMs = 0.0;
    FrameStats stats;
};

// A preset file, its warnings printed once.
io::Preset loadAndWarn(const std::string& path, const std::vector<std::string>& overrides) {
    io::PresetLoad loaded = io::loadPreset(path, overrides);
    for (const std::string& w : loaded.warnings) {
        std::fprintf(stderr, "focal: warning: %s\n", w.c_str());
    }
    for (const std::string& w : loaded.preset.settings.validate()) {
        std::fprintf(stderr, "focal: warning: %s (%s)\n", w.c_str(), path.c_str());
    }
    return std::move(loaded.preset);
}

// One preset on the volume through renderPresetImage (app/core/compare.h), as `focal render`:
// with --labels, else the label volume its session recorded (session.label_volume), else none.
Rendered renderPreset(const io::Preset& preset, const std::string& path, const CompareOptions& o,
                      const VolumePtr& volume, const VolumePtr& labelsOption, int width,
                      int height) {
    Rendered r;
    r.preset = preset;
    VolumePtr labels = labelsOption;
    if (!labels) {
        std::vector<std::string> warnings;
        labels =
            resolveSessionLabels("", path, recordedLabels(preset), o.volume, *volume, warnings);
        for (const std::string& w : warnings) {
            std::fprintf(stderr, "focal: warning: %s\n", w.c_str());
        }
    }
    app::RenderedPreset rendered = app::renderPresetImage(r.preset, volume, labels.get(), width,
                                                          height, o.repeat, terminalProgress());
    r.image = std::move(rendered.image);
    r.medianMs = rendered.medianMs;
    r.stats = rendered.stats;
    return r;
}

// A | B | difference, each composited as its PNG would be.
io::Rgba8Image sideBySide(const Rendered& a, const Rendered& b, const Image& diff) {
    const int w = a.image.width();
    const int h = a.image.height();
    const std::vector<std::uint8_t> pa = a.image.toRgba8(a.preset.image.background);
    const std::vector<std::uint8_t> pb = b.image.toRgba8(b.preset.image.background);
    const std::vector<std::uint8_t> pd = diff.toRgba8();
    io::Rgba8Image out;
    out.width = 3 * w;
    out.height = h;
    out.pixels.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(h) * 4u);
    const auto row = static_cast<std::size_t>(w) * 4u;
    for (int y = 0; y < h; ++y) {
        const auto src = static_cast<std::size_t>(y) * row;
        const auto dst = static_cast<std::size_t>(y) * 3u * row;
        std::copy_n(pa.begin() + static_cast<std::ptrdiff_t>(src), row,
                    out.pixels.begin() + static_cast<std::ptrdiff_t>(dst));
        std::copy_n(pb.begin() + static_cast<std::ptrdiff_t>(src), row,
                    out.pixels.begin() + static_cast<std::ptrdiff_t>(dst + row));
        std::copy_n(pd.begin() + static_cast<std::ptrdiff_t>(src), row,
                    out.pixels.begin() + static_cast<std::ptrdiff_t>(dst + 2u * row));
    }
    return out;
}

}  // namespace

int runCompare(const CompareOptions& given) {
    CompareOptions o = given;  // preset names become the files they name
    o.presetA = app::resolvePreset(given.presetA).string();
    o.presetB = app::resolvePreset(given.presetB).string();
    std::optional<tbb::global_control> threads;
    if (o.threads > 0) {
        threads.emplace(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(o.threads));
    }
    const std::filesystem::path dir(o.out);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) {
        throw io::IoError(o.out, "cannot create the output directory: " + ec.message());
    }
    const io::Preset presetA = loadAndWarn(o.presetA, o.setA);
    const io::Preset presetB = loadAndWarn(o.presetB, o.setB);
    // Both images get one size: --size, else preset A's.
    int width = presetA.image.width;
    int height = presetA.image.height;
    if (!o.size.empty()) {
        if (std::sscanf(o.size.c_str(), "%dx%d", &width, &height) != 2 || width < 1 || height < 1 ||
            width > 16384 || height > 16384) {
            throw std::invalid_argument("--size: expected WxH with 1 <= W, H <= 16384, got '" +
                                        o.size + "'");
        }
    }
    // A recorded label file that is missing fails before the (possibly slow) volume load.
    for (const auto& [path, preset] :
         {std::pair{&o.presetA, &presetA}, std::pair{&o.presetB, &presetB}}) {
        const std::optional<io::SessionLabels> recorded = recordedLabels(*preset);
        if (o.labels.empty() && recorded && recorded->source == io::SessionLabels::Source::File) {
            requireSessionLabelFile(*path, *recorded);
        }
    }
    io::LoadOptions lo;
    lo.progress = terminalProgress();
    const VolumePtr volume = io::loadVolume(o.volume, lo);
    printReaderWarnings(stderr, *volume, o.verbose, "focal: warning: ");
    // --labels (a file, or phantom) replaces both sessions' records; loaded once for both.
    std::vector<std::string> unused;  // the warnings are about records, which --labels replaces
    const VolumePtr labels =
        o.labels.empty() ? nullptr
                         : resolveSessionLabels(o.labels, o.presetA, {}, o.volume, *volume, unused);
    const Rendered a = renderPreset(presetA, o.presetA, o, volume, labels, width, height);
    const Rendered b = renderPreset(presetB, o.presetB, o, volume, labels, width, height);

    const app::Comparison cmp = app::compareRenders(a.image, b.image, o.gain);
    const ImageMetrics& m = cmp.metrics;
    const Image& signedDiff = cmp.signedDiff;
    const Image& visual = cmp.visual;
    io::writePng(dir / "a.png", a.image, a.preset.image.background);
    io::writePng(dir / "b.png", b.image, b.preset.image.background);
    io::writePfm(dir / "a.pfm", a.image);
    io::writePfm(dir / "b.pfm", b.image);
    io::writePfm(dir / "diff.pfm", signedDiff);
    io::writePng(dir / "diff.png", visual);
    io::writePng(dir / "side_by_side.png", sideBySide(a, b, visual));

    std::ostringstream js;
    js << "{\n";
    js << "  \"volume\": " << jsonString(o.volume) << ",\n";
    js << "  \"a\": " << jsonString(o.presetA) << ",\n";
    js << "  \"b\": " << jsonString(o.presetB) << ",\n";
    js << "  \"width\": " << width << ",\n  \"height\": " << height << ",\n";
    js << "  \"a_ms\": " << jsonNumber(a.medianMs) << ",\n";
    js << "  \"b_ms\": " << jsonNumber(b.medianMs) << ",\n";
    js << "  \"repeat\": " << std::max(1, o.repeat) << ",\n";
    js << "  \"covered_pixels\": " << m.coveredPixels << ",\n";
    js << "  \"rmse\": " << jsonNumber(m.rmse) << ",\n";
    js << "  \"max_abs\": " << jsonNumber(m.maxAbs) << ",\n";
    js << "  \"psnr_db\": " << jsonNumber(m.psnrDb) << ",\n";
    js << "  \"ssim\": " << (m.ssim ? jsonNumber(*m.ssim) : "null") << ",\n";
    js << "  \"ssim_full\": " << (m.ssimFull ? jsonNumber(*m.ssimFull) : "null") << ",\n";
    js << "  \"alpha_rmse\": " << jsonNumber(m.alphaRmse) << ",\n";
    js << "  \"alpha_max_abs\": " << jsonNumber(m.alphaMaxAbs) << ",\n";
    js << "  \"diff_gain\": " << jsonNumber(static_cast<double>(o.gain)) << "\n}\n";
    const std::filesystem::path metricsPath = dir / "metrics.json";
    std::ofstream f(metricsPath);
    f << js.str();
    if (!f) {
        throw io::IoError(metricsPath.string(), "could not write the metrics file");
    }
    std::printf("%s", js.str().c_str());
    return 0;
}

}  // namespace focal::cli
