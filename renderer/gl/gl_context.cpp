// EGL headless context creation and GL capability checks (docs/GL.md). Choices: GL 4.3 core at
// least (compute shaders, SSBOs); EGL_NO_CONFIG_KHR with no surface (we render into textures).
#include "renderer/gl/gl_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

namespace focal::gl {
namespace {

bool hasExtension(const char* list, std::string_view name) {
    if (list == nullptr) {
        return false;
    }
    std::string_view s(list);
    std::size_t pos = 0;
    while ((pos = s.find(name, pos)) != std::string_view::npos) {
        const bool startOk = pos == 0 || s[pos - 1] == ' ';
        const std::size_t end = pos + name.size();
        if (startOk && (end == s.size() || s[end] == ' ')) {
            return true;
        }
        pos = end;
    }
    return false;
}

std::string eglErrorName(EGLint e) {
    switch (e) {
        case EGL_NOT_INITIALIZED:
            return "EGL_NOT_INITIALIZED";
        case EGL_BAD_ACCESS:
            return "EGL_BAD_ACCESS";
        case EGL_BAD_ALLOC:
            return "EGL_BAD_ALLOC";
        case EGL_BAD_ATTRIBUTE:
            return "EGL_BAD_ATTRIBUTE";
        case EGL_BAD_CONFIG:
            return "EGL_BAD_CONFIG";
        case EGL_BAD_CONTEXT:
            return "EGL_BAD_CONTEXT";
        case EGL_BAD_DISPLAY:
            return "EGL_BAD_DISPLAY";
        case EGL_BAD_MATCH:
            return "EGL_BAD_MATCH";
        default:
            return "EGL error " + std::to_string(e);
    }
}

// The displays to try, best first: hardware EGL devices, then software ones, then surfaceless.
std::vector<EGLDisplay> candidateDisplays() {
    std::vector<EGLDisplay> out;
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!hasExtension(client, "EGL_EXT_platform_base")) {
        return out;
    }
    if (hasExtension(client, "EGL_EXT_device_enumeration") &&
        hasExtension(client, "EGL_EXT_platform_device")) {
        EGLDeviceEXT devices[16];
        EGLint count = 0;
        if (eglQueryDevicesEXT(16, devices, &count) == EGL_TRUE) {
            std::vector<EGLDisplay> software;
            for (EGLint i = 0; i < count; ++i) {
                const char* ext = eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS);
                EGLDisplay d =
                    eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
                if (d == EGL_NO_DISPLAY) {
                    continue;
                }
                (hasExtension(ext, "EGL_MESA_device_software") ? software : out).push_back(d);
            }
            out.insert(out.end(), software.begin(), software.end());
        }
    }
    if (hasExtension(client, "EGL_MESA_platform_surfaceless")) {
        EGLDisplay d =
            eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        if (d != EGL_NO_DISPLAY) {
            out.push_back(d);
        }
    }
    return out;
}

}  // namespace

std::unique_ptr<GlContext> GlContext::createHeadless() {
    if (const char* fail = std::getenv("FOCAL_GL_FAIL");
        fail != nullptr && std::strcmp(fail, "context") == 0) {
        throw GlError("GL context creation disabled by FOCAL_GL_FAIL=context");
    }
    std::string tried;
    for (EGLDisplay display : candidateDisplays()) {
        EGLint major = 0, minor = 0;
        if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
            tried += " eglInitialize: " + eglErrorName(eglGetError()) + ";";
            continue;
        }
        const char* ext = eglQueryString(display, EGL_EXTENSIONS);
        if (!hasExtension(ext, "EGL_KHR_surfaceless_context") ||
            !hasExtension(ext, "EGL_KHR_no_config_context") ||
            eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
            tried +=
                " a display without EGL_KHR_surfaceless_context / no_config_context / "
                "desktop GL;";
            eglTerminate(display);
            continue;
        }
        // With reset notification where the display offers it, so that a GPU reset is seen.
        const bool robust = hasExtension(ext, "EGL_EXT_create_context_robustness");
        const EGLint robustAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                        4,
                                        EGL_CONTEXT_MINOR_VERSION,
                                        3,
                                        EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                        EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                        EGL_CONTEXT_OPENGL_RESET_NOTIFICATION_STRATEGY_EXT,
                                        EGL_LOSE_CONTEXT_ON_RESET_EXT,
                                        EGL_NONE};
        const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                  4,
                                  EGL_CONTEXT_MINOR_VERSION,
                                  3,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                  EGL_NONE};
        EGLContext context = EGL_NO_CONTEXT;
        bool resetNotification = false;
        if (robust) {
            context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, robustAttribs);
            resetNotification = context != EGL_NO_CONTEXT;
        }
        if (context == EGL_NO_CONTEXT) {
            context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
        }
        if (context == EGL_NO_CONTEXT) {
            tried += " eglCreateContext(4.3 core): " + eglErrorName(eglGetError()) + ";";
            eglTerminate(display);
            continue;
        }
        if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
            tried += " eglMakeCurrent: " + eglErrorName(eglGetError()) + ";";
            eglDestroyContext(display, context);
            eglTerminate(display);
            continue;
        }
        std::unique_ptr<GlContext> c(new GlContext());
        c->m_display = display;
        c->m_context = context;
        c->m_owned = true;
        c->readInfo();
        c->m_info.resetNotification =
            resetNotification &&
            (epoxy_gl_version() >= 45 || epoxy_has_gl_extension("GL_KHR_robustness") ||
             epoxy_has_gl_extension("GL_ARB_robustness"));
        return c;
    }
    throw GlError(
        "no headless OpenGL 4.3 core context through EGL (device or surfaceless "
        "platform)" +
        (tried.empty() ? std::string(": no EGL display with EGL_EXT_platform_base") : ":" + tried));
}

