// GlContext: an OpenGL 4.3+ core context for the GL backend: headless through EGL (the device
// platform, hardware devices first, then Mesa's surfaceless platform; no X server), or the caller's
// current context (the workbench's GLFW window). Every failure is a GlError naming what is missing.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace focal::gl {

// A GL set-up problem: no EGL, no GL 4.3, a missing extension, a shader that does not compile, a
// texture over the limits. The message names it; callers fall back to the CPU renderer.
class GlError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct GlInfo {
    std::string vendor;
    std::string renderer;
    std::string version;
    int major = 0;
    int minor = 0;
    bool software = false;  // llvmpipe, softpipe, SwiftShader or another CPU rasteriser
    int max3dTextureSize = 0;
    // The context was made with reset notification (EGL_EXT_create_context_robustness), so a
    // GPU reset is reported by glGetGraphicsResetStatus instead of undefined behaviour.
    bool resetNotification = false;
};

class GlContext {
public:
    // A headless context. FOCAL_GL_FAIL=context in the environment makes it fail (tests of the
    // fall-back path).
    static std::unique_ptr<GlContext> createHeadless();
    // Wraps the context current on this thread (owned by someone else, e.g. GLFW).
    static std::unique_ptr<GlContext> adoptCurrent();
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    void makeCurrent() const;
    const GlInfo& info() const { return m_info; }
    // "llvmpipe (LLVM 15.0.6, 256 bits), Mesa 22.3.6, 4.5 core": for logs and stats.
    std::string describe() const;
    // Why the context is unusable after a GPU reset ("the GL context was lost: ..."), or nullopt.
    // FOCAL_GL_FAIL=lost reports a loss (tests of the fall-back path).
    std::optional<std::string> lost() const;
    // Free video memory as the driver reports it (GL_NVX_gpu_memory_info, GL_ATI_meminfo), or
    // nullopt where it reports none (Mesa's llvmpipe).
    std::optional<std::uint64_t> freeMemoryBytes() const;

private:
    GlContext() = default;
    void readInfo();

    void* m_display = nullptr;  // EGLDisplay when headless
    void* m_context = nullptr;  // EGLContext when headless
    bool m_owned = false;
    GlInfo m_info;
};

}  // namespace focal::gl
