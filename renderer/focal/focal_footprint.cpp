// Focal footprint and outline rim (METHOD §6, §7): the renderer's own ray and intersect, so
// membership and outline state depend on that per-pixel test alone (bit-exact recasts).
// Rim: per row the distance to the nearest clear pixel, then a disc test over 2R + 1 rows.
#include "renderer/focal/focal_footprint.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace focal {

PixelMask::PixelMask(const PixelRect& domain)
    : m_domain(domain.empty() ? PixelRect{} : domain),
      m_bits(
          static_cast<std::size_t>(m_domain.width()) * static_cast<std::size_t>(m_domain.height()),
          0) {}

std::uint64_t PixelMask::count() const {
    std::uint64_t n = 0;
    for (std::uint8_t b : m_bits) {
        n += b;
    }
    return n;
}

std::uint64_t PixelMask::countInImage(int width, int height) const {
    std::uint64_t n = 0;
    const int y0 = std::max(m_domain.y0, 0);
    const int y1 = std::min(m_domain.y1, height);
    const int x0 = std::max(m_domain.x0, 0);
    const int x1 = std::min(m_domain.x1, width);
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            n += m_bits[index(x, y)];
        }
    }
    return n;
}

PixelRect PixelMask::bounds() const {
    PixelRect b{m_domain.x1, m_domain.y1, m_domain.x0, m_domain.y0};
    for (int y = m_domain.y0; y < m_domain.y1; ++y) {
        for (int x = m_domain.x0; x < m_domain.x1; ++x) {
            if (m_bits[index(x, y)] != 0) {
                b.x0 = std::min(b.x0, x);
                b.x1 = std::max(b.x1, x + 1);
                b.y0 = std::min(b.y0, y);
                b.y1 = std::max(b.y1, y + 1);
            }
        }
    }
    return b.empty() ? PixelRect{} : b;
}

std::uint64_t PixelMask::perimeter() const {
    std::uint64_t n = 0;
    for (int y = m_domain.y0; y < m_domain.y1; ++y) {
        for (int x = m_domain.x0; x < m_domain.x1; ++x) {
            if (m_bits[index(x, y)] != 0 &&
                (!test(x - 1, y) || !test(x + 1, y) || !test(x, y - 1) || !test(x, y + 1))) {
                ++n;
            }
        }
    }
    return n;
}

PixelMask PixelMask::unite(const PixelMask& a, const PixelMask& b) {
    if (a.m_domain.empty()) {
        return b;
    }
    if (b.m_domain.empty()) {
        return a;
    }
    const PixelRect d{
        std::min(a.m_domain.x0, b.m_domain.x0), std::min(a.m_domain.y0, b.m_domain.y0),
        std::max(a.m_domain.x1, b.m_domain.x1), std::max(a.m_domain.y1, b.m_domain.y1)};
    PixelMask u(d);
    for (int y = d.y0; y < d.y1; ++y) {
        for (int x = d.x0; x < d.x1; ++x) {
            u.m_bits[u.index(x, y)] = (a.test(x, y) || b.test(x, y)) ? 1 : 0;
        }
    }
    return u;
}

PixelMask focalFootprint(const FocalShape* shape, const Camera& camera, int width, int height,
                         int marginPx) {
    if (shape == nullptr || shape->isEmpty() || width <= 0 || height <= 0 ||
        camera.validate().has_value()) {
        return PixelMask{};
    }
    const PixelRect b = shape->screenBounds(camera, width, height);
    if (b.empty()) {
        return PixelMask{};
    }
    const int m = std::max(marginPx, 0);
    PixelMask mask(PixelRect{b.x0 - m, b.y0 - m, b.x1 + m, b.y1 + m});
    const PixelRect d = mask.domain();
    const CameraFrame cam = cameraFrame(camera, width, height);
    tbb::parallel_for(tbb::blocked_range<int>(d.y0, d.y1), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            for (int x = d.x0; x < d.x1; ++x) {
                const DRay ray = cam.rayD(static_cast<double>(x), static_cast<double>(y));
                // Distinct pixels write distinct bytes: no race.
                mask.set(x, y, shape->intersect(ray).has_value());
            }
        }
    });
    return mask;
}

int outlineRadiusPx(float widthPx) {
    if (!(widthPx > 0.0f)) {
        return 0;
    }
    const float r = std::min(std::max(widthPx, 1.0f), 1024.0f);
    return static_cast<int>(std::ceil(r));
}

float outlineOpacity(float widthPx) {
    return widthPx > 0.0f ? std::min(widthPx, 1.0f) : 0.0f;
}

PixelMask outlineRim(const PixelMask& footprint, int width, int height, float widthPx) {
    const int radius = outlineRadiusPx(widthPx);
    const PixelRect fd = footprint.domain();
    const PixelRect d{std::max(fd.x0, 0), std::max(fd.y0, 0), std::min(fd.x1, width),
                      std::min(fd.y1, height)};
    if (radius == 0 || d.empty()) {
        return PixelMask{};
    }
    const double r = std::max(static_cast<double>(widthPx), 1.0);
    const double r2 = r * r;
    // Per footprint-domain row: distance along the row to the nearest clear pixel (0 on a clear
    // pixel), capped at radius + 1; pixels past the domain are clear.
    const int fw = fd.width();
    const int cap = radius + 1;
    std::vector<int> hd(static_cast<std::size_t>(fw) * static_cast<std::size_t>(fd.height()), 0);
    const auto rowLength = static_cast<std::size_t>(fw);
    auto row = [&](int y) { return hd.data() + static_cast<std::size_t>(y - fd.y0) * rowLength; };
    tbb::parallel_for(tbb::blocked_range<int>(fd.y0, fd.y1),
                      [&](const tbb::blocked_range<int>& rg) {
                          for (int y = rg.begin(); y != rg.end(); ++y) {
                              int* h = row(y);
                              int run = 0;  // the pixel left of the domain is clear
                              for (int i = 0; i < fw; ++i) {
                                  run = footprint.test(fd.x0 + i, y) ? std::min(run + 1, cap) : 0;
                                  h[i] = run;
                              }
                              run = 0;
                              for (int i = fw - 1; i >= 0; --i) {
                                  run = h[i] == 0 ? 0 : std::min(run + 1, cap);
                                  h[i] = std::min(h[i], run);
                              }
                          }
                      });
    PixelMask rim(d);
    tbb::parallel_for(tbb::blocked_range<int>(d.y0, d.y1), [&](const tbb::blocked_range<int>& rg) {
        for (int y = rg.begin(); y != rg.end(); ++y) {
            for (int x = d.x0; x < d.x1; ++x) {
                if (!footprint.test(x, y)) {
                    continue;
                }
                bool edge = false;
                for (int dy = -radius; dy <= radius && !edge; ++dy) {
                    const int yy = y + dy;
                    const int h = yy >= fd.y0 && yy < fd.y1
                                      ? row(yy)[static_cast<std::size_t>(x - fd.x0)]
                                      : 0;
                    const double dist2 = static_cast<double>(h) * h + static_cast<double>(dy) * dy;
                    edge = (h != 0 || dy != 0) && dist2 <= r2;
                }
                rim.set(x, y, edge);
            }
        }
    });
    return rim;
}

}  // namespace focal
