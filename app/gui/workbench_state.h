// Workbench: the state of one workbench run (window, loads, 3D view requests, script runner,
// exports, A/B job, remembered settings) and the functions of the main loop, one concern a file.
// METHOD: none. The loop runs one script step a frame; a screenshot waits 2 frames.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/core/app_state.h"
#include "app/core/autosave.h"
#include "app/core/load_task.h"
#include "app/core/orbit_controller.h"
#include "app/core/render_service.h"
#include "app/core/script.h"
#include "app/core/ui_scale.h"
#include "app/core/undo_history.h"
#include "app/gui/gl.h"
#include "app/gui/gl_texture.h"
#include "app/gui/panels.h"
#include "app/gui/slice_view.h"
#include "app/workbench.h"
#include "io/preset_io.h"
#include "io/volume_loader.h"
#include "renderer/core/frame_stats.h"
#include "renderer/eval/image_metrics.h"

namespace focal::app {

// One A/B comparison, rendered off the UI thread through `focal compare`'s code.
struct AbResult {
    io::Preset a;  // both record (and render with) the labels of the time they were started
    io::Preset b;
    std::vector<std::uint8_t> rgbaA, rgbaB, rgbaDiff;
    int width = 0;
    int height = 0;
    ImageMetrics metrics;
    double msA = 0.0;
    double msB = 0.0;
    std::string error;
};

struct Workbench {
    WorkbenchOptions options;
    GLFWwindow* window = nullptr;
    AppState state;
    LoadTask loader;
    LoadTask labelLoader;       // label volumes for the current volume (Data panel, sessions)
    VolumePtr labelsForVolume;  // the volume the running label load is for; null: none pending
    std::optional<LabelFileRequest> labelCheck;  // the session the running label load is for
    DataPanelState dataUi;
    UndoHistory<EditableState> undo;
    std::array<SliceTexture, 3> sliceTextures;
    std::array<ViewReport, 3> sliceReports;
    ViewReport viewportReport;
    std::vector<std::string> drops;  // filled by the GLFW drop callback
    bool editedThisFrame = false;
    bool sceneEditedThisFrame = false;

    // 3D view: the render service, its texture and what was last requested / shown.
    std::unique_ptr<RenderService> renderer;
    GlTexture viewTexture{true};
    const Volume* requestedVolume = nullptr;
    const Volume* requestedLabels = nullptr;
    std::uint64_t requestedSceneVersion = ~std::uint64_t(0);
    OrbitPose requestedPose;
    int requestedW = 0;
    int requestedH = 0;
    RenderBackend requestedBackend = RenderBackend::Auto;
    std::uint64_t requestedSerial = 0;
    std::uint64_t shownSerial = 0;
    int shownDownscale = 0;
    FrameStats shownStats;
    std::string shownBackend = "cpu";  // what drew the shown frame (RenderedFrame::backend)
    std::string shownGlRenderer;       // its GL renderer string when GL drew it, else ""
    bool shownInteracting = false;     // an adaptive-quality level of an interaction
    bool requestedInteracting = false;
    char viewStatus[192] = "";

    // Script runner.
    std::vector<ScriptStep> script;
    std::size_t nextStep = 0;
    bool waitingForLoad = false;
    int waitFrames = 0;
    std::string pendingShot;
    int shotCountdown = 0;
    std::string captureThisFrame;
    int exitCode = 0;
    bool startupLoadDone = false;
    int framesAfterStart = 0;
    int screenshotCounter = 0;
    std::vector<double> frameMs;  // UI frame times after the startup load (non-interactive runs)
    std::vector<double> busyFrameMs;  // the subset while the 3D view was rendering
    double lastFrameTime = 0.0;

    // UI state of the panels that edit presets, transfer functions and the A/B comparison.
    TfPanelState tfUi;
    PresetsPanelState presetsUi;
    AbPanelState abUi;
    std::map<std::string, bool> panelsOpen;  // collapsing header -> open (remembered)

    // The newest full-quality 3D image (what exports write) and its request.
    std::vector<std::uint8_t> fullRgba;
    int fullW = 0;
    int fullH = 0;
    std::uint64_t fullSerial = 0;
    std::string fullBackend = "cpu";  // what drew it, for the sidecar's session.render
    std::string fullGlRenderer;
    std::string pendingExport;  // a view PNG waiting for the settled full-quality image
    int turntableFrames = 0;    // > 0: a turntable export is running
    int turntableIndex = 0;
    std::string turntableDir;
    double turntableStartYaw = 0.0;

