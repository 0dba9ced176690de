// The workbench panels: free functions drawXxxPanel(AppState&, ...) returning "changed", no
// statics; their own UI-only state lives in the structs below, owned by the workbench (issue 6 item
// 4). METHOD sections are named in each control's tooltip.
#pragma once

#include <string>
#include <vector>

#include "app/core/app_state.h"
#include "app/core/load_task.h"
#include "io/volume_loader.h"

namespace focal::app {

// UI state of the Data panel: the path being typed, the in-app file browser, the series picker,
// and the load the user asked for (the workbench starts it).
struct DataPanelState {
    std::string pathInput;
    std::string browseDir;
    std::vector<std::string> browseEntries;  // names in browseDir, folders end with '/'
    std::string browseListedFor;             // browseDir when browseEntries was listed
    std::vector<io::SeriesInfo> series;      // DICOM series of pathInput when it is a folder
    std::string seriesListedFor;
    int seriesPick = 0;
    bool showBrowser = false;
    // Set by the panel, consumed by the workbench:
    bool loadRequested = false;
    std::string requestPath;
    io::LoadOptions requestOptions;
};

bool drawDataPanel(AppState& state, const LoadTask& loading, DataPanelState& ui, bool& cancel);
// Window/level presets and sliders, slice indices, the 3D cursor (paper §6 slice navigator).
bool drawSlicePanel(AppState& state);
// Camera: projection, standard views, reset (issue 6 item 1).
bool drawViewPanel(AppState& state);
// Context mode and parameters, context off, front treatment, context TF (METHOD §5).
bool drawContextPanel(AppState& state);
// Focal shape, pose, mode, focal TF (METHOD §6).
bool drawFocalPanel(AppState& state);
// Sampling, skipping, reference mode, debug views (METHOD §1, §4, §7).
bool drawRenderingPanel(AppState& state);
// Keyboard shortcuts and mouse gestures.
void drawHelpWindow(AppState& state);

}  // namespace focal::app
