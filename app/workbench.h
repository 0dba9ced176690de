// Entry of the workbench GUI (`focal` with no subcommand, issue 6): options from the command line
// and runWorkbench, which owns the window, the ImGui context and the main loop.
// METHOD: none. --frames counts frames after the startup load has finished (or failed).
#pragma once

#include <string>

namespace focal::app {

struct WorkbenchOptions {
    std::string input = "phantom";  // a file, DICOM folder or phantom[:WxHxD]
    int frames = 0;                 // > 0: render this many frames, then exit
    std::string screenshotPng;      // non-empty: write the last frame here before exiting
    std::string scriptFile;         // non-empty: run these steps, then exit
    int width = 1280;
    int height = 800;
};

// Returns the process exit code: 0 on success, 1 when the window or GL cannot start or a script
// or screenshot fails, 2 when a load the run depends on fails (scripted / --frames runs).
int runWorkbench(const WorkbenchOptions& options);

}  // namespace focal::app
