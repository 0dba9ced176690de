// The workbench main loop (issue 6): GLFW + GL 3.3 core + ImGui 1.86, the fixed four-up layout,
// high-DPI scaling, shortcuts, drops, background loading (volumes, label volumes), exports, A/B,
// settings file, script runner. One script step per frame; a screenshot waits 2 frames.
#include "app/workbench.h"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/compare.h"
#include "app/core/app_state.h"
#include "app/core/load_task.h"
#include "app/core/render_service.h"
#include "app/core/script.h"
#include "app/core/session.h"
#include "app/core/settings_keys.h"
#include "app/core/settings_store.h"
#include "app/core/ui_scale.h"
#include "app/core/undo_history.h"
#include "app/core/window_presets.h"
#include "app/gui/gl.h"
#include "app/gui/gl_texture.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"
#include "app/gui/screenshot.h"
#include "app/gui/slice_view.h"
#include "app/gui/viewport.h"
#include "io/image_io.h"
#include "io/preset_io.h"
#include "io/volume_loader.h"

namespace focal::app {

namespace {

// [SECTION] state of one workbench run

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
    std::uint64_t requestedSerial = 0;
    std::uint64_t shownSerial = 0;
    int shownDownscale = 0;
    FrameStats shownStats;
    char viewStatus[96] = "";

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

    // Panels added for issue 6 items 4-6.
    TfPanelState tfUi;
    PresetsPanelState presetsUi;
    AbPanelState abUi;
    std::map<std::string, bool> panelsOpen;  // collapsing header -> open (remembered)

