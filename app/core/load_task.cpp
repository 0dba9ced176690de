// LoadTask implementation: one worker thread per load, results under a mutex,
// cooperative cancel (renderer/core/progress.h); any loader exception becomes the error text, so a
// failed load never crashes the UI. Phantom labels are rebuilt noise-free on the CT's grid.
#include "app/core/load_task.h"

#include <chrono>
#include <exception>
#include <filesystem>

#include "app/core/render_service.h"
#include "renderer/synthetic/phantom.h"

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

void LoadTask::start(const std::string& path, LoadFunction load, LabelsFunction labels) {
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
    m_thread = std::thread([this, path, load = std::move(load), labels = std::move(labels)] {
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
            if (labels) {
                progress(1.0, "labels");
                result.loaded.labels = labels(path, volume);
            }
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

bool isBuiltInPhantom(const std::string& volumePath) {
    return volumePath == "phantom" || volumePath.rfind("phantom:", 0) == 0;
}

VolumePtr builtInPhantomLabels(const Volume& ct) {
    synthetic::PhantomOptions options;
    options.dims = ct.dims();
    options.spacingMm = ct.spacingMm();
    options.noise = false;  // labels come from the anatomy alone; the noise pass is skipped
    VolumePtr labels = synthetic::makeAbdominalPhantom(options).labels;
    const VolumeGeometry& a = labels->geometry();
    const VolumeGeometry& b = ct.geometry();
    if (a.dims != b.dims || a.spacingMm != b.spacingMm || a.originMm != b.originMm ||
        a.direction != b.direction) {
        return nullptr;
    }
    return labels;
}

LoadedLabels builtInLabels(const std::string& path, const VolumePtr& ct) {
    LoadedLabels out;
    if (!ct || !isBuiltInPhantom(path)) {
        return out;
    }
    VolumePtr labels = builtInPhantomLabels(*ct);
    if (!labels) {
        return out;  // not the phantom's grid (cannot happen for io's phantom): no labels
    }
    static const char* const kNames[] = {"air",    "body", "liver", "vessel",
                                         "tumour", "bone", "fat",   "muscle"};
    out.present = labelsPresent(*labels);
    for (LabelCount& l : out.present) {
        if (l.label >= 0 && std::size_t(l.label) < std::size(kNames)) {
            l.name = kNames[l.label];
        }
    }
    out.volume = std::move(labels);
    out.name = "phantom labels";
    return out;
}

LoadTask::LoadFunction labelVolumeLoader(VolumePtr ct, io::LoadOptions options) {
    return
        [ct = std::move(ct), options](const std::string& path, const ProgressCallback& progress) {
            if (!ct) {
                throw std::runtime_error(path + ": no volume is loaded to put the labels on");
            }
            io::LoadOptions o = options;
            o.progress = progress;
            return io::loadLabelVolume(path, *ct, o);
        };
}

std::string applyLabelLoad(AppState& state, LoadResult result, const Volume* forVolume) {
    std::string error;
    if (result.cancelled) {
        error = "label load cancelled";
    } else if (!result.error.empty()) {
        error = "labels not loaded: " + result.error;
    } else if (!result.loaded.volume) {
        error = "labels not loaded: " + result.loaded.path + ": no volume";
    } else if (state.data.volume.get() != forVolume || forVolume == nullptr) {
        error = "labels not loaded: " + result.loaded.path +
                ": the volume changed while the labels were loading";
    }
    if (!error.empty()) {
        state.lastError = error;  // volume and labels stay as they are
        return error;
    }
    LoadedLabels labels;
    labels.present = labelsPresent(*result.loaded.volume);
    labels.volume = std::move(result.loaded.volume);
    labels.path = result.loaded.path;
    labels.name = result.loaded.name;
    installLabels(state, std::move(labels));
    state.lastError.clear();
    return "";
}

}  // namespace focal::app
