// Autosave of the workbench session (docs/RELIABILITY.md): the state folder, atomic writes
// (temp file in the same folder, fsync, rename), one file per process guarded by an flock lock,
// and the start-up scan for files whose owner died. No ImGui. METHOD: none.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/core/app_state.h"
#include "io/autosave_io.h"

namespace focal::app {

// FOCAL_STATE_DIR if set, else $XDG_STATE_HOME/focal, else ~/.local/state/focal; empty when none
// of them is set (then nothing is autosaved).
std::filesystem::path autosaveDir();

// Replaces `path` with `text` so that a crash at any point leaves either the old file or the new
// one: a temporary file beside it, fsync, rename over it, fsync of the folder. "" or the error;
// on an error the old file is untouched and the temporary file removed.
std::string writeFileAtomically(const std::filesystem::path& path, const std::string& text);

// An exclusive flock() on a lock file, held while the object lives (and by no one once the
// process dies, however it dies).
class FileLock {
public:
    // nullopt when another open file (this process or another) holds the lock, or on an error.
    static std::optional<FileLock> tryLock(const std::filesystem::path& path);
    FileLock(FileLock&& other) noexcept;
    FileLock& operator=(FileLock&& other) noexcept;
    FileLock(const FileLock&) = delete;
    FileLock& operator=(const FileLock&) = delete;
    ~FileLock();
    const std::filesystem::path& path() const { return m_path; }

private:
    FileLock(int fd, std::filesystem::path path) : m_fd(fd), m_path(std::move(path)) {}
    int m_fd = -1;
    std::filesystem::path m_path;
};

// This process's autosave file, session-<id>.json, and its lock session-<id>.lock; <id> is the
// PID (then PID-1, PID-2, ... when that name is locked or still holds an unrecovered file).
class AutosaveSlot {
public:
    // Creates the folder and takes the lock; nullptr and `error` when it cannot.
    static std::unique_ptr<AutosaveSlot> open(const std::filesystem::path& dir, long pid,
                                              std::string& error);
    const std::filesystem::path& file() const { return m_file; }
    std::string save(const io::AutosaveRecord& record);  // writeFileAtomically; "" or the error
    // A clean exit: the file and the lock file go, so the next start offers nothing.
    void discard();

private:
    AutosaveSlot(FileLock lock, std::filesystem::path file)
        : m_lock(std::move(lock)), m_file(std::move(file)) {}
    FileLock m_lock;
    std::filesystem::path m_file;
};

// An autosave whose owner holds no lock (it crashed or was killed). The claim is that owner's
// lock, now ours: a second workbench starting at the same time does not offer it too.
struct RecoveryCandidate {
    std::filesystem::path file;
    io::AutosaveRecord record;
    std::filesystem::file_time_type savedAt;
    std::shared_ptr<FileLock> claim;
};

struct RecoveryScan {
    std::vector<RecoveryCandidate> found;  // newest first
    std::vector<std::string> reports;      // corrupt or foreign files set aside, one line each
};

// The session-*.json files of `dir` that no live process holds. A file that does not parse as
// an autosave is renamed <file>.corrupt-<UTC time> and reported; stale temporary files go.
// Never throws.
RecoveryScan scanAutosaves(const std::filesystem::path& dir);

// Restored or discarded: the file and its lock file are removed, the claim released.
void dismissRecovery(RecoveryCandidate& candidate);

// Renames a bad autosave to <file>.corrupt-<YYYYmmddTHHMMSSZ> (a number is added if that exists);
// the new path, or "" when even the rename failed.
std::filesystem::path setAside(const std::filesystem::path& file);

// Debouncing: a save is due kDelayS after the last change, so a slider drag is saved once.
class AutosaveDebounce {
public:
    static constexpr double kDelayS = 2.0;
    void changed(double nowS) { m_lastChangeS = nowS; }
    bool due(double nowS) const { return m_lastChangeS && nowS - *m_lastChangeS >= kDelayS; }
    bool pending() const { return m_lastChangeS.has_value(); }
    void saved() { m_lastChangeS.reset(); }

private:
    std::optional<double> m_lastChangeS;
};

// What the autosave holds for `state`: sessionPreset() at the 3D view's size plus, in this local
// file only, the label file's path, the volume's path and the exact view (orbit pose, window,
// cursor).
io::AutosaveRecord autosaveRecord(const AppState& state, int widthPx, int heightPx,
                                  const vec3& background, long pid);

// Restores a record into a state whose current volume is the record's: applyPreset, then the
// exact orbit pose, window and cursor, then the label volume (applySessionLabels, `file` names
// it in messages). Returns the warnings.
std::vector<std::string> applyAutosave(AppState& state, const io::AutosaveRecord& record,
                                       const std::filesystem::path& file);

}  // namespace focal::app
