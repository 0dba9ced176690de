// Image storage and the 8-bit display conversion (METHOD §4 images are premultiplied linear RGBA).
// toRgba8: c + (1 - alpha) * background per channel, clamped, floor(255 x + 0.5); no gamma curve,
// so 8-bit values equal the linear values the metrics see (as VTK's mapper writes them).
#include "renderer/core/image.h"

#include <stdexcept>

namespace focal {

Image::Image(int width, int height, bool withDepth) : m_width(width), m_height(height) {
    if (width < 0 || height < 0) {
        throw std::invalid_argument("Image: negative size");
    }
    m_pixels.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), vec4(0.0f));
    if (withDepth) {
        enableDepth();
    }
}

void Image::enableDepth() {
    if (m_depth.size() != m_pixels.size()) {
        m_depth.assign(m_pixels.size(), kInfinity);
    }
}

void Image::clear(const vec4& value) {
    std::fill(m_pixels.begin(), m_pixels.end(), value);
    std::fill(m_depth.begin(), m_depth.end(), kInfinity);
}

std::vector<std::uint8_t> Image::toRgba8(const vec3& background, float exposure) const {
    std::vector<std::uint8_t> out(m_pixels.size() * 4);
    for (std::size_t i = 0; i < m_pixels.size(); ++i) {
        const vec4& p = m_pixels[i];
        const float a = std::isfinite(p.w) ? std::clamp(p.w, 0.0f, 1.0f) : 0.0f;
        for (int c = 0; c < 3; ++c) {
            const float v = std::isfinite(p[c]) ? exposure * p[c] : 0.0f;
            out[4 * i + static_cast<std::size_t>(c)] = toByte(v + (1.0f - a) * background[c]);
        }
        out[4 * i + 3] = 255;
    }
    return out;
}

}  // namespace focal