    // The newest full-quality 3D image (what exports write) and its request.
    std::vector<std::uint8_t> fullRgba;
    int fullW = 0;
    int fullH = 0;
    std::uint64_t fullSerial = 0;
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
};

void addMessage(Workbench& wb, const std::string& message) {
    addMessage(wb.state, message);
}

void fail(Workbench& wb, int code, const std::string& message) {
    std::fprintf(stderr, "focal: error: %s\n", message.c_str());
    if (wb.exitCode == 0) {
        wb.exitCode = code;
    }
}

// [SECTION] loading

void startLoad(Workbench& wb, const std::string& path, io::LoadOptions options) {
    addMessage(wb.state, "loading " + displayName(path));
    wb.loader.start(
        path,
        [options](const std::string& p, const ProgressCallback& progress) {
            io::LoadOptions o = options;
            o.progress = progress;
            return io::loadVolume(p, o);
        },
        builtInLabels);
}

// A label volume for the current volume; the result is applied by pollLabelLoad.
bool startLabelLoad(Workbench& wb, const std::string& path) {
    wb.labelCheck.reset();
    if (!wb.state.hasVolume()) {
        wb.state.lastError = path + ": load a volume before its label volume";
        return false;
    }
    addMessage(wb.state, "loading labels " + displayName(path));
    wb.labelsForVolume = wb.state.data.volume;
    wb.labelLoader.start(path, labelVolumeLoader(wb.labelsForVolume));
    return true;
}

// The label file a loaded session records (state.labelRequest, set by applySessionLabels).
void startSessionLabelLoad(Workbench& wb) {
    LabelFileRequest request = std::move(*wb.state.labelRequest);
    wb.state.labelRequest.reset();
    if (startLabelLoad(wb, request.path)) {
        wb.labelCheck = std::move(request);
    }
}

// A label load asked for or still to be installed (scripts wait for it: the next step sees it).
bool labelLoadPending(const Workbench& wb) {
    return wb.labelsForVolume != nullptr || wb.state.labelRequest.has_value();
}

void pollLabelLoad(Workbench& wb) {
    std::optional<LoadResult> result = wb.labelLoader.poll();
    if (!result) {
        return;
    }
    const std::string error =
        applyLabelLoad(wb.state, std::move(*result), wb.labelsForVolume.get());
    wb.labelsForVolume.reset();
    const std::optional<LabelFileRequest> check = std::move(wb.labelCheck);
    wb.labelCheck.reset();
    if (!error.empty()) {
        addMessage(wb.state, error);
        if (check) {  // a session's labels: said on stderr too (scripts, terminals)
            std::fprintf(stderr, "focal: warning: %s: %s\n", check->sessionPath.c_str(),
                         error.c_str());
        }
        return;
    }
    const LoadedLabels& labels = wb.state.data.labels;
    addMessage(wb.state, "labels " + labels.name + ": " + std::to_string(labels.present.size()) +
                             " label values");
    if (check && check->expectedHash != 0 && labels.volume->contentHash() != check->expectedHash) {
        // As `focal render` warns: the labels load, the view is not the session's.
        const std::string warning =
            check->sessionPath +
            ": session.label_volume.content_hash: the session was saved "
            "with label hash " +
            io::hashToHex(check->expectedHash) + " (expected), but " + check->path + " has hash " +
            io::hashToHex(labels.volume->contentHash()) +
            " (actual); the view will differ from the one the session was saved with";
        addMessage(wb.state, warning);
        std::fprintf(stderr, "focal: warning: %s\n", warning.c_str());
    }
}

void pollLoad(Workbench& wb) {
    std::optional<LoadResult> result = wb.loader.poll();
    if (!result) {
        return;
    }
    const bool scripted = wb.waitingForLoad || !wb.startupLoadDone;
    if (result->loaded.volume) {
        installVolume(wb.state, std::move(result->loaded));
        if (wb.persist) {
            if (const WindowPreset* preset = findWindowPreset(wb.settings.windowPreset)) {
                wb.state.edit.window = preset->window;  // the last W/L preset the user chose
            }
        }
        wb.state.lastError.clear();
        wb.undo.reset(wb.state.edit);
        char line[160];
        std::snprintf(line, sizeof line, "loaded %s in %.2f s", wb.state.data.name.c_str(),
                      result->seconds);
        addMessage(wb.state, line);
    } else {
        // The current volume stays; the error is shown in the Data panel.
        wb.state.lastError = result->cancelled ? "load cancelled" : result->error;
        addMessage(wb.state, wb.state.lastError);
        if (scripted && !result->cancelled && (wb.options.frames > 0 || !wb.script.empty())) {
            fail(wb, 2, result->error);
        }
    }
    wb.waitingForLoad = false;
    wb.startupLoadDone = true;
}

// [SECTION] script steps

void runScriptStep(Workbench& wb) {
    if (wb.waitingForLoad || wb.loader.running() || !wb.startupLoadDone || labelLoadPending(wb)) {
        return;
    }
    if (wb.waitFrames > 0) {
        --wb.waitFrames;
        return;
    }
    if (!wb.pendingShot.empty() || !wb.pendingExport.empty() || wb.turntableFrames > 0 ||
        wb.abScriptWaiting) {
        return;  // the screenshot / export / comparison of the previous step is still running
    }
    if (wb.nextStep >= wb.script.size()) {
        return;
    }
    const ScriptStep& step = wb.script[wb.nextStep++];
    const std::string where = wb.options.scriptFile + ":" + std::to_string(step.line) + ": ";
    AppState& st = wb.state;
    wb.waitFrames = 1;
    switch (step.op) {
        case ScriptOp::Load:
            startLoad(wb, step.text, io::LoadOptions{});
            wb.waitingForLoad = true;
            break;
        case ScriptOp::Set: {
            const std::string error = applySetting(st, step.key, step.text);
            if (!error.empty()) {
                fail(wb, 1, where + error);
            }
            wb.editedThisFrame = true;
            break;
        }
        case ScriptOp::Slice:
        case ScriptOp::ClickSlice: {
            if (!st.hasVolume()) {
                fail(wb, 1, where + "no volume is loaded");
                break;
            }
            const SliceAxes axes = sliceAxes(st.data.volume->geometry(), step.view);
            if (step.op == ScriptOp::Slice) {
                if (step.count < 0 || step.count >= axes.sliceCount) {
                    fail(wb, 1,
                         where + "slice " + std::to_string(step.count) + " is outside 0.." +
                             std::to_string(axes.sliceCount - 1) + " of the " +
                             toString(step.view) + " view");
                    break;
                }
                st.sliceState(step.view).slice = step.count;
            } else {
                const int slice = st.sliceState(step.view).slice;
                setCursor(st, worldFromImageFraction(*st.data.volume, axes, slice, step.a, step.b));
                wb.editedThisFrame = true;
            }
            break;
        }
        case ScriptOp::PlaceFocalAtCursor:
            placeFocalAtCursor(st);
            wb.editedThisFrame = true;
            break;
        case ScriptOp::MoveFocal:
            if (!wb.viewportReport.drawn) {
                fail(wb, 1, where + "the 3D view is not shown (presentation of slices only?)");
                break;
            }
            {
                // Script motions are framebuffer pixels of the 3D view; the view works in points.
                const dvec2 d = pointsFromPixels(wb.scale, dvec2(step.a, step.b));
                moveFocalOnScreen(st, d.x, d.y, wb.viewportReport.panel.h);
            }
            wb.editedThisFrame = true;
            wb.latencyArmed = true;
            wb.latencyT0 = glfwGetTime();
            break;
        case ScriptOp::ContextOff:
            st.edit.scene.settings.context.mode = ContextMode::Off;
            ++st.sceneVersion;
            wb.editedThisFrame = true;
            break;
        case ScriptOp::Screenshot:
            wb.pendingShot = step.text;
            wb.shotCountdown = 2;
            break;
        case ScriptOp::Frames:
            wb.waitFrames = step.count;
            break;
        case ScriptOp::ExportView:
            wb.pendingExport = step.text;
            break;
        case ScriptOp::WaitFor: {
            std::error_code ec;
            if (!std::filesystem::exists(step.text, ec)) {
                if (wb.waitForStartS == 0.0) {
                    wb.waitForStartS = glfwGetTime();
                } else if (glfwGetTime() - wb.waitForStartS > 120.0) {
                    fail(wb, 1, where + "waited 120 s for " + step.text);
                    break;
                }
                --wb.nextStep;  // try again next frame; events keep being processed
                wb.waitFrames = 0;
                break;
            }
            wb.waitForStartS = 0.0;
            break;
        }
        case ScriptOp::Turntable:
            wb.turntableFrames = step.count;
            wb.turntableIndex = 0;
            wb.turntableDir = step.text;
            wb.turntableStartYaw = st.orbit.pose().yawRad;
            break;
        case ScriptOp::LoadPreset: {
            std::string warnings;
            const double aspect = wb.viewportReport.panel.h > 0
                                      ? wb.viewportReport.panel.w / wb.viewportReport.panel.h
                                      : 1.0;
            const std::string error = loadPresetFile(st, step.text, aspect, warnings);
            if (!error.empty()) {
                fail(wb, 1, where + error);
            } else if (!warnings.empty()) {
                std::fprintf(stderr, "focal: warning: %s\n", warnings.c_str());
            }
            wb.editedThisFrame = true;
            break;
        }
        case ScriptOp::Compare: {
            AppState b = st;  // B: the preset applied to a copy; the camera stays A's
            std::string warnings;
            const std::string error = loadPresetFile(b, step.text, 1.0, warnings);
            if (!error.empty()) {
                fail(wb, 1, where + error);
                break;
            }
            wb.abUi.b = b.edit.scene;
            wb.abUi.haveB = true;
            wb.abUi.bName = std::filesystem::path(step.text).filename().string();
            wb.abUi.open = true;
            wb.abUi.requested = true;
            wb.abScriptPrefix = step.key;
            wb.abScriptWaiting = true;
            break;
        }
    }
}

bool scriptFinished(const Workbench& wb) {
    return wb.nextStep >= wb.script.size() && !wb.waitingForLoad && wb.pendingShot.empty() &&
           wb.pendingExport.empty() && wb.turntableFrames == 0 && !wb.abScriptWaiting &&
           wb.waitFrames == 0 && !wb.loader.running() && !labelLoadPending(wb);
}

// [SECTION] 3D rendering

// True when the newest request's full-quality image is on screen (or there is nothing to render).
bool renderSettled(const Workbench& wb) {
    if (!wb.state.hasVolume() || !wb.viewportReport.drawn) {
        return true;
    }
    return !wb.renderer->busy() && wb.shownSerial == wb.requestedSerial && wb.shownDownscale == 1;
}

void updateRender(Workbench& wb) {
    AppState& st = wb.state;
    if (!st.hasVolume() || !wb.viewportReport.drawn) {
        return;
    }
    // The image is rendered at the view's framebuffer pixel size (sharp on high-DPI screens);
    // overlays and the mouse work in points over the same rectangle.
    const ivec2 px =
        pixelSizeOf(wb.scale, dvec2(wb.viewportReport.panel.w, wb.viewportReport.panel.h));
    const int w = px.x;
    const int h = px.y;
    st.ui.viewportWidthPx = w;
    st.ui.viewportHeightPx = h;
    if (st.data.volume.get() != wb.requestedVolume ||
        st.data.labels.volume.get() != wb.requestedLabels ||
        st.sceneVersion != wb.requestedSceneVersion || !(st.orbit.pose() == wb.requestedPose) ||
        w != wb.requestedW || h != wb.requestedH) {
        RenderRequest r;
        r.volume = st.data.volume;
        r.labels = st.data.labels.volume;
        r.scene = st.edit.scene;
        r.camera = st.orbit.pose().toCamera();
        r.width = w;
        r.height = h;
        r.background = kViewBackground;
        wb.requestedSerial = wb.renderer->request(std::move(r));
        if (wb.latencyArmed) {
            wb.latencyArmed = false;
            wb.latencyWaiting = true;
            wb.latencySerial = wb.requestedSerial;
            wb.latencyFirstMs = -1.0;
        }
        wb.requestedVolume = st.data.volume.get();
        wb.requestedLabels = st.data.labels.volume.get();
        wb.requestedSceneVersion = st.sceneVersion;
        wb.requestedPose = st.orbit.pose();
        wb.requestedW = w;
        wb.requestedH = h;
    }
    if (std::optional<RenderedFrame> frame = wb.renderer->takeFrame()) {
        wb.viewTexture.upload(frame->width, frame->height, frame->rgba.data());
        wb.shownSerial = frame->serial;
        wb.shownDownscale = frame->downscale;
        wb.shownStats = frame->stats;
        if (wb.latencyWaiting && frame->serial == wb.latencySerial) {
            const double ms = 1000.0 * (glfwGetTime() - wb.latencyT0);
            if (wb.latencyFirstMs < 0.0) {
                wb.latencyFirstMs = ms;
                wb.latencyFirstLevel = frame->downscale;
            }
            if (frame->downscale == 1) {
                wb.latencyWaiting = false;
                wb.latencyFirst.push_back(wb.latencyFirstMs);
                wb.latencyFull.push_back(ms);
                // What the full-quality frame cast, so a latency can be explained.
                std::printf(
                    "focal: focal move: first picture %.1f ms (1/%d), full quality %.1f ms "
                    "(%llu rays, %.2f M cells, %llu context and %llu focal blocks and %llu "
                    "cut-block pieces from the cache)\n",
                    wb.latencyFirstMs, wb.latencyFirstLevel, ms,
                    static_cast<unsigned long long>(frame->stats.counters.raysCast),
                    static_cast<double>(frame->stats.counters.cellsSampled) * 1e-6,
                    static_cast<unsigned long long>(frame->stats.counters.contextBlocksCached),
                    static_cast<unsigned long long>(frame->stats.counters.focalBlocksCached),
                    static_cast<unsigned long long>(frame->stats.counters.cutPiecesCached));
            }
        }
        if (frame->downscale == 1) {
            wb.fullRgba = std::move(frame->rgba);
            wb.fullW = frame->width;
            wb.fullH = frame->height;
            wb.fullSerial = frame->serial;
        }
    }
    const std::string status = wb.renderer->status();
    if (!status.empty()) {
        std::snprintf(wb.viewStatus, sizeof wb.viewStatus, "%s", status.c_str());
    } else if (wb.shownDownscale > 1) {
        std::snprintf(wb.viewStatus, sizeof wb.viewStatus, "1/%d", wb.shownDownscale);
    } else {
        std::snprintf(wb.viewStatus, sizeof wb.viewStatus, "%.0f ms", wb.shownStats.frameMs);
    }
}

// [SECTION] exports: the 3D view's image + session sidecar, turntable

// Writes the settled full-quality 3D image and its sidecar; "" or the error.
std::string writeViewExport(Workbench& wb, const std::filesystem::path& png) {
    if (wb.fullRgba.empty() || wb.fullSerial != wb.requestedSerial) {
        return "no full-quality 3D image to export yet";
    }
    try {
        if (png.has_parent_path()) {
            std::filesystem::create_directories(png.parent_path());
        }
        io::writePng(png, io::Rgba8Image{wb.fullW, wb.fullH, wb.fullRgba});
        // The sidecar records the label volume too (sessionPreset: sessionLabels).
        io::savePreset(sidecarPath(png),
                       sessionPreset(wb.state, wb.fullW, wb.fullH, kViewBackground));
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

void processExports(Workbench& wb) {
    if (!renderSettled(wb)) {
        return;
    }
    if (!wb.pendingExport.empty()) {
        const std::string error = writeViewExport(wb, wb.pendingExport);
        if (!error.empty()) {
            fail(wb, 1, error);
        } else {
            addMessage(wb, "exported " + wb.pendingExport + " + " +
                               sidecarPath(wb.pendingExport).filename().string());
        }
        wb.pendingExport.clear();
    }
    if (wb.turntableFrames > 0) {
        OrbitPose& pose = wb.state.orbit.pose();
        const double yaw =
            turntableYawRad(wb.turntableStartYaw, wb.turntableIndex, wb.turntableFrames);
        if (pose.yawRad != yaw) {
            pose.yawRad = yaw;  // rendered next frame; written once settled
            return;
        }
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", wb.turntableIndex);
        const std::string error =
            writeViewExport(wb, std::filesystem::path(wb.turntableDir) / name);
        if (!error.empty()) {
            fail(wb, 1, error);
            wb.turntableFrames = 0;
            return;
        }
        if (++wb.turntableIndex >= wb.turntableFrames) {
            addMessage(wb, "turntable: " + std::to_string(wb.turntableFrames) + " frames in " +
                               wb.turntableDir);
            wb.turntableFrames = 0;
            pose.yawRad = wb.turntableStartYaw;
        }
    }
}

// [SECTION] A/B comparison (issue 6 item 6)

void startAb(Workbench& wb) {
    AppState& st = wb.state;
    const int vw = std::max(32, int(wb.viewportReport.panel.w));
    const int vh = std::max(32, int(wb.viewportReport.panel.h));
    // At most 384 px wide: three images side by side stay readable and quick on 2 cores.
    const double f = std::min(1.0, 384.0 / double(vw));
    const int w = std::max(16, int(std::lround(vw * f)));
    const int h = std::max(16, int(std::lround(vh * f)));
    io::Preset a = sessionPreset(st, w, h, kViewBackground);
    AppState bState = st;
    bState.edit.scene = wb.abUi.b;
    io::Preset b = sessionPreset(bState, w, h, kViewBackground);
    a.name = "A";
    b.name = "B: " + wb.abUi.bName;
    const VolumePtr volume = st.data.volume;
    const VolumePtr labels = st.data.labels.volume;
    const float gain = wb.abUi.gain;
    wb.abJob = std::async(std::launch::async, [a, b, volume, labels, gain, w, h]() {
        lowerThreadPriority();
        AbResult r;
        r.a = a;
        r.b = b;
        r.width = w;
        r.height = h;
        try {
            const cli::RenderedPreset ra = cli::renderPresetImage(a, volume, labels.get(), w, h);
            const cli::RenderedPreset rb = cli::renderPresetImage(b, volume, labels.get(), w, h);
            const cli::Comparison c = cli::compareRenders(ra.image, rb.image, gain);
            r.metrics = c.metrics;
            r.rgbaA = ra.image.toRgba8(a.image.background);
            r.rgbaB = rb.image.toRgba8(b.image.background);
            r.rgbaDiff = c.visual.toRgba8();
            r.msA = ra.medianMs;
            r.msB = rb.medianMs;
        } catch (const std::exception& e) {
            r.error = e.what();
        }
        return r;
    });
    wb.abSceneVersion = st.sceneVersion;
    wb.abPose = st.orbit.pose();
}

void updateAb(Workbench& wb) {
    if (wb.abJob.valid() &&
        wb.abJob.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
        wb.ab = wb.abJob.get();
        if (!wb.ab.error.empty()) {
            addMessage(wb, "A/B: " + wb.ab.error);
            if (wb.abScriptWaiting) {
                fail(wb, 1, "compare: " + wb.ab.error);
            }
        } else {
            wb.abTexA.upload(wb.ab.width, wb.ab.height, wb.ab.rgbaA.data());
            wb.abTexB.upload(wb.ab.width, wb.ab.height, wb.ab.rgbaB.data());
            wb.abTexDiff.upload(wb.ab.width, wb.ab.height, wb.ab.rgbaDiff.data());
        }
        if (wb.abScriptWaiting && wb.ab.error.empty()) {
            try {
                io::savePreset(wb.abScriptPrefix + "-a.session.json", wb.ab.a);
                io::savePreset(wb.abScriptPrefix + "-b.session.json", wb.ab.b);
            } catch (const std::exception& e) {
                fail(wb, 1, e.what());
            }
            std::printf("focal: A/B %dx%d: rmse %.9g, max_abs %.9g, covered %zu\n", wb.ab.width,
                        wb.ab.height, wb.ab.metrics.rmse, wb.ab.metrics.maxAbs,
                        wb.ab.metrics.coveredPixels);
        }
        wb.abScriptWaiting = false;
    }
    const AppState& st = wb.state;
    if (!wb.abUi.open || !wb.abUi.haveB || !st.hasVolume() || wb.abJob.valid()) {
        return;
    }
    const bool stale = st.sceneVersion != wb.abSceneVersion || !(st.orbit.pose() == wb.abPose);
    if (wb.abUi.requested || (stale && !ImGui::IsAnyMouseDown())) {
        wb.abUi.requested = false;
        startAb(wb);
    }
}

void drawAbWindow(Workbench& wb) {
    AbPanelState& ui = wb.abUi;
    if (!ui.open) {
        return;
    }
    ImGui::SetNextWindowSize(ImVec2(900.0f * wb.state.ui.uiScale, 360.0f * wb.state.ui.uiScale),
                             ImGuiCond_FirstUseEver);
    if (ImGui::Begin("A/B comparison", &ui.open)) {
        const AbResult& r = wb.ab;
        if (wb.abJob.valid()) {
            ImGui::TextDisabled("rendering A and B ...");
        }
        if (!r.error.empty()) {
            ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", r.error.c_str());
        }
        if (wb.abTexA.valid() && r.width > 0) {
            ImGui::Text(
                "RMSE %.6f   max |error| %.6f   PSNR %.2f dB   SSIM %s   covered %zu px   "
                "A %.0f ms, B %.0f ms",
                r.metrics.rmse, r.metrics.maxAbs, r.metrics.psnrDb,
                r.metrics.ssim ? std::to_string(*r.metrics.ssim).c_str() : "n/a",
                r.metrics.coveredPixels, r.msA, r.msB);
            ImGui::SameLine();
            helpMarker(
                "Premultiplied RGBA over pixels either image covers (alpha > 1/255), as "
                "`focal compare` (METHOD §4). Difference: red A > B, blue A < B.");
            const float avail = ImGui::GetContentRegionAvail().x;
            const float aspect = float(r.height) / float(r.width);
            if (ui.mode == 0) {
                const float w = std::max(32.0f, avail / 3.0f - 6.0f);
                const ImVec2 size(w, w * aspect);
                ImGui::Image(wb.abTexA.imguiId(), size);
                ImGui::SameLine();
                ImGui::Image(wb.abTexB.imguiId(), size);
                ImGui::SameLine();
                ImGui::Image(wb.abTexDiff.imguiId(), size);
                ImGui::TextDisabled("A (live settings) | B (%s) | difference x%.0f",
                                    ui.bName.c_str(), double(ui.gain));
            } else {
                const float w = std::max(32.0f, avail / 2.0f - 6.0f);
                const ImVec2 size(w, w * aspect);
                const ImVec2 p = ImGui::GetCursorScreenPos();
                ImGui::Dummy(size);
                ImDrawList* draw = ImGui::GetWindowDrawList();
                const float sx = p.x + ui.split * size.x;
                draw->AddImage(wb.abTexA.imguiId(), p, ImVec2(sx, p.y + size.y), ImVec2(0, 0),
                               ImVec2(ui.split, 1));
                draw->AddImage(wb.abTexB.imguiId(), ImVec2(sx, p.y),
                               ImVec2(p.x + size.x, p.y + size.y), ImVec2(ui.split, 0),
                               ImVec2(1, 1));
                draw->AddLine(ImVec2(sx, p.y), ImVec2(sx, p.y + size.y), IM_COL32_WHITE, 1.0f);
                ImGui::SameLine();
                ImGui::Image(wb.abTexDiff.imguiId(), size);
                ImGui::TextDisabled("A | B split at %.0f %% (one camera) | difference x%.0f",
                                    100.0 * double(ui.split), double(ui.gain));
            }
        }
    }
    ImGui::End();
}

// [SECTION] screenshots

void writeLayout(const Workbench& wb, const std::string& pngPath, double scale) {
    std::ofstream out(pngPath + ".layout.txt");
    auto rect = [&](const ScreenRect& r) {
        out << ' ' << r.x * scale << ' ' << r.y * scale << ' ' << r.w * scale << ' ' << r.h * scale;
    };
    for (SliceView v : kSliceViews) {
        const ViewReport& r = wb.sliceReports[std::size_t(v)];
        if (!r.drawn) {
            continue;
        }
        out << "view " << toString(v) << " slice " << wb.state.sliceState(v).slice << " panel";
        rect(r.panel);
        out << " image";
        rect(r.image);
        out << " cursor " << r.cursorPx.x * scale << ' ' << r.cursorPx.y * scale << '\n';
    }
    if (wb.viewportReport.drawn) {
        out << "view 3d slice 0 panel";
        rect(wb.viewportReport.panel);
        out << " image";
        rect(wb.viewportReport.image);
        out << " cursor " << wb.viewportReport.cursorPx.x * scale << ' '
            << wb.viewportReport.cursorPx.y * scale << '\n';
        out << "focal-bounds";
        rect(wb.viewportReport.focalBounds);
        out << '\n';
    }
    for (const auto& [name, r] : wb.state.ui.widgetRects) {
        out << "widget " << name;
        rect(ScreenRect{r[0], r[1], r[2], r[3]});
        out << '\n';
    }
}

void capture(Workbench& wb, const std::string& path) {
    int fbW = 0, fbH = 0;
    glfwGetFramebufferSize(wb.window, &fbW, &fbH);
    const std::string error = writeBackBufferPng(path, fbW, fbH);
    if (!error.empty()) {
        fail(wb, 1, error);
        return;
    }
    const ImGuiIO& io = ImGui::GetIO();
    writeLayout(wb, path, double(io.DisplayFramebufferScale.x));
    if (wb.state.hasVolume() && wb.viewportReport.drawn) {
        // The 3D view in the screenshot, as a session `focal render` reproduces (issue 6 item 7).
        try {
            io::savePreset(sidecarPath(path),
                           sessionPreset(wb.state, wb.requestedW, wb.requestedH, kViewBackground));
        } catch (const std::exception& e) {
            fail(wb, 1, e.what());
        }
    }
    addMessage(wb.state, "screenshot " + path);
}

// [SECTION] shortcuts (ImGui 1.86: io.KeysDown is indexed by GLFW key codes)

void handleShortcuts(Workbench& wb) {
    const ImGuiIO& io = ImGui::GetIO();
    if (io.WantCaptureKeyboard) {
        return;
    }
    AppState& st = wb.state;
    auto pressed = [](int key) { return ImGui::IsKeyPressed(key, false); };
    if (pressed(GLFW_KEY_F1)) {
        st.ui.showHelp = !st.ui.showHelp;
    }
    if (pressed(GLFW_KEY_F11) || (io.KeyCtrl && pressed(GLFW_KEY_P))) {
        st.ui.presentation = !st.ui.presentation;
    }
    if (pressed(GLFW_KEY_ESCAPE)) {
        st.ui.presentation = false;
    }
    if (io.KeyCtrl && pressed(GLFW_KEY_Z) && !io.KeyShift) {
        wb.undo.undo(st.edit);
        setCursor(st, st.edit.cursorWorldMm);
        ++st.sceneVersion;
    }
    if (io.KeyCtrl && (pressed(GLFW_KEY_Y) || (io.KeyShift && pressed(GLFW_KEY_Z)))) {
        wb.undo.redo(st.edit);
        setCursor(st, st.edit.cursorWorldMm);
        ++st.sceneVersion;
    }
    if (io.KeyCtrl && pressed(GLFW_KEY_S)) {
        wb.pendingShot = "focal-screenshot-" + std::to_string(++wb.screenshotCounter) + ".png";
        wb.shotCountdown = 1;
    }
    if (io.KeyCtrl && pressed(GLFW_KEY_E)) {
        wb.pendingExport = "focal-view-" + std::to_string(++wb.screenshotCounter) + ".png";
    }
    if (io.KeyCtrl) {
        return;
    }
    if (pressed(GLFW_KEY_R) && st.hasVolume()) {
        st.orbit.reset(st.data.volume->centreWorld(), st.data.volume->boundingRadiusMm());
    }
    if (pressed(GLFW_KEY_O)) {
        st.orbit.pose().orthographic = !st.orbit.pose().orthographic;
    }
    const StandardView views[] = {StandardView::Anterior, StandardView::Posterior,
                                  StandardView::Left,     StandardView::Right,
                                  StandardView::Superior, StandardView::Inferior};
    for (int i = 0; i < 6; ++i) {
        if (pressed(GLFW_KEY_1 + i)) {
            st.orbit.setStandardView(views[i]);
        }
    }
}

// [SECTION] layout

constexpr ImGuiWindowFlags kFixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                    ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings;

void drawMenuBar(Workbench& wb) {
    AppState& st = wb.state;
    if (!ImGui::BeginMainMenuBar()) {
        return;
    }
    if (ImGui::BeginMenu("File")) {
        if (ImGui::MenuItem("Screenshot", "Ctrl+S")) {
            wb.pendingShot = "focal-screenshot-" + std::to_string(++wb.screenshotCounter) + ".png";
            wb.shotCountdown = 1;
        }
        if (ImGui::MenuItem("Export 3D view (PNG + session)", "Ctrl+E", false, st.hasVolume())) {
            wb.pendingExport = "focal-view-" + std::to_string(++wb.screenshotCounter) + ".png";
        }
        if (ImGui::MenuItem("Turntable export (36 frames)", nullptr, false,
                            st.hasVolume() && wb.turntableFrames == 0)) {
            wb.turntableFrames = 36;
            wb.turntableIndex = 0;
            wb.turntableDir = "focal-turntable-" + std::to_string(++wb.screenshotCounter);
            wb.turntableStartYaw = st.orbit.pose().yawRad;
        }
        if (ImGui::MenuItem("Quit")) {
            glfwSetWindowShouldClose(wb.window, 1);
        }
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Edit")) {
        if (ImGui::MenuItem("Undo", "Ctrl+Z", false, wb.undo.canUndo())) {
            wb.undo.undo(st.edit);
            setCursor(st, st.edit.cursorWorldMm);
            ++st.sceneVersion;
        }
        if (ImGui::MenuItem("Redo", "Ctrl+Y", false, wb.undo.canRedo())) {
            wb.undo.redo(st.edit);
            setCursor(st, st.edit.cursorWorldMm);
            ++st.sceneVersion;
        }
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("View")) {
        ImGui::MenuItem("Presentation mode", "F11", &st.ui.presentation);
        ImGui::MenuItem("Statistics overlay", nullptr, &st.ui.showStats);
        ImGui::MenuItem("A/B comparison", nullptr, &wb.abUi.open);
        ImGui::MenuItem("ImGui demo", nullptr, &st.ui.showDemo);
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Help")) {
        ImGui::MenuItem("Shortcuts and mouse", "F1", &st.ui.showHelp);
        ImGui::EndMenu();
    }
    ImGui::EndMainMenuBar();
}

// A collapsing header whose open state is remembered between runs.
bool header(Workbench& wb, const char* name, bool defaultOpen) {
    const auto saved = wb.settings.panelsOpen.find(name);
    if (saved != wb.settings.panelsOpen.end()) {
        ImGui::SetNextItemOpen(saved->second, ImGuiCond_Once);
    }
    const bool open =
        ImGui::CollapsingHeader(name, defaultOpen ? ImGuiTreeNodeFlags_DefaultOpen : 0);
    wb.panelsOpen[name] = open;
    const ImVec2 lo = ImGui::GetItemRectMin();
    const ImVec2 hi = ImGui::GetItemRectMax();
    wb.state.ui.widgetRects.push_back(
        {std::string("header:") + name,
         {double(lo.x), double(lo.y), double(hi.x - lo.x), double(hi.y - lo.y)}});
    return open;
}

void drawControls(Workbench& wb, const ScreenRect& r) {
    AppState& st = wb.state;
    ImGui::SetNextWindowPos(ImVec2(float(r.x), float(r.y)));
    ImGui::SetNextWindowSize(ImVec2(float(r.w), float(r.h)));
    if (ImGui::Begin("Controls", nullptr, kFixed | ImGuiWindowFlags_NoTitleBar)) {
        // The panel's own rectangle: the high-DPI gui test compares it across UI scales.
        st.ui.widgetRects.push_back({"panel:controls", {r.x, r.y, r.w, r.h}});
        if (header(wb, "Data", true)) {
            bool cancel = false;
            drawDataPanel(st, wb.loader, wb.labelLoader, wb.dataUi, cancel);
            if (cancel) {
                wb.loader.cancel();
            }
            if (wb.dataUi.cancelLabels) {
                wb.labelLoader.cancel();
            }
        }
        if (header(wb, "Slices and cursor", true)) {
            wb.editedThisFrame |= drawSlicePanel(st);
        }
        if (header(wb, "View", true)) {
            drawViewPanel(st);
        }
        if (header(wb, "Presets", false)) {
            wb.presetsUi.viewportW = std::max(1, int(wb.viewportReport.panel.w));
            wb.presetsUi.viewportH = std::max(1, int(wb.viewportReport.panel.h));
            wb.sceneEditedThisFrame |= drawPresetsPanel(st, wb.presetsUi, glfwGetTime());
        }
        if (header(wb, "Features", false)) {
            wb.sceneEditedThisFrame |= drawFeaturesPanel(st);
        }
        if (header(wb, "Context", false)) {
            wb.sceneEditedThisFrame |= drawContextPanel(st);
        }
        if (header(wb, "Focal region", false)) {
            wb.sceneEditedThisFrame |= drawFocalPanel(st);
        }
        if (header(wb, "Transfer functions", false)) {
            wb.sceneEditedThisFrame |= drawTfPanel(st, wb.tfUi);
        }
        if (header(wb, "Rendering", false)) {
            wb.sceneEditedThisFrame |= drawRenderingPanel(st);
        }
        if (header(wb, "A/B comparison", false)) {
            drawAbPanel(st, wb.abUi);
        }
    }
    ImGui::End();
}

void drawSliceWindow(Workbench& wb, SliceView view, const char* title, const ScreenRect& r) {
    ImGui::SetNextWindowPos(ImVec2(float(r.x), float(r.y)));
    ImGui::SetNextWindowSize(ImVec2(float(r.w), float(r.h)));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(1, 1));
    if (ImGui::Begin(title, nullptr,
                     kFixed | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse)) {
        wb.editedThisFrame |= drawSliceView(wb.state, view, wb.sliceTextures[std::size_t(view)],
                                            wb.sliceReports[std::size_t(view)]);
    }
    ImGui::End();
    ImGui::PopStyleVar();
}

void drawStatusBar(Workbench& wb, const ScreenRect& r) {
    ImGui::SetNextWindowPos(ImVec2(float(r.x), float(r.y)));
    ImGui::SetNextWindowSize(ImVec2(float(r.w), float(r.h)));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding,
                        ImVec2(6.0f * wb.state.ui.uiScale, 2.0f * wb.state.ui.uiScale));
    if (ImGui::Begin("##status", nullptr,
                     kFixed | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar)) {
        const ImGuiIO& io = ImGui::GetIO();
        ImGui::Text("%5.1f ms/frame (%3.0f FPS)", 1000.0 / double(io.Framerate),
                    double(io.Framerate));
        if (wb.state.ui.showStats && wb.state.hasVolume()) {
            ImGui::SameLine(220.0f * wb.state.ui.uiScale);
            const dvec3 c = wb.state.edit.cursorWorldMm;
            ImGui::Text("cursor %.1f, %.1f, %.1f mm (LPS)", c.x, c.y, c.z);
        }
        if (!wb.state.messages.empty()) {
            ImGui::SameLine(520.0f * wb.state.ui.uiScale);
            ImGui::TextDisabled("%s", wb.state.messages.back().c_str());
        }
    }
    ImGui::End();
    ImGui::PopStyleVar();
}

void drawFrame(Workbench& wb) {
    AppState& st = wb.state;
    const ImGuiIO& io = ImGui::GetIO();
    const double W = double(io.DisplaySize.x);
    const double H = double(io.DisplaySize.y);
    wb.sliceReports = {};
    wb.viewportReport = {};
    st.ui.widgetRects.clear();
    const ViewportImage image{wb.viewTexture.valid() ? &wb.viewTexture : nullptr, wb.viewStatus,
                              wb.shownSerial > 0 ? &wb.shownStats : nullptr};
    if (st.ui.presentation) {
        drawViewport3D(st, ScreenRect{0, 0, W, H}, image, wb.viewportReport);
        return;
    }
    drawMenuBar(wb);
    // Every size is in points times the UI scale, so the whole layout grows with it.
    const double ui = double(st.ui.uiScale);
    const double top = double(ImGui::GetFrameHeight());
    const double statusH = double(ImGui::GetFrameHeight()) + 4.0 * ui;
    const double leftW = std::min(360.0 * ui, 0.4 * W);
    const double viewH = H - top - statusH;
    drawControls(wb, ScreenRect{0, top, leftW, viewH});
    // Four-up like 3D Slicer: axial | 3D on top, coronal | sagittal below.
    const double cx = leftW;
    const double cw = W - leftW;
    const double halfW = std::floor(0.5 * cw);
    const double halfH = std::floor(0.5 * viewH);
    drawSliceWindow(wb, SliceView::Axial, "Axial", ScreenRect{cx, top, halfW, halfH});
    drawViewport3D(st, ScreenRect{cx + halfW, top, cw - halfW, halfH}, image, wb.viewportReport);
    drawSliceWindow(wb, SliceView::Coronal, "Coronal",
                    ScreenRect{cx, top + halfH, halfW, viewH - halfH});
    drawSliceWindow(wb, SliceView::Sagittal, "Sagittal",
                    ScreenRect{cx + halfW, top + halfH, cw - halfW, viewH - halfH});
    drawStatusBar(wb, ScreenRect{0, H - statusH, W, statusH});
    drawHelpWindow(st);
    drawAbWindow(wb);
    if (st.ui.showDemo) {
        ImGui::ShowDemoWindow(&st.ui.showDemo);
    }
}

// Style sizes x scale.ui; the font is rasterised at its framebuffer pixel size (13 px x UI scale x
// pixels per point, so it stays sharp) and shown at 1 / pixels-per-point (ImGui lays out in
// points). `backendReady`: the GL backend exists and must re-upload the font atlas.
void applyStyle(const UiScale& scale, bool backendReady) {
    ImGui::GetStyle() = ImGuiStyle();  // ScaleAllSizes multiplies: start from the unscaled sizes
    ImGui::StyleColorsDark();
    ImGuiStyle& style = ImGui::GetStyle();
    style.WindowRounding = 0.0f;
    style.FrameRounding = 2.0f;
    style.GrabRounding = 2.0f;
    style.WindowBorderSize = 1.0f;
    style.Colors[ImGuiCol_WindowBg] = ImVec4(0.11f, 0.12f, 0.14f, 1.0f);
    style.Colors[ImGuiCol_TitleBg] = ImVec4(0.16f, 0.18f, 0.22f, 1.0f);
    style.Colors[ImGuiCol_TitleBgActive] = ImVec4(0.20f, 0.26f, 0.36f, 1.0f);
    style.Colors[ImGuiCol_Header] = ImVec4(0.20f, 0.26f, 0.36f, 1.0f);
    style.ScaleAllSizes(scale.ui);
    ImGuiIO& io = ImGui::GetIO();
    const float perPoint = float(std::max(scale.pixelsPerPoint.x, scale.pixelsPerPoint.y));
    ImFontConfig font;
    font.SizePixels = std::round(13.0f * scale.ui * perPoint);  // ProggyClean's design size: 13
    io.Fonts->Clear();
    io.Fonts->AddFontDefault(&font);
    io.FontGlobalScale = 1.0f / perPoint;
    if (backendReady) {
        ImGui_ImplOpenGL3_DestroyFontsTexture();
        ImGui_ImplOpenGL3_CreateFontsTexture();
    }
}

// The scale for the window as it is now (monitor content scale, framebuffer / window, override).
UiScale currentUiScale(const Workbench& wb) {
    int winW = 0, winH = 0, fbW = 0, fbH = 0;
    float sx = 1.0f, sy = 1.0f;
    glfwGetWindowSize(wb.window, &winW, &winH);
    glfwGetFramebufferSize(wb.window, &fbW, &fbH);
    glfwGetWindowContentScale(wb.window, &sx, &sy);
    return computeUiScale(ivec2(winW, winH), ivec2(fbW, fbH), sx, wb.scaleOverride.value_or(0.0f));
}

// Re-applies style and fonts when the scale changed (a monitor with another content scale, or
// the window moved between framebuffer scales); called between frames.
void updateUiScale(Workbench& wb, bool backendReady) {
    const UiScale now = currentUiScale(wb);
    if (backendReady && now.ui == wb.scale.ui && now.pixelsPerPoint == wb.scale.pixelsPerPoint) {
        return;
    }
    wb.scale = now;
    wb.state.ui.uiScale = now.ui;
    applyStyle(now, backendReady);
}

}  // namespace

