// LoadTask: loads a volume or a label volume on a background thread with progress and cancel
// (docs/GUI.md). The loader is a function (io in the app, a synthetic maker in tests); the
// histogram is computed on the same thread; applyLabelLoad installs labels or reports the error.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/core/app_state.h"
#include "io/volume_loader.h"
#include "renderer/core/progress.h"

namespace focal::app {

struct LoadResult {
    LoadedVolume loaded;  // volume set on success
    std::string error;    // non-empty on failure (the IoError text)
    bool cancelled = false;
    double seconds = 0.0;
};

class LoadTask {
public:
    using LoadFunction = std::function<VolumePtr(const std::string& path, const ProgressCallback&)>;
    // Labels that come with a loaded volume (the phantom's), computed on the load thread.
    using LabelsFunction = std::function<LoadedLabels(const std::string& path, const VolumePtr&)>;

    LoadTask() = default;
    LoadTask(const LoadTask&) = delete;
    LoadTask& operator=(const LoadTask&) = delete;
    ~LoadTask();

    // Starts loading; a load already running is cancelled and joined first. `labels` (may be
    // empty) gives the result's loaded.labels.
    void start(const std::string& path, LoadFunction load, LabelsFunction labels = {});
    void cancel() { m_cancel = true; }
    bool running() const { return m_running; }
    // Progress of the running load: fraction in [0, 1] and the stage name.
    double fraction() const { return m_fraction; }
    std::string stage() const;
    const std::string& path() const { return m_path; }
    // The finished result, once; nullopt while running or when nothing finished.
    std::optional<LoadResult> poll();

private:
    void join();

    std::thread m_thread;
    std::string m_path;
    std::atomic<bool> m_cancel{false};
    std::atomic<bool> m_running{false};
    std::atomic<double> m_fraction{0.0};
    mutable std::mutex m_mutex;
    std::string m_stage;
    std::optional<LoadResult> m_result;
};

// The display name of a path: its last component (no folders above it).
std::string displayName(const std::string& path);

// "phantom" or "phantom:WxHxD": the spellings io::loadVolume builds the phantom from.
bool isBuiltInPhantom(const std::string& volumePath);

// The phantom's ground-truth labels on `ct`'s grid (the CT's dims and spacing, no noise: the
// labels come from the anatomy alone). Null when `ct` is not on that grid. `focal render` rebuilds
// a session's phantom labels with it, so they are the workbench's bytes.
VolumePtr builtInPhantomLabels(const Volume& ct);

// The labels that come with a volume: for `phantom` / `phantom:WxHxD` the phantom's ground-truth
// labels on the CT's grid, with the anatomical names; for any other path none.
LoadedLabels builtInLabels(const std::string& path, const VolumePtr& ct);

// The load function of a label volume for `ct` (io::loadLabelVolume: integer voxels, the CT's
// dims and geometry within 0.01 voxel, else an IoError naming the file and the numbers).
LoadTask::LoadFunction labelVolumeLoader(VolumePtr ct, io::LoadOptions options = {});

// Applies a finished label load that was started for the CT `forVolume`. Success: the labels
// become current (installLabels), the error line is cleared. Failure, cancel, or a CT that changed
// meanwhile: the current volume and labels stay, state.lastError says why (an io error names the
// file). Returns "" on success, else the message shown.
std::string applyLabelLoad(AppState& state, LoadResult result, const Volume* forVolume);

}  // namespace focal::app
