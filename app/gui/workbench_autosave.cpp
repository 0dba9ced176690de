// The workbench's autosave: saving ~2 s after the last change, the recovery prompt at start
// (like ParaView's), restoring once the session's volume is loaded, and the exit. The files,
// locks and atomic writes are app/core/autosave. METHOD: none (docs/RELIABILITY.md).
#include <imgui.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "app/core/load_task.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/workbench_state.h"

namespace focal::app {

namespace {

volatile std::sig_atomic_t g_exitSignal = 0;

void onExitSignal(int signal) {
    g_exitSignal = signal;
}

// What a save would record changes with: scene version, view, window, cursor, volume, labels.
std::string fingerprint(const AppState& s) {
    const OrbitPose& p = s.orbit.pose();
    char buf[512];
    std::snprintf(buf, sizeof buf, "%" PRIu64 " %a %a %a %a %a %a %d %a %a %a %a %a %a %p %p",
                  s.sceneVersion, p.targetMm.x, p.targetMm.y, p.targetMm.z, p.distanceMm, p.yawRad,
                  p.pitchRad, p.orthographic ? 1 : 0, p.fovYRad, s.edit.window.width,
                  s.edit.window.level, s.edit.cursorWorldMm.x, s.edit.cursorWorldMm.y,
                  s.edit.cursorWorldMm.z, static_cast<const void*>(s.data.volume.get()),
                  static_cast<const void*>(s.data.labels.volume.get()));
    return buf;
}

bool isBuiltIn(const std::string& path) {
    return path == "phantom" || path.rfind("phantom:", 0) == 0;
}

void report(Workbench& wb, const std::string& line) {
    std::fprintf(stderr, "focal: warning: %s\n", line.c_str());
    addMessage(wb.state, line);
}

std::string savedAtText(const RecoveryCandidate& c) {
    const auto since = std::filesystem::file_time_type::clock::now() - c.savedAt;
    const long long minutes = std::chrono::duration_cast<std::chrono::minutes>(since).count();
    return minutes < 1 ? "less than a minute ago" : std::to_string(minutes) + " min ago";
}

// Starts restoring `c`: reopen its volume (or ask for it), applied in updateAutosave.
void beginRestore(Workbench& wb, RecoveryCandidate c) {
    const std::string& path = c.record.volumePath;
    std::error_code ec;
    const bool sameVolume =
        wb.state.hasVolume() && c.record.session.session &&
        wb.state.data.volume->contentHash() == c.record.session.session->volumeHash;
    if (!sameVolume && (isBuiltIn(path) || std::filesystem::exists(path, ec))) {
        wb.dataUi.pathInput = path;
        startLoad(wb, path, io::LoadOptions{});
    } else if (!sameVolume) {
        // The existing open-volume path asks for it: the Data panel, its path field filled.
        wb.dataUi.pathInput = path;
        report(wb, "restore: the session's volume " + path +
                       " has moved or is gone; open it in the Data panel (the session is applied "
                       "to the volume with hash " +
                       io::hashToHex(c.record.session.session ? c.record.session.session->volumeHash
                                                              : 0) +
                       ")");
    }
    wb.restoring = std::move(c);
}

// Where the button is in the screenshot layout file (the gui tests click it).
void recordButton(AppState& state, const char* name) {
    const ImVec2 lo = ImGui::GetItemRectMin();
    const ImVec2 hi = ImGui::GetItemRectMax();
    state.ui.widgetRects.push_back(
        {name, {double(lo.x), double(lo.y), double(hi.x - lo.x), double(hi.y - lo.y)}});
}

}  // namespace

bool exitSignalled() {
    return g_exitSignal != 0;
}

void startAutosave(Workbench& wb) {
    const char* own = std::getenv("FOCAL_STATE_DIR");
    // Scripted and --frames runs stay hermetic unless a test names a folder.
    if (!wb.persist && (own == nullptr || own[0] == '\0')) {
        return;
    }
    const std::filesystem::path dir = autosaveDir();
    if (dir.empty()) {
        return;
    }
    std::signal(SIGINT, onExitSignal);
    std::signal(SIGTERM, onExitSignal);
    std::signal(SIGHUP, onExitSignal);
    RecoveryScan scan = scanAutosaves(dir);
    for (const std::string& r : scan.reports) {
        report(wb, r);
    }
    wb.recovery = std::move(scan.found);
    std::string error;
    wb.autosave = AutosaveSlot::open(dir, static_cast<long>(::getpid()), error);
    if (!wb.autosave) {
        report(wb, "autosave off: " + error);
    }
}

void updateAutosave(Workbench& wb, double nowS) {
    AppState& st = wb.state;
    if (wb.restoring && !wb.loader.running() && st.hasVolume() &&
        wb.restoring->record.session.session &&
        st.data.volume->contentHash() == wb.restoring->record.session.session->volumeHash) {
        for (const std::string& w : applyAutosave(st, wb.restoring->record, wb.restoring->file)) {
            report(wb, w);
        }
        addMessage(st, "restored the session of " + displayName(wb.restoring->record.volumePath));
        dismissRecovery(*wb.restoring);
        wb.restoring.reset();
        wb.editedThisFrame = true;
    }
    if (!wb.autosave) {
        return;
    }
    const std::string seen = fingerprint(st);
    if (seen != wb.autosaveSeen) {
        wb.autosaveSeen = seen;
        wb.autosaveDebounce.changed(nowS);
    }
    if (!wb.autosaveDebounce.due(nowS) || !st.hasVolume()) {
        return;
    }
    wb.autosaveDebounce.saved();
    const io::AutosaveRecord record =
        autosaveRecord(st, std::max(1, st.ui.viewportWidthPx), std::max(1, st.ui.viewportHeightPx),
                       kViewBackground, static_cast<long>(::getpid()));
    const std::string text = io::autosaveToJson(record);
    if (text == wb.autosaveSavedText) {
        return;
    }
    const std::string error = wb.autosave->save(record);
    if (!error.empty()) {
        report(wb, "autosave failed (the previous autosave is kept): " + error);
        return;
    }
    wb.autosaveSavedText = text;
}

void drawRecoveryPrompt(Workbench& wb) {
    if (wb.recovery.empty()) {
        return;
    }
    const char* title = "Restore the previous session?";
    if (!ImGui::IsPopupOpen(title)) {
        ImGui::OpenPopup(title);
    }
    if (!ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        return;
    }
    const RecoveryCandidate& c = wb.recovery.front();
    ImGui::TextUnformatted("The workbench did not close normally. Its last session was saved");
    ImGui::Text("%s, on %s.", savedAtText(c).c_str(), displayName(c.record.volumePath).c_str());
    std::error_code ec;
    if (!isBuiltIn(c.record.volumePath) && !std::filesystem::exists(c.record.volumePath, ec)) {
        ImGui::TextColored(ImVec4(1.0f, 0.7f, 0.3f, 1.0f),
                           "Its volume has moved (%s): Restore asks for it in the Data panel.",
                           c.record.volumePath.c_str());
    }
    if (wb.recovery.size() > 1) {
        ImGui::TextDisabled("(%zu more after this one)", wb.recovery.size() - 1);
    }
    bool answered = false;
    if (ImGui::Button("Restore")) {
        beginRestore(wb, std::move(wb.recovery.front()));
        answered = true;
    }
    recordButton(wb.state, "recovery-restore");
    ImGui::SameLine();
    const bool discard = ImGui::Button("Discard");
    recordButton(wb.state, "recovery-discard");
    if (discard && !answered) {
        dismissRecovery(wb.recovery.front());
        addMessage(wb.state, "discarded the previous session");
        answered = true;
    }
    if (answered) {
        wb.recovery.erase(wb.recovery.begin());
        // A restore being applied waits: the others are asked about afterwards.
        ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
}

void finishAutosave(Workbench& wb) {
    if (!wb.autosave) {
        return;
    }
    if (exitSignalled()) {
        // Ended from outside (logout, kill): the latest state, kept for the next start to offer.
        if (wb.state.hasVolume()) {
            const std::string error =
                wb.autosave->save(autosaveRecord(wb.state, std::max(1, wb.state.ui.viewportWidthPx),
                                                 std::max(1, wb.state.ui.viewportHeightPx),
                                                 kViewBackground, static_cast<long>(::getpid())));
            if (!error.empty()) {
                std::fprintf(stderr, "focal: warning: autosave at exit failed: %s\n",
                             error.c_str());
            }
        }
        wb.autosave.reset();
        return;
    }
    wb.autosave->discard();
    wb.autosave.reset();
}

}  // namespace focal::app