// [SECTION] entry

int runWorkbench(const WorkbenchOptions& options) {
    auto wb = std::make_unique<Workbench>();
    wb->options = options;
    if (!options.scriptFile.empty()) {
        try {
            wb->script = loadScript(options.scriptFile);
        } catch (const ScriptError& e) {
            std::fprintf(stderr, "focal: error: %s\n", e.what());
            return 1;
        }
    }
    glfwSetErrorCallback([](int code, const char* text) {
        std::fprintf(stderr, "focal: GLFW error %d: %s\n", code, text);
    });
    // Mesa's software rasteriser (llvmpipe: Xvfb, no GPU) starts a thread per core, which take
    // the cores from the render threads: rasterising on the UI thread brought a liver focal move
    // to full quality from 245 to 91 ms on 2 cores (docs/GUI.md). A value the user set is kept;
    // GPU drivers do not read it.
    setenv("LP_NUM_THREADS", "0", 0);
    if (glfwInit() == 0) {
        std::fprintf(stderr,
                     "focal: error: cannot open a window (no display?). Headless runs: "
                     "xvfb-run -a focal ... or use the subcommands (focal --help)\n");
        return 1;
    }
    const bool interactive = options.frames <= 0 && wb->script.empty();
    // Scripted and --frames runs neither read nor write the user's settings (tests stay hermetic).
    wb->persist = interactive;
    int windowW = options.width;
    int windowH = options.height;
    if (wb->persist) {
        wb->settingsPath = userSettingsPath();
        std::vector<std::string> warnings;
        wb->settings = loadUserSettings(wb->settingsPath, warnings);
        for (const std::string& w : warnings) {
            std::fprintf(stderr, "focal: warning: %s\n", w.c_str());
            addMessage(wb->state, w);
        }
        windowW = wb->settings.windowWidth;
        windowH = wb->settings.windowHeight;
        wb->state.recentFiles = wb->settings.recentFiles;
        if (wb->state.recentFiles.size() > AppState::kMaxRecent) {
            wb->state.recentFiles.resize(AppState::kMaxRecent);
        }
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    // The title never carries patient identifiers (issue 6 item 8).
    wb->window = glfwCreateWindow(windowW, windowH, "Focal workbench", nullptr, nullptr);
    if (wb->window == nullptr) {
        std::fprintf(stderr, "focal: error: cannot create an OpenGL 3.3 core window\n");
        glfwTerminate();
        return 1;
    }
    glfwMakeContextCurrent(wb->window);
    glfwSwapInterval(interactive ? 1 : 0);
    glfwSetWindowSizeLimits(wb->window, 640, 400, GLFW_DONT_CARE, GLFW_DONT_CARE);
    glfwSetWindowUserPointer(wb->window, wb.get());
    glfwSetDropCallback(wb->window, [](GLFWwindow* w, int count, const char** paths) {
        auto* self = static_cast<Workbench*>(glfwGetWindowUserPointer(w));
        for (int i = 0; i < count; ++i) {
            self->drops.emplace_back(paths[i]);
        }
    });
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // the layout is fixed; nothing to remember in cwd
    // High DPI (ui_scale.h): style and fonts follow the content scale (or --ui-scale, else
    // FOCAL_UI_SCALE); where points are pixels (X11) the window grows with the scale, as
    // GLFW_SCALE_TO_MONITOR would. The flag is the more explicit request, so it wins.
    if (options.uiScale > 0.0f) {
        wb->scaleOverride = options.uiScale;
    } else {
        std::string error;
        wb->scaleOverride = parseUiScaleOverride(std::getenv("FOCAL_UI_SCALE"), error);
        if (!error.empty()) {
            std::fprintf(stderr, "focal: warning: %s\n", error.c_str());
        }
    }
    updateUiScale(*wb, false);
    if (wb->scale.pointsArePixels() && wb->scale.ui != 1.0f) {
        int areaX = 0, areaY = 0, areaW = 0, areaH = 0;
        if (GLFWmonitor* monitor = glfwGetPrimaryMonitor()) {
            glfwGetMonitorWorkarea(monitor, &areaX, &areaY, &areaW, &areaH);
        }
        const ivec2 area(areaW, areaH);
        const ivec2 size = scaledWindowSize(ivec2(windowW, windowH), wb->scale, area);
        const ivec2 minimum = scaledWindowSize(ivec2(640, 400), wb->scale, area);
        glfwSetWindowSizeLimits(wb->window, minimum.x, minimum.y, GLFW_DONT_CARE, GLFW_DONT_CARE);
        glfwSetWindowSize(wb->window, size.x, size.y);
    }
    ImGui_ImplGlfw_InitForOpenGL(wb->window, true);
    ImGui_ImplOpenGL3_Init("#version 330");

    {
        // Scope: GL objects (textures) must die before the context.
        Workbench& w = *wb;
        w.renderer = std::make_unique<RenderService>();
        w.dataUi.pathInput = options.input;
#ifdef FOCAL_PRESET_DIR
        w.presetsUi.presetDirs.emplace_back(FOCAL_PRESET_DIR);
#endif
        {
            std::error_code ec;
            const auto local = std::filesystem::absolute("presets", ec);
            if (!ec && std::filesystem::is_directory(local, ec) &&
                (w.presetsUi.presetDirs.empty() ||
                 !std::filesystem::equivalent(local, w.presetsUi.presetDirs.front(), ec))) {
                w.presetsUi.presetDirs.push_back(local);
            }
        }
        startLoad(w, options.input, io::LoadOptions{});
        while (glfwWindowShouldClose(w.window) == 0) {
            if (interactive && !w.loader.running()) {
                glfwWaitEventsTimeout(0.1);
            } else {
                glfwPollEvents();
            }
            for (const std::string& path : w.drops) {
                w.dataUi.pathInput = path;
                startLoad(w, path, io::LoadOptions{});
            }
            w.drops.clear();
            pollLoad(w);
            pollLabelLoad(w);
            if (w.dataUi.loadRequested) {
                w.dataUi.loadRequested = false;
                startLoad(w, w.dataUi.requestPath, w.dataUi.requestOptions);
            }
            if (w.dataUi.labelLoadRequested) {
                w.dataUi.labelLoadRequested = false;
                startLabelLoad(w, w.dataUi.labelRequestPath);
            }
            if (w.state.labelRequest) {  // a loaded session records a label file
                startSessionLabelLoad(w);
            }
            if (w.dataUi.clearLabelsRequested) {
                w.dataUi.clearLabelsRequested = false;
                clearLabels(w.state);
                addMessage(w.state, "labels cleared");
            }
            runScriptStep(w);
            updateRender(w);
            processExports(w);
            updateUiScale(w, true);
            if (!w.pendingShot.empty() && renderSettled(w) && --w.shotCountdown <= 0) {
                w.captureThisFrame = w.pendingShot;
                w.pendingShot.clear();
            }

            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            w.editedThisFrame = false;
            w.sceneEditedThisFrame = false;
            handleShortcuts(w);
            drawFrame(w);
            updateAb(w);
            if (w.persist) {
                for (const WindowPreset& preset : kWindowPresets) {
                    if (w.state.edit.window == preset.window) {
                        w.settings.windowPreset = preset.name;
                    }
                }
            }
            const bool settled = !ImGui::IsAnyItemActive() && !ImGui::IsAnyMouseDown();
            if (w.sceneEditedThisFrame) {
                ++w.state.sceneVersion;
            }
            w.undo.update(w.state.edit, w.editedThisFrame || w.sceneEditedThisFrame, settled);
            ImGui::Render();

            int fbW = 0, fbH = 0;
            glfwGetFramebufferSize(w.window, &fbW, &fbH);
            glViewport(0, 0, fbW, fbH);
            glClearColor(0.06f, 0.06f, 0.08f, 1.0f);
            glClear(GL_COLOR_BUFFER_BIT);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

            const bool started = w.startupLoadDone;
            if (started) {
                ++w.framesAfterStart;
                const double now = glfwGetTime();
                if (w.lastFrameTime > 0.0 && !interactive) {
                    w.frameMs.push_back(1000.0 * (now - w.lastFrameTime));
                    if (w.renderer->busy()) {
                        w.busyFrameMs.push_back(w.frameMs.back());
                    }
                }
                w.lastFrameTime = now;
            }
            const bool done = !interactive && started && scriptFinished(w) && renderSettled(w) &&
                              w.captureThisFrame.empty() &&
                              (options.frames <= 0 || w.framesAfterStart >= options.frames);
            if (done && !options.screenshotPng.empty()) {
                w.captureThisFrame = options.screenshotPng;
            }
            if (!w.captureThisFrame.empty()) {
                capture(w, w.captureThisFrame);
                w.captureThisFrame.clear();
            }
            glfwSwapBuffers(w.window);
            if (done || (w.exitCode != 0 && !interactive)) {
                break;
            }
        }
        w.loader.cancel();
        w.labelLoader.cancel();
        if (w.persist) {
            int winW = 0, winH = 0;
            glfwGetWindowSize(w.window, &winW, &winH);
            // The size at UI scale 1, so that the next start does not grow the window again.
            const ivec2 logical = logicalWindowSize(ivec2(winW, winH), w.scale);
            w.settings.windowWidth = logical.x;
            w.settings.windowHeight = logical.y;
            w.settings.recentFiles = w.state.recentFiles;
            for (const auto& [name, open] : w.panelsOpen) {
                w.settings.panelsOpen[name] = open;
            }
            const std::string error = saveUserSettings(w.settingsPath, w.settings);
            if (!error.empty()) {
                std::fprintf(stderr, "focal: warning: settings not saved: %s\n", error.c_str());
            }
        }
        if (!w.busyFrameMs.empty()) {
            std::vector<double> busy = w.busyFrameMs;
            std::sort(busy.begin(), busy.end());
            double sum = 0.0;
            for (double v : busy) {
                sum += v;
            }
            std::printf(
                "focal: %zu UI frames while the 3D view rendered: mean %.1f ms (%.1f "
                "frames/s), median %.1f ms, p95 %.1f ms\n",
                busy.size(), sum / double(busy.size()), 1000.0 * double(busy.size()) / sum,
                busy[busy.size() / 2], busy[std::min(busy.size() - 1, busy.size() * 95 / 100)]);
        }
        if (!w.latencyFull.empty()) {
            std::vector<double> first = w.latencyFirst;
            std::vector<double> full = w.latencyFull;
            std::sort(first.begin(), first.end());
            std::sort(full.begin(), full.end());
            std::printf(
                "focal: %zu focal moves: first picture median %.1f ms (max %.1f), full "
                "quality median %.1f ms (max %.1f)\n",
                full.size(), first[first.size() / 2], first.back(), full[full.size() / 2],
                full.back());
        }
        if (!w.frameMs.empty()) {
            // One summary line for benchmarks (docs/bench/gui-*.txt).
            std::vector<double> sorted = w.frameMs;
            std::sort(sorted.begin(), sorted.end());
            double sum = 0.0;
            for (double v : sorted) {
                sum += v;
            }
            std::printf(
                "focal: %zu UI frames: mean %.1f ms, median %.1f ms, p95 %.1f ms, max %.1f ms; "
                "last 3D frame %.1f ms at 1/%d\n",
                sorted.size(), sum / double(sorted.size()), sorted[sorted.size() / 2],
                sorted[std::min(sorted.size() - 1, sorted.size() * 95 / 100)], sorted.back(),
                w.shownStats.frameMs, std::max(1, w.shownDownscale));
        }
    }
    const int code = wb->exitCode;
    GLFWwindow* window = wb->window;
    wb.reset();  // GL textures go while the context is current; the loader thread is joined
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return code;
}

}  // namespace focal::app
