// GlRenderer: the OpenGL backend of the Renderer interface (METHOD §1, §3-§6, §8 "Backends"): one
// compute-shader invocation a pixel on the same lattice, jitter hash, step correction and segment
// rules as CpuRenderer; what it does not implement yet is drawn by its CPU fall-back, and said so.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "renderer/cpu/cpu_renderer.h"
#include "renderer/gl/gl_context.h"
#include "renderer/gl/gl_features.h"
#include "renderer/renderer.h"

namespace focal::gl {

class GlRenderer final : public Renderer {
public:
    // Compiles the ray caster on `context` (current on the calling thread); throws GlError with
    // the driver's log when it does not compile or link.
    explicit GlRenderer(GlContext& context);
    ~GlRenderer() override;
    GlRenderer(const GlRenderer&) = delete;
    GlRenderer& operator=(const GlRenderer&) = delete;

    void render(const RenderInputs& inputs, const RenderSettings& settings,
                const PixelRegion& region, Image& image, FrameStats& stats) override;

    // Why these settings and inputs are not drawn on the GPU (the CPU fall-back draws them), or
    // nullopt when they are: modes and views not yet in the shader, a volume over the texture
    // limits. Never throws.
    std::optional<std::string> unsupported(const RenderInputs& inputs,
                                           const RenderSettings& settings) const;
    // Features built on the GPU (not owned; null: upload RenderInputs::features). When set and
    // built from the frame's volume, its mask and gradient are what the frame reads, whatever
    // RenderInputs::features holds.
    void setGpuFeatures(const GlFeatureBuilder* features) { m_gpuFeatures = features; }
    // What drew the last frame: "gl" or "cpu (fall-back: <reason>)".
    const std::string& lastBackend() const { return m_lastBackend; }
    const GlContext& context() const { return m_context; }

private:
    struct Textures;
    void upload(const RenderInputs& inputs);
    void drawOnGpu(const RenderInputs& inputs, const RenderSettings& settings,
                   const PixelRegion& region, Image& image, FrameStats& stats);

    GlContext& m_context;
    const GlFeatureBuilder* m_gpuFeatures = nullptr;
    unsigned m_program = 0;
    std::unique_ptr<Textures> m_tex;
    CpuRenderer m_fallback;
    std::string m_lastBackend;
};

}  // namespace focal::gl
