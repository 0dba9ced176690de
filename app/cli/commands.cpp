// The CLI11 wiring of the headless subcommands: options, checks and the callbacks that run them.
// The only file of focal_cli that includes CLI11 (see command_options.h).
// METHOD: none (command-line surface); docs/CLI.md lists every command and option.
#include "app/cli/commands.h"

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "app/cli/command_options.h"
#include "renderer/core/render_settings.h"

namespace focal::cli {

void addInfoCommand(CLI::App& app, int& exitCode) {
    auto options = std::make_shared<InfoOptions>();
    CLI::App* cmd = app.add_subcommand(
        "info", "Load a volume and print its geometry, value statistics, histogram and warnings");
    cmd->add_option(
           "path", options->path,
           "DICOM folder or file, .nrrd/.nhdr, .nii/.nii.gz, .mha/.mhd, or phantom[:WxHxD]")
        ->required();
    cmd->add_option("--series", options->series, "DICOM folder: load this SeriesInstanceUID");
    cmd->add_flag("--strict", options->strict, "refuse gantry tilt and non-uniform slice spacing");
    cmd->add_flag("--refuse-nan", options->refuseNonFinite,
                  "refuse NaN/Inf voxels instead of replacing them");
    cmd->add_option("--bench", options->bench, "load N more times and print the load times")
        ->check(CLI::Range(0, 100));
    cmd->add_flag("--verbose", options->verbose,
                  "list every ITK/GDCM reader warning of the load, not one summary line");
    cmd->callback([options, &exitCode]() { exitCode = runInfo(*options); });
}

void addFeaturesCommand(CLI::App& app, int& exitCode) {
    auto options = std::make_shared<FeaturesOptions>();
    CLI::App* cmd =
        app.add_subcommand("features", "compute |g| and the boundary mask; write them as NRRD");
    cmd->add_option("input", options->input,
                    "DICOM folder, NRRD/NIfTI/MHA file, or phantom[:WxHxD]")
        ->required();
    cmd->add_option("--out", options->outDir, "output folder")->required();
    cmd->add_option("--operator", options->op, "gradient operator: zh (default), central, sobel");
    cmd->add_option("--sigma", options->sigmaMm, "Gaussian pre-smoothing in mm (0 = off)");
    cmd->add_option(
        "--tau", options->tau,
        "NMS threshold: value/mm (0 = the paper), a percentile p90 / 90%, or auto / auto:K "
        "(K x the noise of |g|)");
    cmd->add_option("--tau-low", options->tauLow,
                    "hysteresis low threshold (same form as --tau); --tau is then the high one");
    cmd->add_option("--brick", options->brickSize, "brick size in voxels (default 8)");
    cmd->add_option("--threads", options->threads, "TBB threads (0 = all)");
    cmd->add_flag("--verbose", options->verbose,
                  "list every ITK/GDCM reader warning of the load, not one summary line");
    cmd->callback([options, &exitCode]() { exitCode = runFeatures(*options); });
}

void addConvertCommand(CLI::App& app, int& exitCode) {
    auto options = std::make_shared<ConvertOptions>();
    CLI::App* cmd =
        app.add_subcommand("convert", "Load any input and write it as NRRD (gzip) with ITK");
    cmd->add_option("input", options->input, "any input `focal info` accepts")->required();
    cmd->add_option("output", options->output, "output .nrrd file")->required();
    cmd->add_option("--series", options->series, "DICOM folder: load this SeriesInstanceUID");
    cmd->add_flag("--strict", options->strict, "refuse gantry tilt and non-uniform slice spacing");
    cmd->add_flag("--verbose", options->verbose,
                  "list every ITK/GDCM reader warning of the load, not one summary line");
    cmd->callback([options, &exitCode]() { exitCode = runConvert(*options); });
}

void addRenderCommand(CLI::App& app, int& exitCode) {
    auto opts = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand(
        "render", "Render VOLUME headless with a preset; writes PNG (+ PFM) and frame statistics");
    cmd->add_option("volume", opts->volume,
                    "DICOM folder/file, .nrrd/.nhdr, .nii(.gz), .mha/.mhd or phantom[:WxHxD]")
        ->required();
    cmd->add_option("--preset", opts->preset,
                    "preset name (liver-dvr: the installed presets) or JSON file (schema: "
                    "presets/README.md)")
        ->required();
    cmd->add_option("--set", opts->overrides,
                    "override a preset field: json.path=value (repeatable)");
    cmd->add_option("--size", opts->size, "image size WxH (default: the preset's)");
    cmd->add_option("--out", opts->out, "8-bit PNG output");
    cmd->add_option("--float", opts->pfm, "float PFM output (linear premultiplied RGBA)");
    cmd->add_option("--stats", opts->stats, "frame statistics JSON (default: printed to stderr)");
    cmd->add_option("--mode", opts->mode, "context mode: " + validNames<ContextMode>());
    cmd->add_option("--step", opts->stepMm, "sampling step h in mm");
    cmd->add_flag("--reference", opts->reference,
                  "reference mode: double, h = s_min/16, exact TF, no jitter/termination/skipping");
    cmd->add_option("--labels", opts->labels,
                    "label volume for label objects (the CT's grid), or `phantom` for the built-in "
                    "phantom's; default: the sidecar's session.label_volume");
    cmd->add_option("--repeat", opts->repeat, "render N frames, report the median frame_ms");
    cmd->add_option("--backend", opts->backend,
                    "auto (GL on a hardware GPU, else CPU), cpu, or gl (software GL included)");
    cmd->add_option("--gl-volume-format", opts->glVolumeFormat,
                    "GL backend's volume texture: int16 (exact, default), snorm16, float32");
    cmd->add_option("--gl-gradient-format", opts->glGradientFormat,
                    "GL backend's gradient texture: int16 (exact, default), snorm16");
    cmd->add_flag("--gl-hardware-filter", opts->glHardwareFilter,
                  "GL backend: trilinear by the texture unit instead of the CPU's lerps");
    cmd->add_option("--threads", opts->threads, "limit the TBB worker threads (0: all cores)");
    cmd->add_flag("--verbose", opts->verbose,
                  "list every ITK/GDCM reader warning of the load, not one summary line");
    cmd->callback([opts, &exitCode]() { exitCode = runRender(*opts); });
}

void addCompareCommand(CLI::App& app, int& exitCode) {
    auto opts = std::make_shared<CompareOptions>();
    CLI::App* cmd = app.add_subcommand(
        "compare",
        "Render two presets on one volume; write both, their difference and metrics.json");
    cmd->add_option("a", opts->presetA, "preset A (name or JSON file)")->required();
    cmd->add_option("b", opts->presetB, "preset B (name or JSON file)")->required();
    cmd->add_option("--volume", opts->volume,
                    "DICOM folder/file, .nrrd/.nhdr, .nii(.gz), .mha/.mhd or phantom[:WxHxD]")
        ->required();
    cmd->add_option("--out", opts->out, "output directory (created)")->required();
    cmd->add_option("--size", opts->size, "image size WxH (default: preset A's)");
    cmd->add_option("--set-a", opts->setA, "override a field of A: json.path=value (repeatable)");
    cmd->add_option("--set-b", opts->setB, "override a field of B: json.path=value (repeatable)");
    cmd->add_option("--labels", opts->labels,
                    "label volume for label objects (the CT's grid), or `phantom` for the built-in "
                    "phantom's; default: each session's session.label_volume");
    cmd->add_option("--repeat", opts->repeat, "frames per preset; ms is their median")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--threads", opts->threads, "limit the TBB worker threads (0: all cores)");
    cmd->add_option("--gain", opts->gain, "scale of the viewable difference image (diff.png)");
    cmd->add_flag("--verbose", opts->verbose,
                  "list every ITK/GDCM reader warning of the load, not one summary line");
    cmd->callback([opts, &exitCode]() { exitCode = runCompare(*opts); });
}

void addStressCommand(CLI::App& app, int& exitCode) {
    auto opts = std::make_shared<StressOptions>();
    CLI::App* cmd = app.add_subcommand(
        "stress",
        "Seeded numerical stress search: every pixel finite, in [0, 1], c <= alpha, identical "
        "for 1 and N threads and with skipping on/off (exit 3 when a failure is found)");
    cmd->add_option("--seed", opts->seed, "seed of the random scenes")->capture_default_str();
    cmd->add_option("--count", opts->count, "number of random scenes (the named ones run too)")
        ->capture_default_str();
    cmd->add_option("--size", opts->size, "largest volume edge and image edge")
        ->check(CLI::Range(1, 256))
        ->capture_default_str();
    cmd->add_option("--threads", opts->threads, "thread count compared against 1 thread")
        ->check(CLI::Range(2, 256))
        ->capture_default_str();
    cmd->add_flag("--inject-nan", opts->injectNan,
                  "plant a NaN in one output pixel of the first scene (it must be found)");
    cmd->add_flag("--no-named", opts->noNamed, "skip the fixed list of named scenes");
    cmd->add_option("--out", opts->out, "directory for reproducers of failing scenes")
        ->capture_default_str();
    cmd->add_option("--replay", opts->replay,
                    "re-check the reproducer(s) in DIR (a case directory or a directory of them)");
    cmd->add_option("--case", opts->caseName, "run one scene: named/<i> or random/<seed>/<index>");
    cmd->callback([opts, &exitCode]() { exitCode = runStress(*opts); });
}

void addBenchCommand(CLI::App& app, int& exitCode) {
    auto opts = std::make_shared<BenchOptions>();
    CLI::App* cmd = app.add_subcommand(
        "bench",
        "Time against error: sweep step, termination, skipping, jitter, operator, "
        "threads, size and precision against the reference mode; CSV, Markdown, SVG");
    cmd->add_option("volumes", opts->volumes, "volume(s): file, DICOM folder or phantom[:WxHxD]")
        ->required();
    cmd->add_option("--presets", opts->presets,
                    "preset names or JSON files (default: liver-{boundary,dmip,iso,dvr})")
        ->delimiter(',');
    cmd->add_option("--out", opts->out, "output directory (created)")->required();
    cmd->add_option("--size", opts->size, "image size WxH (default 512x512, --quick 256x256)");
    cmd->add_option("--views", opts->views, "views per point")->check(CLI::Range(1, 9));
    cmd->add_option("--repeat", opts->repeat, "timed frames per view")->check(CLI::Range(1, 50));
    cmd->add_flag("--quick", opts->quick, "256x256, 2 views, 1 timed frame each, no size sweep");
    cmd->add_flag("--no-convergence", opts->noConvergence, "skip the convergence study");
    cmd->add_option("--backend", opts->backend,
                    "cpu, gl (the default and step rows on GL) or both (CPU rows and GL rows side "
                    "by side); errors always against the CPU reference");
    cmd->add_option("--doc", opts->doc, "also write the full report to this Markdown file");
    cmd->add_option("--stress-log", opts->stressLog,
                    "include the summary line of this `focal stress` output in the report");
    cmd->add_flag("--verbose", opts->verbose,
                  "list every ITK/GDCM reader warning of the load, not one summary line");
    cmd->callback([opts, &exitCode, cmd]() {
        std::string line = "focal bench";
        for (const std::string& v : opts->volumes) {
            line += " " + v;
        }
        for (const auto* opt : cmd->get_options()) {
            if (opt->count() > 0 && !opt->get_positional() && opt->get_name() != "--help") {
                const std::string name = opt->get_name();
                line += " " + name;
                if (name != "--quick" && name != "--no-convergence" && name != "--verbose") {
                    std::string joined;
                    for (const std::string& r : opt->results()) {
                        joined += (joined.empty() ? "" : ",") + r;
                    }
                    line += " " + joined;
                }
            }
        }
        opts->commandLine = line;
        exitCode = runBench(*opts);
    });
}

void addHeadlessCommands(CLI::App& app, int& exitCode) {
    addInfoCommand(app, exitCode);
    addFeaturesCommand(app, exitCode);
    addConvertCommand(app, exitCode);
    addRenderCommand(app, exitCode);
    addCompareCommand(app, exitCode);
    addStressCommand(app, exitCode);
    addBenchCommand(app, exitCode);
}

int runHeadless(const std::vector<std::string>& args) {
    CLI::App app{"focal"};
    int exitCode = -1;
    addHeadlessCommands(app, exitCode);
    std::vector<const char*> argv{"focal"};
    for (const std::string& a : args) {
        argv.push_back(a.c_str());
    }
    app.parse(static_cast<int>(argv.size()), argv.data());
    return exitCode;
}

}  // namespace focal::cli
