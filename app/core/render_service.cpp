// RenderService: one worker thread; features (a FeatureCache, or the GPU's on the GL backend) and
// bricks rebuilt only when their inputs change; coarse levels use w/f x h/f (METHOD §1); a
// focal-only change shows a coarse preview of the footprints, then recasts them into a copy of the
// kept float image, so abandoning a recast for a newer request leaves the kept image exact.
#include "app/core/render_service.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "app/core/adaptive_quality.h"
#include "app/core/change_set.h"
#include "app/core/gl_self_test.h"
#include "renderer/core/image.h"
#include "renderer/cpu/cpu_renderer.h"
#ifdef FOCAL_HAVE_GL
#include "renderer/gl/gl_renderer.h"
#endif
#include "renderer/renderer.h"

namespace focal::app {

namespace {

// A frame's picture: `image` over the background as RGBA8, at 1/downscale of the view.
void setPicture(RenderedFrame& frame, const Image& image, const vec3& background, int downscale,
                std::uint64_t serial) {
    frame.rgba = image.toRgba8(background);
    frame.width = image.width();
    frame.height = image.height();
    frame.downscale = downscale;
    frame.serial = serial;
}

}  // namespace

void lowerThreadPriority() {
    // Linux: nice is per thread and inherited by threads created from this one (TBB's workers
    // when this thread first uses TBB), so the UI thread keeps a core on a 2-core machine.
    setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
}

std::vector<int> progressiveLevels(int width, int height) {
    std::vector<int> levels;
    for (int f : {4, 2}) {
        if (width / f >= 32 && height / f >= 32) {
            levels.push_back(f);
        }
    }
    levels.push_back(1);
    return levels;
}

Image focalPreview(const Image& full, const Image& coarse, const PixelMask& changed) {
    Image out = full;
    const PixelRect r = changed.bounds();
    const int w = full.width();
    const int h = full.height();
    for (int y = std::max(r.y0, 0); y < std::min(r.y1, h); ++y) {
        for (int x = std::max(r.x0, 0); x < std::min(r.x1, w); ++x) {
            if (changed.test(x, y)) {
                out.at(x, y) = coarse.at(std::min(x * coarse.width() / w, coarse.width() - 1),
                                         std::min(y * coarse.height() / h, coarse.height() - 1));
            }
        }
    }
    return out;
}

// The worker starts in the body, and m_thread is the last member: loop() reads the mutex,
// condition variable and flags, and starting it in the initialiser list raced their construction.
RenderService::RenderService(std::shared_ptr<FeatureCache> features)
    : m_features(features ? std::move(features) : std::make_shared<FeatureCache>()) {
    m_thread = std::thread([this] { loop(); });
}

RenderService::~RenderService() {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_stop = true;
    }
    m_wake.notify_all();
    m_thread.join();
}

std::uint64_t RenderService::request(RenderRequest r) {
    std::uint64_t serial = 0;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_pending = std::move(r);
        m_pendingSince = std::chrono::steady_clock::now();
        serial = ++m_nextSerial;
        m_newRequest = true;
        m_busy = true;
    }
    m_wake.notify_all();
    return serial;
}

std::optional<RenderedFrame> RenderService::takeFrame() {
    std::lock_guard<std::mutex> lock(m_mutex);
    std::optional<RenderedFrame> out;
    out.swap(m_done);
    return out;
}

std::string RenderService::status() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_status;
}

std::string RenderService::lastError() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_error;
}

RenderService::StartRecord RenderService::lastStart() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_lastStart;
}

const char* toString(RenderBackend b) {
    switch (b) {
        case RenderBackend::Cpu:
            return "cpu";
        case RenderBackend::Gl:
            return "gl";
        case RenderBackend::Auto:
            break;
    }
    return "auto";
}

namespace {

// The worker thread's GL backend: its own headless context (GL contexts belong to one thread),
// made on the first request that asks for GL; `note` says why GL is not used. The first ray
// caster made is held to the CPU by runSelfTest; a failure keeps GL off for the service's life.
struct WorkerGl {
#ifdef FOCAL_HAVE_GL
    std::unique_ptr<gl::GlContext> context;
    std::unique_ptr<gl::GlRenderer> renderer;
    std::unique_ptr<gl::GlFeatureBuilder> featureBuilder;
    std::shared_ptr<const FeatureVolumes::Magnitude> magnitude;  // the builder's |g| read back
    int magnitudeBuild = -1;  // featureBuilder's gradientBuilds() when `magnitude` was read
#endif
    bool tried = false;
    bool software = false;
    bool selfTestFailed = false;
    bool featuresFailed = false;  // the feature passes did not compile: the CPU builds features
    bool renewed = false;  // the context was made anew: features derived from the old one are gone
    std::string note;

