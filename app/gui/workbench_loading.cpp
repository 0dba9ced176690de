// The workbench's background loads: volumes (startup, Data panel, drops, scripts) and label
// volumes (Data panel, sessions), applied when finished; a session's label hash is checked.
// METHOD: none. A failed load keeps the current volume; a scripted one exits with code 2.
#include <cstdio>
#include <optional>
#include <string>

#include "app/core/window_presets.h"
#include "app/gui/workbench_state.h"
#include "io/image_io.h"

namespace focal::app {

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
        // The status line shows the last message: the reader noise goes on the same line.
        const std::string readerLine =
            io::readerWarningSummary(wb.state.data.volume->info(), "the Data panel lists them");
        addMessage(wb.state, readerLine.empty() ? std::string(line) : line + ("; " + readerLine));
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

}  // namespace focal::app
