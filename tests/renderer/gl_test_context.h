// The headless GL context the gl-label tests share (docs/GL.md): made once per test binary, null
// with the reason printed when this machine has no OpenGL 4.3 through EGL (the tests then skip).
// METHOD §8 "Backends".
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "renderer/gl/gl_context.h"

namespace focal::test {

inline gl::GlContext* sharedGlContext() {
    static std::unique_ptr<gl::GlContext> context = [] {
        try {
            return gl::GlContext::createHeadless();
        } catch (const gl::GlError& e) {
            std::fprintf(stderr, "gl tests: no GL context: %s\n", e.what());
            return std::unique_ptr<gl::GlContext>();
        }
    }();
    return context.get();
}

}  // namespace focal::test

// Declares `ctx` (the shared context) or skips the test, saying why.
#define FOCAL_REQUIRE_GL()                                                        \
    ::focal::gl::GlContext* ctx = ::focal::test::sharedGlContext();               \
    if (ctx == nullptr) {                                                         \
        GTEST_SKIP() << "no headless OpenGL 4.3 context (EGL): GL tests skipped"; \
    }