    // The GL renderer for this request, or null (then `note` is the reason). The context is made
    // once; the ray caster is compiled only when a request will use it (not for `auto` on a
    // software rasteriser).
    Renderer* forRequest(RenderBackend b) {
        if (b == RenderBackend::Cpu) {
            return nullptr;
        }
#ifdef FOCAL_HAVE_GL
        if (renderer != nullptr && renderer->contextLost()) {
            // After a GPU reset the context is unusable: make a new one (and test it again).
            std::fprintf(stderr, "focal: %s; making a new GL context\n",
                         renderer->lastBackend().c_str());
            featureBuilder.reset();
            magnitude.reset();
            magnitudeBuild = -1;
            renderer.reset();
            context.reset();
            tried = false;
            renewed = true;
        }
        if (!tried) {
            tried = true;
            try {
                context = gl::GlContext::createHeadless();
                software = context->info().software;
            } catch (const gl::GlError& e) {
                note = e.what();
            }
        }
        if (context == nullptr || selfTestFailed) {
            return nullptr;
        }
        if (b == RenderBackend::Auto && software) {
            note = context->info().renderer + " is a software rasteriser: auto draws on the CPU";
            return nullptr;
        }
        if (renderer == nullptr) {
            try {
                renderer = std::make_unique<gl::GlRenderer>(*context);
            } catch (const gl::GlError& e) {
                note = e.what();
                context.reset();
                return nullptr;
            }
            std::optional<std::string> failure;
            try {
                failure = runSelfTest(*renderer);
                if (!failure && renderer->lastBackend() != "gl") {
                    failure = "GL self-test drawn by the CPU: " + renderer->lastBackend();
                }
            } catch (const std::exception& e) {
                failure = std::string("GL self-test failed: ") + e.what();
            }
            if (failure) {
                std::fprintf(stderr, "focal: %s; the 3D view draws on the CPU\n", failure->c_str());
                note = *failure;
                selfTestFailed = true;
                renderer.reset();
                return nullptr;
            }
        }
        return renderer.get();
#else
        note = "this build has no GL backend";
        return nullptr;
#endif
    }

    // True when the GL renderer draws these settings itself (no CPU fall-back inside it).
    bool drawsOnGpu(const RenderInputs& inputs, const RenderSettings& settings) const {
#ifdef FOCAL_HAVE_GL
        return renderer != nullptr && !renderer->unsupported(inputs, settings);
#else
        (void)inputs;
        (void)settings;
        return false;
#endif
    }

    // Whether the GPU builds this request's features: GL draws it, it reads the gradient (a mode
    // without one must not see the GPU's gradient texture: the shader would shade with it), and
    // the builder takes the volume and settings (GlFeatureBuilder::unsupported).
    bool buildsFeatures(const RenderInputs& probe, const RenderSettings& settings,
                        const FeatureSettings& features, const FeatureRequest& need) {
#ifdef FOCAL_HAVE_GL
        if (!need.gradient || featuresFailed || !drawsOnGpu(probe, settings) ||
            !gl::GlFeatureBuilder::unsupported(*probe.volume, features).empty()) {
            return false;
        }
        if (featureBuilder == nullptr) {
            try {
                featureBuilder = std::make_unique<gl::GlFeatureBuilder>(*context);
            } catch (const gl::GlError& e) {
                std::fprintf(stderr, "focal: GPU features: %s; the CPU builds them\n", e.what());
                featuresFailed = true;
                return false;
            }
        }
        return true;
#else
        (void)probe;
        (void)settings;
        (void)features;
        (void)need;
        return false;
#endif
    }

