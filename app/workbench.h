// Entry of the workbench GUI (`focal` with no subcommand): options from the command line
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
    // > 0: --ui-scale, the UI scale itself (app/core/ui_scale.h, 0.5 ... 4); it wins over
    // FOCAL_UI_SCALE, which is then not read. 0: FOCAL_UI_SCALE or the monitor's content scale.
    float uiScale = 0.0f;
};

// Returns the process exit code: 0 on success, 1 when the window or GL cannot start or a script
// or screenshot fails, 2 when a load the run depends on fails (scripted / --frames runs).
int runWorkbench(const WorkbenchOptions& options);

}  // namespace focal::app
