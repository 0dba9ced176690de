// The focal footprint (pixels whose centre ray meets the shape, by the renderer's own exact test)
// and the outline rim drawn on it (METHOD §6, §7). Choices: outline = footprint pixels with a clear
// pixel within max(1, width) px (Euclidean; 4-neighbours at 1), pixels past the image edge tested.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/core/camera.h"
#include "renderer/focal/focal_shape.h"

namespace focal {

// One bit per pixel over a rectangle of pixel coordinates (which may extend past the image edges,
// where the outline needs the footprint). Pixels outside the domain read as clear.
class PixelMask {
public:
    PixelMask() = default;
    explicit PixelMask(const PixelRect& domain);  // all clear

    const PixelRect& domain() const { return m_domain; }
    bool test(int x, int y) const { return m_domain.contains(x, y) && m_bits[index(x, y)] != 0; }
    void set(int x, int y, bool on = true) {
        if (m_domain.contains(x, y)) {
            m_bits[index(x, y)] = on ? 1 : 0;
        }
    }
    std::uint64_t count() const;
    // Set pixels inside [0, width) x [0, height).
    std::uint64_t countInImage(int width, int height) const;
    // The tight bound of the set pixels (empty when none).
    PixelRect bounds() const;
    // Set pixels with a clear 4-neighbour (inside the domain or not): the mask's perimeter.
    std::uint64_t perimeter() const;
    // The union; its domain is the bound of both domains.
    static PixelMask unite(const PixelMask& a, const PixelMask& b);

private:
    std::size_t index(int x, int y) const {
        return static_cast<std::size_t>(y - m_domain.y0) *
                   static_cast<std::size_t>(m_domain.width()) +
               static_cast<std::size_t>(x - m_domain.x0);
    }
    PixelRect m_domain;
    std::vector<std::uint8_t> m_bits;
};

// Pixels (x, y) with shape.intersect(cameraFrame(camera, width, height).rayD(x, y)) non-empty:
// exactly the rays on which the renderer finds a focal interval (for rays that meet the volume
// box). Evaluated over the shape's screen bound grown by marginPx on each side (so that the
// pixels just past an image edge the shape reaches are known too); everything else is clear.
// Null, empty or off-screen shapes give an empty mask. Parallel over rows; deterministic.
PixelMask focalFootprint(const FocalShape* shape, const Camera& camera, int width, int height,
                         int marginPx = 0);

// The outline's reach in pixels for a width: 0 when the outline is off (width <= 0 or NaN),
// otherwise ceil(max(1, width)).
int outlineRadiusPx(float widthPx);
// The outline's opacity: min(1, width) (a sub-pixel width draws a one-pixel rim, fainter).
float outlineOpacity(float widthPx);

// The outline rim (an inner rim, so it never leaves the footprint): footprint pixels inside
// [0, width) x [0, height) that have a pixel (dx, dy) != 0 with dx^2 + dy^2 <= max(1, w)^2 not in
// the footprint. `footprint` must cover the shape's bound grown by outlineRadiusPx(w). Empty when
// the outline is off.
PixelMask outlineRim(const PixelMask& footprint, int width, int height, float widthPx);

}  // namespace focal