    // Builds the features on the GPU (only what changed: a tau change reruns the mask pass) and
    // returns the CPU-side view of the read-back |g| and mask (no gradient vectors) that the brick
    // grid needs. The mask part only when `need.mask`, as FeatureCache::get gives it.
    FeatureVolumesPtr buildOnGpu(const Volume& volume, const FeatureSettings& settings,
                                 const FeatureRequest& need) {
#ifdef FOCAL_HAVE_GL
        gl::GlFeatureBuilder& b = *featureBuilder;
        b.build(volume, settings);
        if (magnitude == nullptr || magnitudeBuild != b.gradientBuilds()) {
            auto m = std::make_shared<FeatureVolumes::Magnitude>();
            m->values = b.magnitude();
            for (float v : m->values) {
                m->maxValue = std::max(m->maxValue, v);
            }
            m->epsilon = b.epsilon();
            magnitude = std::move(m);
            magnitudeBuild = b.gradientBuilds();
        }
        std::shared_ptr<FeatureVolumes::Mask> mask;
        if (need.mask) {
            mask = std::make_shared<FeatureVolumes::Mask>();
            mask->values = b.mask();
            mask->tauAbsolute = b.tauAbsolute();
            mask->tauLowAbsolute = b.tauLowAbsolute();
            mask->noiseSigma = b.noiseSigma();
            mask->noiseGain = b.noiseGain();
            mask->boundaryVoxels = static_cast<std::uint64_t>(
                std::count(mask->values.begin(), mask->values.end(), std::uint8_t{1}));
        }
        return std::make_shared<const FeatureVolumes>(volume, settings, magnitude, nullptr,
                                                      std::move(mask));
#else
        (void)volume;
        (void)settings;
        (void)need;
        return nullptr;
#endif
    }

    int gradientBuilds() const {
#ifdef FOCAL_HAVE_GL
        return featureBuilder != nullptr ? featureBuilder->gradientBuilds() : 0;
#else
        return 0;
#endif
    }

    // Makes the ray caster read the GPU-built features (on) or RenderInputs::features (off).
    void useGpuFeatures(bool on) {
#ifdef FOCAL_HAVE_GL
        if (renderer != nullptr) {
            renderer->setGpuFeatures(on ? featureBuilder.get() : nullptr);
        }
#else
        (void)on;
#endif
    }

    std::string lastBackend() const {
#ifdef FOCAL_HAVE_GL
        if (renderer != nullptr) {
            return renderer->lastBackend();
        }
#endif
        return "cpu";
    }
    std::string description() const {
#ifdef FOCAL_HAVE_GL
        if (context != nullptr) {
            return context->describe();
        }
#endif
        return "";
    }
};

}  // namespace

