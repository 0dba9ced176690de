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
#include "renderer/gl/gl_skip.h"
#include "renderer/renderer.h"

namespace focal::gl {

// How the GL backend stores what it samples (docs/GL.md "Texture formats", with the error each
// adds against the CPU and the memory each takes). The defaults are exact: the CPU's own int16
// voxels and int16 gradient as integer textures, trilinear in the shader from texelFetch.
enum class GlVolumeFormat : std::uint8_t {
    Int16,    // R16I, exact (float volumes: R32F)
    Snorm16,  // R16_SNORM read as c / 32767 and scaled back (float volumes: R32F)
    Float32,  // R32F, the int16 values converted exactly: twice the memory
};
enum class GlGradientFormat : std::uint8_t {
    Int16,    // RGB16I, the CPU's quantised gradient bit for bit
    Snorm16,  // RGBA16_SNORM of the same int16 values, read as c / 32767 and scaled back
};
struct GlRendererOptions {
    GlVolumeFormat volume = GlVolumeFormat::Int16;
    GlGradientFormat gradient = GlGradientFormat::Int16;
    // The volume's trilinear interpolation by the texture unit (GL_LINEAR) instead of 8
    // texelFetch and the CPU's lerps: needs a filterable volume texture, so Int16 becomes
    // Snorm16. Most GPUs carry 8-bit sub-texel weights; llvmpipe filters in float.
    bool hardwareFilter = false;
};
// "int16" | "snorm16" | "float32"; "int16" | "snorm16". Throw std::invalid_argument naming the
// accepted words.
GlVolumeFormat parseGlVolumeFormat(const std::string& word);
GlGradientFormat parseGlGradientFormat(const std::string& word);
const char* toString(GlVolumeFormat f);
const char* toString(GlGradientFormat f);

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
    void setOptions(const GlRendererOptions& options) { m_options = options; }
    const GlRendererOptions& options() const { return m_options; }
    // The most GPU memory the textures of one volume may take; nullopt (the default): what the
    // driver reports free (GL_NVX_gpu_memory_info / GL_ATI_meminfo), unlimited where it reports
    // nothing. A volume over it is drawn by the CPU fall-back, and said so with both numbers.
    void setMemoryBudgetBytes(std::optional<std::uint64_t> bytes) { m_memoryBudget = bytes; }
    // The GPU memory the textures of a frame with these inputs take (volume, mask, gradient,
    // labels), in bytes, as the driver is likely to store them (RGB16I padded to 8 bytes).
    static std::uint64_t textureBytes(const RenderInputs& inputs);
    // After a GPU reset (GlContext::lost) every frame is drawn by the fall-back: the context and
    // this renderer must be made anew (RenderService does so on its next request).
    bool contextLost() const { return m_lost.has_value(); }
    // What drew the last frame: "gl" or "cpu (fall-back: <reason>)".
    const std::string& lastBackend() const { return m_lastBackend; }
    const GlContext& context() const { return m_context; }
    // The skip tables of the last GPU frame (tests: they are rebuilt only when they change).
    const GlSkipTables& skipTables() const { return *m_skip; }

private:
    struct Textures;
    void upload(const RenderInputs& inputs);
    void drawOnGpu(const RenderInputs& inputs, const RenderSettings& settings,
                   const PixelRegion& region, Image& image, FrameStats& stats);

    GlContext& m_context;
    const GlFeatureBuilder* m_gpuFeatures = nullptr;
    unsigned m_program = 0;
    std::unique_ptr<Textures> m_tex;
    std::unique_ptr<GlSkipTables> m_skip;
    CpuRenderer m_fallback;
    std::string m_lastBackend;
    GlRendererOptions m_options;
    std::optional<std::uint64_t> m_memoryBudget;
    std::uint64_t m_residentBytes = 0;  // textureBytes of the volume whose textures we hold
    std::optional<std::string> m_lost;
};

}  // namespace focal::gl
