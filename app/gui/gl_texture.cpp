// GlTexture implementation. Storage is reallocated only when the size changes, otherwise updated
// with glTexSubImage2D; unpack alignment 1 so odd widths upload correctly.
// METHOD: none.
#include "app/gui/gl_texture.h"

#include <cstdint>

namespace focal::app {

GlTexture::~GlTexture() {
    if (m_id != 0) {
        glDeleteTextures(1, &m_id);
    }
}

void GlTexture::upload(int width, int height, const std::uint8_t* rgba) {
    if (m_id == 0) {
        glGenTextures(1, &m_id);
        glBindTexture(GL_TEXTURE_2D, m_id);
        const GLint filter = m_linear ? GL_LINEAR : GL_NEAREST;
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    glBindTexture(GL_TEXTURE_2D, m_id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (width != m_width || height != m_height) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
        m_width = width;
        m_height = height;
    } else {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    }
}

ImTextureID GlTexture::imguiId() const {
    return reinterpret_cast<ImTextureID>(static_cast<std::uintptr_t>(m_id));
}

}  // namespace focal::app