    // A/B comparison job and its textures.
    std::future<AbResult> abJob;
    AbResult ab;
    GlTexture abTexA{true}, abTexB{true}, abTexDiff{true};
    std::uint64_t abSceneVersion = ~std::uint64_t(0);
    OrbitPose abPose;
    std::string abScriptPrefix;  // a `compare` step waits for the result and writes sessions
    bool abScriptWaiting = false;

    // Latency of a scripted focal move: to the first updated picture and to full quality.
    bool latencyArmed = false;
    bool latencyWaiting = false;
    double latencyT0 = 0.0;
    std::uint64_t latencySerial = 0;
    double latencyFirstMs = -1.0;
    int latencyFirstLevel = 0;
    std::vector<double> latencyFirst, latencyFull;

    // Settings remembered between interactive runs.
    bool persist = false;
    std::filesystem::path settingsPath;
    io::UserSettings settings;
    UiScale scale;                       // the style and fonts now applied (ui_scale.h)
    std::optional<float> scaleOverride;  // --ui-scale, else FOCAL_UI_SCALE
    double waitForStartS = 0.0;          // `wait-for FILE`: when the wait began

    // Autosave (workbench_autosave.cpp): this process's file, what was last saved, the crashed
    // sessions offered at start, and the one being restored (applied once its volume is loaded).
    std::unique_ptr<AutosaveSlot> autosave;
    AutosaveDebounce autosaveDebounce;
    std::string autosaveSavedText;
    std::string
        autosaveSeen;  // the state's fingerprint the last frame (a change restarts the delay)
    std::vector<RecoveryCandidate> recovery;
    std::optional<RecoveryCandidate> restoring;
};

// ---- messages (workbench_state.cpp) ----
void addMessage(Workbench& wb, const std::string& message);
// Prints the error and keeps the first non-zero exit code.
void fail(Workbench& wb, int code, const std::string& message);

// ---- loading volumes and label volumes (workbench_loading.cpp) ----
void startLoad(Workbench& wb, const std::string& path, io::LoadOptions options);
// A label volume for the current volume; the result is applied by pollLabelLoad.
bool startLabelLoad(Workbench& wb, const std::string& path);
// The label file a loaded session records (state.labelRequest, set by applySessionLabels).
void startSessionLabelLoad(Workbench& wb);
// A label load asked for or still to be installed (scripts wait for it: the next step sees it).
bool labelLoadPending(const Workbench& wb);
void pollLabelLoad(Workbench& wb);
void pollLoad(Workbench& wb);

// ---- the script runner (workbench_script.cpp) ----
void runScriptStep(Workbench& wb);
bool scriptFinished(const Workbench& wb);

// ---- the 3D view's requests and frames (workbench_render.cpp) ----
// True when the newest request's full-quality image is on screen (or there is nothing to render).
bool renderSettled(const Workbench& wb);
void updateRender(Workbench& wb);

// ---- exports: the 3D view's image + session sidecar, turntable (workbench_export.cpp) ----
void processExports(Workbench& wb);

// ---- screenshots: back buffer, layout file, sidecar (workbench_capture.cpp) ----
void capture(Workbench& wb, const std::string& path);

// ---- the A/B comparison window and its job (ab_window.cpp) ----
void updateAb(Workbench& wb);
void drawAbWindow(Workbench& wb);

// ---- autosave and recovery (workbench_autosave.cpp) ----
// Takes this process's autosave file and looks for crashed sessions to offer (interactive runs,
// or any run with FOCAL_STATE_DIR set); SIGINT, SIGTERM and SIGHUP end the loop (exitSignalled).
void startAutosave(Workbench& wb);
// Each frame: saves AutosaveDebounce::kDelayS after the last change; applies a pending restore
// once its volume is current.
void updateAutosave(Workbench& wb, double nowS);
// The "Restore the previous session?" modal while crashed sessions wait for an answer.
void drawRecoveryPrompt(Workbench& wb);
bool exitSignalled();
// At exit: a signal saves the session now and keeps it for recovery; a clean exit removes it.
void finishAutosave(Workbench& wb);

// ---- keyboard shortcuts (shortcuts.cpp) ----
void handleShortcuts(Workbench& wb);

// ---- the fixed four-up layout: menu, controls, slice windows, status bar (workbench_layout.cpp)
void drawFrame(Workbench& wb);

// ---- style, fonts and the UI scale (ui_style.cpp) ----
// Re-applies style and fonts when the scale changed (a monitor with another content scale, or
// the window moved between framebuffer scales); called between frames. `backendReady`: the GL
// backend exists and must re-upload the font atlas.
void updateUiScale(Workbench& wb, bool backendReady);

}  // namespace focal::app
