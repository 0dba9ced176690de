// Entry point of `focal`: parses the command line; a subcommand runs headless, none opens the
// workbench. Every user error ends here as one line "focal: error: ..." and a non-zero exit code.
// METHOD: none.
#include <cstdio>
#include <exception>

#include "app/cli/commands.h"
#include "io/io_error.h"

int main(int argc, char** argv) {
    CLI::App app{
        "focal: focal region-based volume rendering of CT data.\n"
        "Without a subcommand it opens the workbench on INPUT (default: the built-in phantom).\n"
        "INPUT is a DICOM folder, a DICOM file, .nrrd/.nhdr, .nii/.nii.gz, .mha/.mhd, or phantom[:WxHxD]."};
    app.require_subcommand(0, 1);
    int exitCode = 0;
    focal::cli::addInfoCommand(app, exitCode);
    focal::cli::addConvertCommand(app, exitCode);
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
        std::fprintf(stderr, "focal: the workbench is not built yet; try `focal info phantom`\n");
        return 1;
    }
    return exitCode;
}
