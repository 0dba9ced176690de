// The workbench panels: free functions drawXxxPanel(AppState&, ...) returning "changed", no
// statics; their own UI-only state lives in the structs below, owned by the workbench
// (docs/GUI.md). METHOD sections are named in each control's tooltip.
#pragma once

#include <imgui.h>

#include <filesystem>
#include <string>
#include <vector>

#include "app/core/app_state.h"
#include "app/core/load_task.h"
#include "app/gui/tf_editor.h"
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
    bool browseForLabels = false;  // the browser fills (and double-click loads) the label path
    std::string labelPathInput;    // the optional label volume of the current volume
    // Set by the panel, consumed by the workbench:
    bool loadRequested = false;
    std::string requestPath;
    io::LoadOptions requestOptions;
    bool labelLoadRequested = false;  // load labelRequestPath for the current volume
    std::string labelRequestPath;
    bool clearLabelsRequested = false;
    bool cancelLabels = false;
};

// `labelLoading` is the task that loads label volumes (LoadTask + labelVolumeLoader).
bool drawDataPanel(AppState& state, const LoadTask& loading, const LoadTask& labelLoading,
                   DataPanelState& ui, bool& cancel);
// Window/level presets and sliders, slice indices, the 3D cursor (paper §6 slice navigator).
bool drawSlicePanel(AppState& state);
// Camera: projection, standard views, reset.
bool drawViewPanel(AppState& state);
// Context mode and parameters, context off, front treatment, context TF (METHOD §5).
bool drawContextPanel(AppState& state);
// Focal shape, pose, mode, focal TF (METHOD §6).
bool drawFocalPanel(AppState& state);
// Sampling, skipping, reference mode, debug views (METHOD §1, §4, §7).
bool drawRenderingPanel(AppState& state);
// Gradient operator, sigma, tau, hysteresis, contour source (METHOD §2).
bool drawFeaturesPanel(AppState& state);

// Transfer function editors for the context and the focal region.
struct TfPanelState {
    TfEditorState context;
    TfEditorState focal;
    int tab = 0;  // 0 context, 1 focal
};
bool drawTfPanel(AppState& state, TfPanelState& ui);

// Presets and sessions: presets/*.json listed at run time, paper figures first,
// and load/save of whole sessions. The workbench fills presetDirs and viewport*.
struct PresetsPanelState {
    std::vector<std::filesystem::path> presetDirs;
    std::vector<std::filesystem::path> presets;  // listed from presetDirs
    double listedAtS = -1e9;                     // relisted every few seconds
    char sessionPath[512] = "focal-session.json";
    std::string message;
    bool messageIsError = false;
    int viewportW = 512;
    int viewportH = 512;
};
// Returns true when the scene or camera changed (a preset or session was loaded).
bool drawPresetsPanel(AppState& state, PresetsPanelState& ui, double nowS);
// Loads `path` into the state; "" or the error. Shared by the panel and `load-preset`.
std::string loadPresetFile(AppState& state, const std::filesystem::path& path, double aspect,
                           std::string& warnings);

// A/B comparison controls; the workbench renders and shows the images.
struct AbPanelState {
    bool open = false;
    bool haveB = false;
    RenderScene b;  // setting B; A is the current scene; one camera
    std::string bName;
    int mode = 0;  // 0 side by side, 1 split screen
    float split = 0.5f;
    float gain = 10.0f;
    bool requested = false;  // set by the panel: render the comparison now
};
void drawAbPanel(AppState& state, AbPanelState& ui);

// Rulers: the placing toggle and the list (name, length, points in mm, delete), docs/GUI.md.
bool drawMeasurementsPanel(AppState& state);
// A ruler's line from a to b (screen points) with its label beside the midpoint.
void drawRulerOverlay(ImDrawList* draw, ImVec2 a, ImVec2 b, const char* label, float uiScale);

// Keyboard shortcuts and mouse gestures.
void drawHelpWindow(AppState& state);

}  // namespace focal::app
