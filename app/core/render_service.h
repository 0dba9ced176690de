// RenderService: renders the 3D view off the UI thread, progressively (1/4, 1/2, full) or at one
// adaptive level while the user interacts (adaptive_quality.h), with the features and bricks the
// settings need; a focal-only change recasts only the focal pixels of the kept full-quality image
// (METHOD §7, change_set.h). A newer request makes the work in progress stop at its next check.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "renderer/classify/transfer_function.h"
#include "renderer/core/camera.h"
#include "renderer/core/frame_stats.h"
#include "renderer/core/image.h"
#include "renderer/core/render_settings.h"
#include "renderer/core/volume.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/focal/focal_footprint.h"
#include "renderer/focal/focal_shape.h"

namespace focal::app {

// Everything a frame depends on besides the volume and the camera (what the panels edit).
struct RenderScene {
    // The workbench's defaults: RenderSettings' own, with the step chosen per context mode from
    // the bench (SamplingSettings::stepAuto).
    RenderSettings settings = [] {
        RenderSettings s;
        s.sampling.stepAuto = true;
        return s;
    }();
    FeatureSettings features;
    TransferFunction contextTf = tfPresetSoftTissue();
    TransferFunction focalTf = tfPresetContrastVessels();
    FocalShape focal;
};

// Which renderer draws the 3D view (docs/GL.md): Auto is the GL backend on a hardware GPU with
// OpenGL 4.3, the CPU renderer otherwise; Gl uses any GL (a software rasteriser too); Cpu never
// touches GL. GL frames are whole frames (no progressive CPU recast of the focal pixels).
enum class RenderBackend : std::uint8_t { Auto, Cpu, Gl };
const char* toString(RenderBackend b);  // "auto", "cpu", "gl"

struct RenderRequest {
    VolumePtr volume;
    VolumePtr labels;  // the volume's label volume (label objects match it); may be null
    RenderScene scene;
    Camera camera;
    int width = 0;  // full-quality image size in pixels
    int height = 0;
    vec3 background{0.0f};
    RenderBackend backend = RenderBackend::Auto;
    // Adaptive quality (adaptive_quality.h): the frame time to hold while the user interacts, in
    // ms; 0 turns it off (every request renders progressiveLevels).
    double targetFrameMs = 0.0;
    // The user is dragging (the 3D view, a slider, a TF point): with targetFrameMs, one level, the
    // finest predicted to fit. The request after the drag, without it, gives the full frame.
    bool interacting = false;
};

struct RenderedFrame {
    std::vector<std::uint8_t> rgba;  // width x height RGBA8, row 0 at the top
    int width = 0;
    int height = 0;
    int downscale = 1;  // progressiveLevels' or kAdaptiveLevels' (1: full quality)
    std::uint64_t serial = 0;
    FrameStats stats;
    double featureMs = 0.0;  // features + bricks built for this frame (0 when cached)
    // Made from the previous full-quality image: its focal pixels recast (a focal-only change,
    // stats count only those rays) or re-composited over a new background (no pixel changed).
    bool incremental = false;
    // What drew it: "cpu", "gl" or "cpu (...)" with the reason GL was not used when it was asked.
    std::string backend = "cpu";
    // The GL renderer, vendor and version (GlContext::describe) when GL drew the frame, else "".
    std::string glRenderer;
    bool interacting = false;  // one adaptive level of an interaction (RenderRequest::interacting)
    bool gpuFeatures = false;  // its gradient and mask were built on the GPU (GlFeatureBuilder)
};

class RenderService {
public:
    // `features`: the cache the feature parts come from (shared with the A/B view); null: its own.
    explicit RenderService(std::shared_ptr<FeatureCache> features = nullptr);
    ~RenderService();
    RenderService(const RenderService&) = delete;
    RenderService& operator=(const RenderService&) = delete;

    // Replaces any pending request; the work in progress (a feature build, a level, a recast)
    // stops at its next check and is dropped, then the newest request starts at the coarse level.
    // Returns the request's serial.
    std::uint64_t request(RenderRequest r);
    // The newest finished image, once.
    std::optional<RenderedFrame> takeFrame();
    bool busy() const { return m_busy; }
    // "features 40 %", "rendering 1/4", "" when idle.
    std::string status() const;
    // The message of the last failure (an exception in a stage), or "".
    std::string lastError() const;
    // The feature parts of every frame come from here: a tau or hysteresis change reuses the
    // gradient, |g| and smoothed field, a camera, TF or focal change reuses everything.
    const std::shared_ptr<FeatureCache>& featureCache() const { return m_features; }

    // When the worker last began a request: its serial and the time from request() to the start
    // of its work, which includes the older work reaching its next check. serial 0: none yet.
    struct StartRecord {
        std::uint64_t serial = 0;
        double latencyMs = 0.0;
    };
    StartRecord lastStart() const;
    // How many times the worker's GPU feature builder ran the gradient pass (0 before GL features
    // were first built): a tau or hysteresis change must not add one.
    int gpuGradientBuilds() const { return m_gpuGradientBuilds.load(); }

private:
    void loop();
    // True once a newer request (or the destructor) supersedes the one in progress.
    bool superseded() const { return m_newRequest.load() || m_stop.load(); }

    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    std::optional<RenderRequest> m_pending;
    std::chrono::steady_clock::time_point m_pendingSince;
    StartRecord m_lastStart;
    std::uint64_t m_nextSerial = 0;
    std::optional<RenderedFrame> m_done;
    std::string m_status;
    std::string m_error;
    std::atomic<bool> m_busy{false};
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_newRequest{false};
    std::atomic<int> m_gpuGradientBuilds{0};
    std::shared_ptr<FeatureCache> m_features;
    // Last: members are built in declaration order, and the worker reads all of the above.
    std::thread m_thread;
};

// Lowers the calling thread's scheduling priority (nice 10) so background work yields to the UI.
void lowerThreadPriority();

// Downscale levels used for a w x h request: 4 and 2 only when the coarse image keeps >= 32 px.
std::vector<int> progressiveLevels(int width, int height);

// The preview of a focal-only change: `full` (the last full-quality image) with the pixels set in
// `changed` taken from `coarse` (the same view at width / f x height / f, nearest pixel).
Image focalPreview(const Image& full, const Image& coarse, const PixelMask& changed);

}  // namespace focal::app
