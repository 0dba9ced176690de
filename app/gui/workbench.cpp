// The workbench main loop: GLFW + GL 3.3 core + ImGui 1.86, the window, high-DPI start-up, the
// settings file, and each frame's order of work (loads, script step, 3D view, exports, drawing,
// undo); the frame-time summary of non-interactive runs. METHOD: none. One script step a frame.
#include "app/workbench.h"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/core/preset_lookup.h"
#include "app/core/settings_store.h"
#include "app/core/window_presets.h"
#include "app/gui/workbench_state.h"

namespace focal::app {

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
    // The title never carries patient identifiers.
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
        {
            // The folders `--preset NAME` searches, then ./presets when it is another one.
            std::error_code ec;
            for (const auto& dir : presetSearchDirs()) {
                if (std::filesystem::is_directory(dir, ec)) {
                    w.presetsUi.presetDirs.push_back(dir);
                }
            }
            const auto local = std::filesystem::absolute("presets", ec);
            const auto same = [&](const std::filesystem::path& d) {
                return std::filesystem::equivalent(local, d, ec);
            };
            if (!ec && std::filesystem::is_directory(local, ec) &&
                std::none_of(w.presetsUi.presetDirs.begin(), w.presetsUi.presetDirs.end(), same)) {
                w.presetsUi.presetDirs.push_back(local);
            }
        }
        startLoad(w, options.input, io::LoadOptions{});
        startAutosave(w);
        while (glfwWindowShouldClose(w.window) == 0 && !exitSignalled()) {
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
            drawRecoveryPrompt(w);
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
                // The request leaves in the frame of the edit rather than at the next frame's
                // start: a slider's value reaches the render thread one UI frame sooner.
                updateRender(w);
            }
            w.undo.update(w.state.edit, w.editedThisFrame || w.sceneEditedThisFrame, settled);
            updateAutosave(w, glfwGetTime());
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
        finishAutosave(w);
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
