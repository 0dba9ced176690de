// LoadTask: loads a volume on a background thread with progress and cancel (issue 6 item 4).
// The loader is a function (io::loadVolume in the app, a synthetic maker in tests); the histogram
// for the window default and the TF backdrop is computed on the same thread.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/core/app_state.h"
#include "renderer/progress.h"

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

    LoadTask() = default;
    LoadTask(const LoadTask&) = delete;
    LoadTask& operator=(const LoadTask&) = delete;
    ~LoadTask();

    // Starts loading; a load already running is cancelled and joined first.
    void start(const std::string& path, LoadFunction load);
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

}  // namespace focal::app
