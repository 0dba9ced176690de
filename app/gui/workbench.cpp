// The workbench main loop (issue 6): GLFW window + GL 3.3 core + ImGui 1.86, the fixed Slicer-like
// layout (panels left, 3D view and three slice views four-up, status bar), shortcuts, file drops,
// background loading, and the script runner. One script step per frame; a screenshot waits 2
// frames.
#include "app/workbench.h"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "app/core/app_state.h"
#include "app/core/load_task.h"
#include "app/core/render_service.h"
#include "app/core/script.h"
#include "app/core/settings_keys.h"
#include "app/core/undo_history.h"
#include "app/gui/gl.h"
#include "app/gui/gl_texture.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"
#include "app/gui/screenshot.h"
#include "app/gui/slice_view.h"
#include "app/gui/viewport.h"
#include "io/volume_loader.h"

namespace focal::app {

namespace {

// [SECTION] state of one workbench run

struct Workbench {
    WorkbenchOptions options;
    GLFWwindow* window = nullptr;
    AppState state;
    LoadTask loader;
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
    double lastFrameTime = 0.0;
};

void fail(Workbench& wb, int code, const std::string& message) {
    std::fprintf(stderr, "focal: error: %s\n", message.c_str());
    if (wb.exitCode == 0) {
        wb.exitCode = code;
    }
}

// [SECTION] loading

void startLoad(Workbench& wb, const std::string& path, io::LoadOptions options) {
    addMessage(wb.state, "loading " + displayName(path));
    wb.loader.start(path, [options](const std::string& p, const ProgressCallback& progress) {
        io::LoadOptions o = options;
        o.progress = progress;
        return io::loadVolume(p, o);
    });
}

void pollLoad(Workbench& wb) {
    std::optional<LoadResult> result = wb.loader.poll();
    if (!result) {
        return;
    }
    const bool scripted = wb.waitingForLoad || !wb.startupLoadDone;
    if (result->loaded.volume) {
        installVolume(wb.state, std::move(result->loaded));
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
    if (wb.waitingForLoad || wb.loader.running() || !wb.startupLoadDone) {
        return;
    }
    if (wb.waitFrames > 0) {
        --wb.waitFrames;
        return;
    }
    if (!wb.pendingShot.empty()) {
        return;  // the screenshot of the previous step is still being taken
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
            moveFocalOnScreen(st, step.a, step.b, wb.viewportReport.panel.h);
            wb.editedThisFrame = true;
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
    }
}

bool scriptFinished(const Workbench& wb) {
    return wb.nextStep >= wb.script.size() && !wb.waitingForLoad && wb.pendingShot.empty() &&
           wb.waitFrames == 0 && !wb.loader.running();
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
    const int w = int(wb.viewportReport.panel.w);
    const int h = int(wb.viewportReport.panel.h);
    if (st.data.volume.get() != wb.requestedVolume || st.sceneVersion != wb.requestedSceneVersion ||
        !(st.orbit.pose() == wb.requestedPose) || w != wb.requestedW || h != wb.requestedH) {
        RenderRequest r;
        r.volume = st.data.volume;
        r.scene = st.edit.scene;
        r.camera = st.orbit.pose().toCamera();
        r.width = w;
        r.height = h;
        r.background = vec3(0.03f, 0.03f, 0.05f);
        wb.requestedSerial = wb.renderer->request(std::move(r));
        wb.requestedVolume = st.data.volume.get();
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
        ImGui::MenuItem("ImGui demo", nullptr, &st.ui.showDemo);
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Help")) {
        ImGui::MenuItem("Shortcuts and mouse", "F1", &st.ui.showHelp);
        ImGui::EndMenu();
    }
    ImGui::EndMainMenuBar();
}

void drawControls(Workbench& wb, const ScreenRect& r) {
    AppState& st = wb.state;
    ImGui::SetNextWindowPos(ImVec2(float(r.x), float(r.y)));
    ImGui::SetNextWindowSize(ImVec2(float(r.w), float(r.h)));
    if (ImGui::Begin("Controls", nullptr, kFixed | ImGuiWindowFlags_NoTitleBar)) {
        if (ImGui::CollapsingHeader("Data", ImGuiTreeNodeFlags_DefaultOpen)) {
            bool cancel = false;
            drawDataPanel(st, wb.loader, wb.dataUi, cancel);
            if (cancel) {
                wb.loader.cancel();
            }
        }
        if (ImGui::CollapsingHeader("Slices and cursor", ImGuiTreeNodeFlags_DefaultOpen)) {
            wb.editedThisFrame |= drawSlicePanel(st);
        }
        if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) {
            drawViewPanel(st);
        }
        if (ImGui::CollapsingHeader("Context")) {
            wb.sceneEditedThisFrame |= drawContextPanel(st);
        }
        if (ImGui::CollapsingHeader("Focal region")) {
            wb.sceneEditedThisFrame |= drawFocalPanel(st);
        }
        if (ImGui::CollapsingHeader("Rendering")) {
            wb.sceneEditedThisFrame |= drawRenderingPanel(st);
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
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(6, 2));
    if (ImGui::Begin("##status", nullptr,
                     kFixed | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar)) {
        const ImGuiIO& io = ImGui::GetIO();
        ImGui::Text("%5.1f ms/frame (%3.0f FPS)", 1000.0 / double(io.Framerate),
                    double(io.Framerate));
        if (wb.state.ui.showStats && wb.state.hasVolume()) {
            ImGui::SameLine(220);
            const dvec3 c = wb.state.edit.cursorWorldMm;
            ImGui::Text("cursor %.1f, %.1f, %.1f mm (LPS)", c.x, c.y, c.z);
        }
        if (!wb.state.messages.empty()) {
            ImGui::SameLine(520);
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
    const ViewportImage image{wb.viewTexture.valid() ? &wb.viewTexture : nullptr, wb.viewStatus,
                              wb.shownSerial > 0 ? &wb.shownStats : nullptr};
    if (st.ui.presentation) {
        drawViewport3D(st, ScreenRect{0, 0, W, H}, image, wb.viewportReport);
        return;
    }
    drawMenuBar(wb);
    const double top = double(ImGui::GetFrameHeight());
    const double statusH = double(ImGui::GetFrameHeight()) + 4.0;
    const double leftW = std::min(360.0 * double(io.FontGlobalScale), 0.4 * W);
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
    if (st.ui.showDemo) {
        ImGui::ShowDemoWindow(&st.ui.showDemo);
    }
}

void applyStyle(float scale) {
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
    style.ScaleAllSizes(scale);
    ImGui::GetIO().FontGlobalScale = scale;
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
    if (glfwInit() == 0) {
        std::fprintf(stderr,
                     "focal: error: cannot open a window (no display?). Headless runs: "
                     "xvfb-run -a focal ... or use the subcommands (focal --help)\n");
        return 1;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    // The title never carries patient identifiers (issue 6 item 8).
    wb->window =
        glfwCreateWindow(options.width, options.height, "Focal workbench", nullptr, nullptr);
    if (wb->window == nullptr) {
        std::fprintf(stderr, "focal: error: cannot create an OpenGL 3.3 core window\n");
        glfwTerminate();
        return 1;
    }
    glfwMakeContextCurrent(wb->window);
    const bool interactive = options.frames <= 0 && wb->script.empty();
    glfwSwapInterval(interactive ? 1 : 0);
    glfwSetWindowUserPointer(wb->window, &wb->drops);
    glfwSetDropCallback(wb->window, [](GLFWwindow* w, int count, const char** paths) {
        auto* drops = static_cast<std::vector<std::string>*>(glfwGetWindowUserPointer(w));
        for (int i = 0; i < count; ++i) {
            drops->emplace_back(paths[i]);
        }
    });

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // the layout is fixed; nothing to remember in cwd
    float xscale = 1.0f, yscale = 1.0f;
    glfwGetWindowContentScale(wb->window, &xscale, &yscale);
    applyStyle(std::max(1.0f, xscale));
    ImGui_ImplGlfw_InitForOpenGL(wb->window, true);
    ImGui_ImplOpenGL3_Init("#version 330");

    {
        // Scope: GL objects (textures) must die before the context.
        Workbench& w = *wb;
        w.renderer = std::make_unique<RenderService>();
        w.dataUi.pathInput = options.input;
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
            if (w.dataUi.loadRequested) {
                w.dataUi.loadRequested = false;
                startLoad(w, w.dataUi.requestPath, w.dataUi.requestOptions);
            }
            runScriptStep(w);
            updateRender(w);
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
