// Small GL helpers shared by the GL backend's files: error checks that throw GlError, program
// compilation with the driver's log, integer and float 3D textures (docs/GL.md).
// Choices: nearest filtering and one mip level everywhere (the shaders read by texelFetch).
#include "renderer/gl/gl_util.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <string>

#include "renderer/gl/gl_context.h"

namespace focal::gl {

void checkGl(const char* what) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) {
        return;
    }
    const std::string name = e == GL_OUT_OF_MEMORY       ? "GL_OUT_OF_MEMORY"
                             : e == GL_INVALID_VALUE     ? "GL_INVALID_VALUE"
                             : e == GL_INVALID_OPERATION ? "GL_INVALID_OPERATION"
                                                         : "GL error " + std::to_string(e);
    throw GlError(std::string(what) + ": " + name);
}

GLuint compileProgram(const std::string& body, const char* name) {
    const std::string source = std::string("#version 430 core\n") + body;
    const char* src = source.c_str();
    const GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
    glShaderSource(shader, 1, &src, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    auto log = [](GLuint obj, bool program) {
        GLint n = 0;
        program ? glGetProgramiv(obj, GL_INFO_LOG_LENGTH, &n)
                : glGetShaderiv(obj, GL_INFO_LOG_LENGTH, &n);
        std::string s(static_cast<std::size_t>(std::max(n, 1)), '\0');
        program ? glGetProgramInfoLog(obj, n, nullptr, s.data())
                : glGetShaderInfoLog(obj, n, nullptr, s.data());
        return s;
    };
    if (ok != GL_TRUE) {
        const std::string msg = log(shader, false);
        glDeleteShader(shader);
        throw GlError(std::string(name) + " does not compile: " + msg);
    }
    const GLuint program = glCreateProgram();
    glAttachShader(program, shader);
    glLinkProgram(program);
    glDeleteShader(shader);
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
        const std::string msg = log(program, true);
        glDeleteProgram(program);
        throw GlError(std::string(name) + " does not link: " + msg);
    }
    return program;
}

GLuint texture3d(GLenum internal, int nx, int ny, int nz, GLenum format, GLenum type,
                 const void* data, int alignment, const char* what) {
    GLuint t = 0;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_3D, t);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAX_LEVEL, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, alignment);
    glTexImage3D(GL_TEXTURE_3D, 0, static_cast<GLint>(internal), nx, ny, nz, 0, format, type, data);
    try {
        checkGl(what);
    } catch (...) {
        glDeleteTextures(1, &t);
        throw;
    }
    return t;
}

void deleteTexture(GLuint& t) {
    if (t != 0) {
        glDeleteTextures(1, &t);
        t = 0;
    }
}

}  // namespace focal::gl
