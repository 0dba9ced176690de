// Entry point of `focal`: parses the command line; a subcommand runs headless, none opens the
// workbench. Every user error ends here as one line "focal: error: ..." and a non-zero exit code.
// METHOD: none.
#include <cstdio>
#include <exception>

#include "app/cli/commands.h"
#include "io/io_error.h"
#ifdef FOCAL_HAVE_GUI
#include "app/workbench.h"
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
#endif
    int exitCode = 0;
    focal::cli::addInfoCommand(app, exitCode);
    focal::cli::addFeaturesCommand(app, exitCode);
    focal::cli::addConvertCommand(app, exitCode);
    focal::cli::addRenderCommand(app, exitCode);
    focal::cli::addCompareCommand(app, exitCode);
    focal::cli::addStressCommand(app, exitCode);
    focal::cli::addBenchCommand(app, exitCode);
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
