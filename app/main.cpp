// Entry point of `focal`: parses the command line; a subcommand runs headless, none opens the
// workbench. Every user error ends here as one line "focal: error: ..." (or CLI11's "--flag: ...")
// and a non-zero exit code. METHOD: none.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "app/cli/commands.h"
#include "io/io_error.h"
#ifdef FOCAL_HAVE_GUI
#include "app/core/ui_scale.h"
#include "app/workbench.h"
#endif

#ifdef FOCAL_HAVE_GUI
namespace {

// --ui-scale S: parsed by the same function as FOCAL_UI_SCALE (one rule for both), but a bad
// value on the command line is an error, named after the flag (CLI11 prefixes "--ui-scale: ").
std::string checkUiScale(const std::string& text) {
    std::string error;
    if (!text.empty() && focal::app::parseUiScaleOverride(text.c_str(), error)) {
        return "";
    }
    char range[48];  // parseUiScaleOverride's range: 0.5 (fixed there) ... kMaxUiScale
    std::snprintf(range, sizeof range, "[0.5, %g]", double(focal::app::kMaxUiScale));
    return std::string("expected a number in ") + range + ", got '" + text + "'";
}

}  // namespace
#endif

int main(int argc, char** argv) {
    CLI::App app{
        "focal: focal region-based volume rendering of CT data.\n"
        "Without a subcommand it opens the workbench on INPUT (default: the built-in phantom).\n"
        "INPUT is a DICOM folder, a DICOM file, .nrrd/.nhdr, .nii/.nii.gz, .mha/.mhd, or "
        "phantom[:WxHxD]."};
    app.require_subcommand(0, 1);
#ifdef FOCAL_HAVE_GUI
    focal::app::WorkbenchOptions gui;  // top-level options: the workbench (docs/GUI.md)
    app.add_option("input", gui.input, "volume to open in the workbench")->capture_default_str();
    app.add_option("--frames", gui.frames, "render N frames after loading, then exit")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--screenshot", gui.screenshotPng, "write the last frame to this PNG");
    app.add_option("--script", gui.scriptFile, "run the workbench steps in FILE, then exit");
    app.add_option_function<std::string>(
           "--ui-scale",
           [&gui](const std::string& text) {
               std::string error;
               gui.uiScale = focal::app::parseUiScaleOverride(text.c_str(), error).value_or(0.0f);
           },
           "UI scale S in [0.5, 4] (high DPI); wins over FOCAL_UI_SCALE")
        ->type_name("S")
        ->check(CLI::Validator(checkUiScale, "", "ui-scale"));
#endif
    int exitCode = 0;
    focal::cli::addHeadlessCommands(app, exitCode);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const focal::io::IoError& e) {
        std::fprintf(stderr, "focal: error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "focal: error: %s\n", e.what());
        return 1;
    }
    if (app.get_subcommands().empty()) {
#ifdef FOCAL_HAVE_GUI
        return focal::app::runWorkbench(gui);
#else
        std::fprintf(stderr, "focal: built without the workbench (FOCAL_BUILD_GUI=OFF)\n");
        return 1;
#endif
    }
    return exitCode;
}