std::unique_ptr<GlContext> GlContext::adoptCurrent() {
    std::unique_ptr<GlContext> c(new GlContext());
    c->readInfo();
    return c;
}

GlContext::~GlContext() {
    if (m_owned) {
        auto* display = static_cast<EGLDisplay>(m_display);
        eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(display, static_cast<EGLContext>(m_context));
        eglTerminate(display);
    }
}

void GlContext::makeCurrent() const {
    if (m_owned) {
        eglMakeCurrent(static_cast<EGLDisplay>(m_display), EGL_NO_SURFACE, EGL_NO_SURFACE,
                       static_cast<EGLContext>(m_context));
    }
}

void GlContext::readInfo() {
    auto str = [](GLenum name) {
        const auto* s = reinterpret_cast<const char*>(glGetString(name));
        return std::string(s != nullptr ? s : "");
    };
    m_info.vendor = str(GL_VENDOR);
    m_info.renderer = str(GL_RENDERER);
    m_info.version = str(GL_VERSION);
    const int v = epoxy_gl_version();
    m_info.major = v / 10;
    m_info.minor = v % 10;
    for (const char* sw : {"llvmpipe", "softpipe", "SwiftShader", "Software"}) {
        if (m_info.renderer.find(sw) != std::string::npos) {
            m_info.software = true;
        }
    }
    GLint size = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &size);
    m_info.max3dTextureSize = size;
    if (v < 43) {
        throw GlError("OpenGL " + m_info.version + " (" + m_info.renderer +
                      "): the GL backend needs 4.3 core (compute shaders)");
    }
}

std::optional<std::string> GlContext::lost() const {
    if (const char* fail = std::getenv("FOCAL_GL_FAIL");
        fail != nullptr && std::strcmp(fail, "lost") == 0) {
        return std::string("the GL context was lost (simulated by FOCAL_GL_FAIL=lost)");
    }
    if (!m_info.resetNotification) {
        return std::nullopt;
    }
    makeCurrent();
    const GLenum status = glGetGraphicsResetStatus();
    switch (status) {
        case GL_NO_ERROR:
            return std::nullopt;
        case GL_GUILTY_CONTEXT_RESET:
            return std::string("the GL context was lost: the GPU was reset by our commands");
        case GL_INNOCENT_CONTEXT_RESET:
            return std::string("the GL context was lost: the GPU was reset by another program");
        default:
            return std::string("the GL context was lost: GPU reset of unknown cause");
    }
}

std::optional<std::uint64_t> GlContext::freeMemoryBytes() const {
    makeCurrent();
    if (epoxy_has_gl_extension("GL_NVX_gpu_memory_info")) {
        GLint kib = 0;
        glGetIntegerv(GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX, &kib);
        return static_cast<std::uint64_t>(kib) * 1024u;
    }
    if (epoxy_has_gl_extension("GL_ATI_meminfo")) {
        GLint kib[4] = {0, 0, 0, 0};  // free, largest block, free auxiliary, largest auxiliary
        glGetIntegerv(GL_TEXTURE_FREE_MEMORY_ATI, kib);
        return static_cast<std::uint64_t>(kib[0]) * 1024u;
    }
    return std::nullopt;
}

std::string GlContext::describe() const {
    return m_info.renderer + ", " + m_info.vendor + ", " + m_info.version;
}

}  // namespace focal::gl
