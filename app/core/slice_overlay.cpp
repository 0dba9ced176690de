// Focal outline in a slice (docs/GUI.md). Containment is evaluated once per pixel centre on the
// slice plane, then the outline is the inside pixels with an outside 4-neighbour.
// METHOD §6: FocalShape::contains (closed shape).
#include "app/core/slice_overlay.h"

#include <cstddef>

namespace focal::app {

std::vector<std::uint8_t> focalOutlineMask(const Volume& volume, const SliceAxes& axes, int slice,
                                           const FocalShape& shape) {
    const std::size_t w = std::size_t(axes.dimU);
    const std::size_t h = std::size_t(axes.dimV);
    std::vector<std::uint8_t> inside(w * h, 0);
    std::vector<std::uint8_t> outline(w * h, 0);
    if (shape.isEmpty()) {
        return outline;
    }
    for (std::size_t q = 0; q < h; ++q) {
        for (std::size_t p = 0; p < w; ++p) {
            const dvec3 world = volume.worldFromIndex(
                indexFromImage(axes, double(p) + 0.5, double(q) + 0.5, double(slice)));
            inside[q * w + p] = shape.contains(world) ? 1 : 0;
        }
    }
    for (std::size_t q = 0; q < h; ++q) {
        for (std::size_t p = 0; p < w; ++p) {
            if (inside[q * w + p] == 0) {
                continue;
            }
            const bool edge = (p > 0 && inside[q * w + p - 1] == 0) ||
                              (p + 1 < w && inside[q * w + p + 1] == 0) ||
                              (q > 0 && inside[(q - 1) * w + p] == 0) ||
                              (q + 1 < h && inside[(q + 1) * w + p] == 0);
            outline[q * w + p] = edge ? 1 : 0;
        }
    }
    return outline;
}

void paintMask(const std::vector<std::uint8_t>& mask, std::vector<std::uint8_t>& rgba,
               std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    for (std::size_t i = 0; i < mask.size() && 4 * i + 3 < rgba.size(); ++i) {
        if (mask[i] != 0) {
            rgba[4 * i] = r;
            rgba[4 * i + 1] = g;
            rgba[4 * i + 2] = b;
        }
    }
}

}  // namespace focal::app
