// GlTexture: RAII OpenGL 2D texture holding an RGBA8 image for ImGui::Image (the 3D viewport and
// slice views). Needs a current GL context for its whole life; not copyable.
// Filtering: nearest for slices (voxels stay voxels), linear for the 3D view (set per texture).
#pragma once

#include <imgui.h>

#include <cstdint>

#include "app/gui/gl.h"

namespace focal::app {

class GlTexture {
public:
    explicit GlTexture(bool linearFilter = false) : m_linear(linearFilter) {}
    GlTexture(const GlTexture&) = delete;
    GlTexture& operator=(const GlTexture&) = delete;
    ~GlTexture();

    // Uploads width x height RGBA8 pixels, row 0 at the top (ImGui's uv (0,0)).
    void upload(int width, int height, const std::uint8_t* rgba);
    bool valid() const { return m_id != 0; }
    int width() const { return m_width; }
    int height() const { return m_height; }
    ImTextureID imguiId() const;

private:
    GLuint m_id = 0;
    int m_width = 0;
    int m_height = 0;
    bool m_linear = false;
};

}  // namespace focal::app