void RenderService::loop() {
    lowerThreadPriority();
    CpuRenderer renderer;
    WorkerGl workerGl;
    // Cache of derived data (worker thread only); `features` and `bricks` are valid for the
    // cached* inputs only while haveDerived.
    bool haveDerived = false;
    VolumePtr cachedVolume;
    FeatureSettings cachedSettings;
    FeatureRequest cachedRequest;
    int cachedBrickSize = -1;
    bool cachedOnGpu = false;  // `features` is the GPU builder's read-back (no gradient vectors)
    // Measured time per ray of each backend (adaptive quality), kept for one volume and mode.
    RayTimeEstimate cpuTime, glTime;
    const Volume* timedVolume = nullptr;
    std::tuple<ContextMode, FocalMode, bool> timedMode{};
    std::shared_ptr<const FeatureVolumes> features;
    BrickGrid bricks;
    // The last full-quality image and the request it shows exactly (none after a failure).
    std::optional<RenderRequest> lastFull;
    Image lastImage;
    // The context blocks of lastImage's rays: a focal-only recast merges those it does not cut.
    ContextBlockCache contextBlocks;
    // The renderer asks it before each tile: a newer request abandons the frame there.
    const std::function<bool()> abandon = [this] { return superseded(); };

    for (;;) {
        RenderRequest req;
        std::uint64_t serial = 0;
        {
            std::unique_lock<std::mutex> lock(m_mutex);
            m_wake.wait(lock, [&] { return m_stop || m_pending.has_value(); });
            if (m_stop) {
                return;
            }
            req = std::move(*m_pending);
            m_pending.reset();
            serial = m_nextSerial;
            m_newRequest = false;
            m_lastStart.serial = serial;
            m_lastStart.latencyMs = std::chrono::duration<double, std::milli>(
                                        std::chrono::steady_clock::now() - m_pendingSince)
                                        .count();
        }
        try {
            if (!req.volume || req.width <= 0 || req.height <= 0) {
                m_busy = m_newRequest.load();
                continue;
            }
            double featureMs = 0.0;
            const FeatureRequest need = requiredFeatures(req.scene.settings);
            const int brickSize = req.scene.settings.skip.brickSize;
            const bool needAny = need.gradient || need.mask;
            Renderer* gpu = workerGl.forRequest(req.backend);
            if (workerGl.renewed) {
                workerGl.renewed = false;
                haveDerived = false;  // they may hold the lost context's read-back features
            }
            RenderInputs probe;
            probe.volume = req.volume.get();
            probe.camera = &req.camera;
            const bool gpuFeatures =
                gpu != nullptr &&
                workerGl.buildsFeatures(probe, req.scene.settings, req.scene.features, need);
            if (!haveDerived || req.volume != cachedVolume ||
                !(req.scene.features == cachedSettings) ||
                need.gradient != cachedRequest.gradient || need.mask != cachedRequest.mask ||
                brickSize != cachedBrickSize || gpuFeatures != cachedOnGpu) {
                const auto t0 = std::chrono::steady_clock::now();
                // The old parts go first: the cache keeps what a later request may reuse.
                haveDerived = false;
                features.reset();
                bricks = BrickGrid();
                const ProgressCallback progress = [this](double f, const std::string& stage) {
                    std::lock_guard<std::mutex> lock(m_mutex);
                    char line[96];
                    std::snprintf(line, sizeof line, "%s %.0f %%", stage.c_str(), 100.0 * f);
                    m_status = line;
                    return !superseded();
                };
                if (gpuFeatures) {
                    {
                        std::lock_guard<std::mutex> lock(m_mutex);
                        m_status = "features (GPU)";
                    }
                    features = workerGl.buildOnGpu(*req.volume, req.scene.features, need);
                    m_gpuGradientBuilds = workerGl.gradientBuilds();
                } else if (needAny) {
                    features = m_features->get(req.volume, req.scene.features, need, progress);
                }
                bricks = BrickGrid::build(*req.volume, features.get(), brickSize, progress);
                haveDerived = true;
                cachedVolume = req.volume;
                cachedSettings = req.scene.features;
                cachedRequest = need;
                cachedBrickSize = brickSize;
                cachedOnGpu = gpuFeatures;
                featureMs =
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count();
            }
            RenderInputs inputs;
            inputs.volume = req.volume.get();
            inputs.labels = req.labels.get();
            inputs.camera = &req.camera;
            inputs.features = features.get();
            inputs.bricks = &bricks;
            inputs.contextTf = &req.scene.contextTf;
            inputs.focalTf = &req.scene.focalTf;
            inputs.focalShape = &req.scene.focal;
            inputs.cancelled = &abandon;
            workerGl.useGpuFeatures(gpuFeatures);
            const std::string cpuBackend =
                req.backend == RenderBackend::Cpu ? "cpu" : "cpu (" + workerGl.note + ")";
            const ChangeSet change =
                lastFull && gpu == nullptr ? diffRequests(*lastFull, req) : ChangeSet{};
            if (change.kind != ChangeKind::Everything) {
                // Same camera, context and size: only the footprints of the old and new shape
                // can differ (recastFocal equals a full render bit for bit).
                RenderedFrame frame;
                if (change.kind == ChangeKind::FocalOnly) {
                    const FocalShape* oldShape = change.oldShape ? &*change.oldShape : nullptr;
                    // 1/8 when that keeps >= 32 px (a preview is meant to be quick), else 1/4.
                    const int f = req.width / 8 >= 32 && req.height / 8 >= 32
                                      ? 8
                                      : progressiveLevels(req.width, req.height).front();
                    const PixelMask changed =
                        renderer.focalChangeMask(inputs, req.scene.settings, oldShape,
                                                 lastImage.width(), lastImage.height());
                    if (f > 1 && changed.count() > 0) {
                        // A coarse picture first (within a UI frame of any change): the coarsest
                        // level cast only over the changed pixels' bound, shown only in the
                        // changed pixels; the exact recast follows.
                        Image coarse(req.width / f, req.height / f);
                        const PixelRect b = changed.bounds();
                        PixelMask coarseRays(
                            PixelRect{b.x0 / f - 1, b.y0 / f - 1, b.x1 / f + 2, b.y1 / f + 2});
                        for (int y = b.y0 / f - 1; y < b.y1 / f + 2; ++y) {
                            for (int x = b.x0 / f - 1; x < b.x1 / f + 2; ++x) {
                                coarseRays.set(x, y);
                            }
                        }
                        RenderedFrame preview;
                        renderer.render(inputs, req.scene.settings, coarseRays, coarse,
                                        preview.stats);
                        if (superseded()) {
                            throw Cancelled();
                        }
                        const Image shown = focalPreview(lastImage, coarse, changed);
                        setPicture(preview, shown, req.background, f, serial);
                        preview.incremental = true;
                        std::lock_guard<std::mutex> lock(m_mutex);
                        m_done = std::move(preview);
                    }
                    {
                        std::lock_guard<std::mutex> lock(m_mutex);
                        m_status = "rendering focal";
                    }
                    // Into a copy: a recast abandoned between tiles is part old, part new.
                    RenderInputs cached = inputs;
                    cached.contextCache = &contextBlocks;
                    Image recast = lastImage;
                    renderer.recastFocal(cached, req.scene.settings, oldShape, recast, frame.stats);
                    if (superseded()) {
                        throw Cancelled();
                    }
                    lastImage = std::move(recast);
                }
                setPicture(frame, lastImage, req.background, 1, serial);
                frame.featureMs = featureMs;
                frame.incremental = true;
                frame.backend = cpuBackend;
                lastFull = req;
                std::lock_guard<std::mutex> lock(m_mutex);
                m_done = std::move(frame);
                m_status.clear();
                m_busy = m_pending.has_value();
                continue;
            }
            lastFull.reset();
            // The time-per-ray estimates describe one volume and mode (a mode changes the cost of a
            // ray by up to 100 times, docs/BENCHMARKS.md).
            const std::tuple<ContextMode, FocalMode, bool> mode{req.scene.settings.context.mode,
                                                                req.scene.settings.focal.mode,
                                                                req.scene.settings.focal.enabled};
            if (req.volume.get() != timedVolume || mode != timedMode) {
                cpuTime.reset();
                glTime.reset();
                timedVolume = req.volume.get();
                timedMode = mode;
            }
            const bool onGpu = gpu != nullptr && workerGl.drawsOnGpu(inputs, req.scene.settings);
            const double msPerRay = onGpu ? glTime.msPerRay() : cpuTime.msPerRay();
            std::vector<int> levels;
            if (!(req.targetFrameMs > 0.0)) {
                levels = progressiveLevels(req.width, req.height);
            } else if (req.interacting) {
                levels = {interactiveLevel(msPerRay, req.width, req.height, req.targetFrameMs)};
            } else {
                levels = settleLevels(onGpu, msPerRay, req.width, req.height, req.targetFrameMs);
            }
            for (int level : levels) {
                if (superseded()) {
                    break;  // a newer request supersedes this one
                }
                {
                    std::lock_guard<std::mutex> lock(m_mutex);
                    m_status =
                        level == 1 ? "rendering full" : "rendering 1/" + std::to_string(level);
                }
                Image image(req.width / level, req.height / level);
                RenderedFrame frame;
                RenderInputs levelInputs = inputs;
                bool drewOnGl = false;
                if (gpu != nullptr) {
                    // Whole GL frames: the CPU's block cache and recast are not kept for them.
                    gpu->render(levelInputs, req.scene.settings, PixelRegion::whole(), image,
                                frame.stats);
                    frame.backend = workerGl.lastBackend();
                    drewOnGl = frame.backend == "gl";
                    if (!drewOnGl && gpuFeatures && !superseded()) {
                        // GlRenderer's CPU fall-back drew without gradient vectors (the GPU kept
                        // them): draw again with the CPU's own features.
                        const FeatureVolumesPtr cpuFeatures =
                            m_features->get(req.volume, req.scene.features, need);
                        levelInputs.features = cpuFeatures.get();
                        renderer.render(levelInputs, req.scene.settings, image, frame.stats);
                    }
                } else {
                    levelInputs.contextCache = level == 1 ? &contextBlocks : nullptr;
                    renderer.render(levelInputs, req.scene.settings, image, frame.stats);
                    frame.backend = cpuBackend;
                }
                if (superseded()) {
                    // Abandoned between tiles: the image and the blocks it began are partial.
                    if (level == 1) {
                        contextBlocks.clear();
                    }
                    break;
                }
                (drewOnGl ? glTime : cpuTime)
                    .add(frame.stats.frameMs, raysAtLevel(req.width, req.height, level));
                setPicture(frame, image, req.background, level, serial);
                frame.featureMs = featureMs;
                featureMs = 0.0;
                frame.interacting = req.interacting && req.targetFrameMs > 0.0;
                frame.gpuFeatures = drewOnGl && gpuFeatures;
                if (drewOnGl) {
                    frame.glRenderer = workerGl.description();
                }
                if (level == 1 && gpu == nullptr) {
                    lastImage = std::move(image);
                    lastFull = req;
                }
                std::lock_guard<std::mutex> lock(m_mutex);
                m_done = std::move(frame);
            }
        } catch (const Cancelled&) {
            // Superseded: what this request began is dropped (its memory with it); the kept
            // image and lastFull still describe each other.
        } catch (const std::exception& e) {
            lastFull.reset();
            std::lock_guard<std::mutex> lock(m_mutex);
            m_error = e.what();
        }
        std::lock_guard<std::mutex> lock(m_mutex);
        m_status.clear();
        m_busy = m_pending.has_value();
    }
}

}  // namespace focal::app
