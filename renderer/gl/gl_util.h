// Small GL helpers shared by the GL backend's files: error checks that throw GlError, program
// compilation with the driver's log, 3D textures for texelFetch (docs/GL.md).
// Choices: nearest filtering and one mip level everywhere (the shaders read by texelFetch).
#pragma once

#include <epoxy/gl.h>

#include <string>

namespace focal::gl {

// Throws GlError("what: GL_...") when glGetError() reports one.
void checkGl(const char* what);
// A compute program from `body` (prefixed with #version 430 core); throws GlError naming `name`
// with the compile or link log.
GLuint compileProgram(const std::string& body, const char* name);
// A 3D texture of nx x ny x nz texels read with texelFetch; throws GlError on failure (e.g.
// GL_OUT_OF_MEMORY), naming `what`.
GLuint texture3d(GLenum internal, int nx, int ny, int nz, GLenum format, GLenum type,
                 const void* data, int alignment, const char* what);
void deleteTexture(GLuint& t);

}  // namespace focal::gl
