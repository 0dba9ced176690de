// Reading the workbench's screenshots in the GUI tests (docs/GUI.md): PNG pixels, rectangles of the
// layout sidecar, and which pixels of the 3D view are lit (the focal footprint checks).
// Header-only; the layout readers stay with their tests (each reads the lines it needs).
#pragma once

#include <stb_image.h>

#include <cstddef>
#include <cstdlib>
#include <string>
#include <vector>

namespace focal::test {

struct Rect {
    double x = 0, y = 0, w = 0, h = 0;
};

// RGB bytes, row-major, top row first; empty (w = h = 0) when the file could not be read.
struct Png {
    int w = 0, h = 0;
    std::vector<unsigned char> rgb;
    const unsigned char* at(int x, int y) const {
        return &rgb[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3];
    }
};

inline Png readPng(const std::string& path) {
    Png png;
    int n = 0;
    unsigned char* data = stbi_load(path.c_str(), &png.w, &png.h, &n, 3);
    if (data != nullptr) {
        png.rgb.assign(data, data + std::size_t(png.w) * std::size_t(png.h) * 3);
        stbi_image_free(data);
    }
    return png;
}

// Lit = differs from the 3D view's background (0.03, 0.03, 0.05 linear -> bytes 8, 8, 13).
inline bool isLit(const unsigned char* p) {
    return std::abs(int(p[0]) - 8) + std::abs(int(p[1]) - 8) + std::abs(int(p[2]) - 13) > 24;
}

// The lit pixels of `view`: how many, their centroid, and how many lie outside `bounds` grown by
// one pixel.
struct Footprint {
    long count = 0;
    long outside = 0;
    double cx = 0.0;
    double cy = 0.0;
};

inline Footprint footprint(const Png& png, const Rect& view, const Rect& bounds) {
    Footprint f;
    for (int y = int(view.y); y < int(view.y + view.h); ++y) {
        for (int x = int(view.x); x < int(view.x + view.w); ++x) {
            if (!isLit(png.at(x, y))) {
                continue;
            }
            ++f.count;
            f.cx += x;
            f.cy += y;
            if (x < bounds.x - 1 || x > bounds.x + bounds.w || y < bounds.y - 1 ||
                y > bounds.y + bounds.h) {
                ++f.outside;
            }
        }
    }
    if (f.count > 0) {
        f.cx /= double(f.count);
        f.cy /= double(f.count);
    }
    return f;
}

}  // namespace focal::test
