// Image: width x height premultiplied linear RGBA float pixels (+ optional depth), row 0 at the
// top; and its 8-bit display conversion (METHOD §4: the images every metric is computed on).
// Choices: toRgba8 composites over the background and quantises with round-to-nearest, no gamma.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "renderer/core/math.h"

namespace focal {

class Image {
public:
    Image() = default;
    // Pixels cleared to transparent black; depth (if any) to +inf. Throws std::invalid_argument
    // for negative sizes.
    Image(int width, int height, bool withDepth = false);

    int width() const { return m_width; }
    int height() const { return m_height; }
    std::size_t pixelCount() const { return m_pixels.size(); }
    bool empty() const { return m_pixels.empty(); }

    std::size_t index(int x, int y) const {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(m_width) +
               static_cast<std::size_t>(x);
    }
    // Premultiplied (r, g, b, alpha): 0 <= r, g, b <= alpha <= 1 for a rendered image.
    vec4& at(int x, int y) { return m_pixels[index(x, y)]; }
    const vec4& at(int x, int y) const { return m_pixels[index(x, y)]; }
    std::vector<vec4>& pixels() { return m_pixels; }
    const std::vector<vec4>& pixels() const { return m_pixels; }

    // Depth in mm along the pixel's ray (ray parameter t), +inf where nothing was hit.
    bool hasDepth() const { return !m_depth.empty(); }
    void enableDepth();  // allocates depth (+inf) if absent
    float& depthAt(int x, int y) { return m_depth[index(x, y)]; }
    float depthAt(int x, int y) const { return m_depth[index(x, y)]; }
    std::vector<float>& depth() { return m_depth; }
    const std::vector<float>& depth() const { return m_depth; }

    void clear(const vec4& value = vec4(0.0f));

    // 8-bit RGBA, row 0 first (top), 4 bytes per pixel: rgb = clamp(exposure * c + (1 - alpha) *
    // background, 0, 1) quantised as floor(255 x + 0.5); alpha byte 255 (opaque: the background
    // is composited in). Non-finite channels become 0.
    std::vector<std::uint8_t> toRgba8(const vec3& background = vec3(0.0f),
                                      float exposure = 1.0f) const;

private:
    int m_width = 0;
    int m_height = 0;
    std::vector<vec4> m_pixels;
    std::vector<float> m_depth;
};

// Quantise one linear [0, 1] value to 8 bits as toRgba8 does.
inline std::uint8_t toByte(float v) {
    if (!(v > 0.0f)) {
        return 0;
    }
    if (v >= 1.0f) {
        return 255;
    }
    return static_cast<std::uint8_t>(std::floor(v * 255.0f + 0.5f));
}

}  // namespace focal
