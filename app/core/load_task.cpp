// LoadTask implementation (issue 6 item 4). One worker thread per load; results cross threads
// under a mutex; cancellation is cooperative through the ProgressCallback (renderer/progress.h).
// Any exception in the loader becomes the result's error text, so a failed load never crashes the
// UI.
#include "app/core/load_task.h"

#include <chrono>
#include <exception>
#include <filesystem>

#include "app/core/render_service.h"

namespace focal::app {

LoadTask::~LoadTask() {
    m_cancel = true;
    join();
}

void LoadTask::join() {
    if (m_thread.joinable()) {
        m_thread.join();
    }
}

void LoadTask::start(const std::string& path, LoadFunction load) {
    m_cancel = true;
    join();
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_result.reset();
        m_stage = "starting";
    }
    m_path = path;
    m_cancel = false;
    m_fraction = 0.0;
    m_running = true;
    m_thread = std::thread([this, path, load = std::move(load)] {
        lowerThreadPriority();
        const auto t0 = std::chrono::steady_clock::now();
        LoadResult result;
        const ProgressCallback progress = [this](double fraction, const std::string& stage) {
            m_fraction = fraction;
            {
                std::lock_guard<std::mutex> lock(m_mutex);
                m_stage = stage;
            }
            return !m_cancel.load();
        };
        try {
            VolumePtr volume = load(path, progress);
            if (m_cancel) {
                throw Cancelled();
            }
            if (!volume) {
                throw std::runtime_error(path + ": the loader returned no volume");
            }
            progress(1.0, "histogram");
            result.loaded.histogram = computeHistogram(*volume, 512);
            result.loaded.volume = std::move(volume);
            result.loaded.path = path;
            result.loaded.name = displayName(path);
        } catch (const Cancelled&) {
            result.cancelled = true;
            result.error = "cancelled";
        } catch (const std::exception& e) {
            result.error = e.what();
        }
        result.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_result = std::move(result);
        }
        m_running = false;
    });
}

std::string LoadTask::stage() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_stage;
}

std::optional<LoadResult> LoadTask::poll() {
    std::optional<LoadResult> out;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        out.swap(m_result);
    }
    if (out) {
        join();
    }
    return out;
}

std::string displayName(const std::string& path) {
    std::filesystem::path p(path);
    while (!p.empty() && p.filename().empty()) {
        p = p.parent_path();
    }
    const std::string name = p.filename().string();
    return name.empty() ? path : name;
}

}  // namespace focal::app
