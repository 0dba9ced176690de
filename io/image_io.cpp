// PNG via stb (libstb already contains the implementations: no STB_*_IMPLEMENTATION here) and a
// small PFM reader/writer. METHOD §4. Choices: PFM written little-endian (scale -1), bottom row
// first; the header is parsed strictly (sizes > 0, <= 65536) before any allocation.
#include "io/image_io.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "io/io_error.h"

namespace focal::io {

namespace {

constexpr int kMaxSide = 65536;

std::string str(const std::filesystem::path& p) {
    return p.string();
}

std::uint32_t byteSwap(std::uint32_t v) {
    return ((v & 0xffu) << 24) | ((v & 0xff00u) << 8) | ((v >> 8) & 0xff00u) | (v >> 24);
}

void putFloat(std::string& out, float f, bool swap) {
    std::uint32_t u = 0;
    std::memcpy(&u, &f, 4);
    if (swap) {
        u = byteSwap(u);
    }
    char b[4];
    std::memcpy(b, &u, 4);
    out.append(b, 4);
}

float getFloat(const char* p, bool swap) {
    std::uint32_t u = 0;
    std::memcpy(&u, p, 4);
    if (swap) {
        u = byteSwap(u);
    }
    float f = 0.0f;
    std::memcpy(&f, &u, 4);
    return f;
}

}  // namespace

void writePng(const std::filesystem::path& path, const Rgba8Image& image) {
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() !=
            static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 4u) {
        throw IoError(str(path),
                      "cannot write PNG: image is empty or its pixel count does not match " +
                          std::to_string(image.width) + "x" + std::to_string(image.height));
    }
    stbi_flip_vertically_on_write(0);
    if (stbi_write_png(str(path).c_str(), image.width, image.height, 4, image.pixels.data(),
                       image.width * 4) == 0) {
        throw IoError(str(path), "cannot write PNG (is the directory writable?)");
    }
}

void writePng(const std::filesystem::path& path, const Image& image, const vec3& background) {
    Rgba8Image out;
    out.width = image.width();
    out.height = image.height();
    out.pixels = image.toRgba8(background);
    writePng(path, out);
}

Rgba8Image readPng(const std::filesystem::path& path) {
    int w = 0;
    int h = 0;
    int n = 0;
    unsigned char* data = stbi_load(str(path).c_str(), &w, &h, &n, 4);
    if (data == nullptr) {
        const char* why = stbi_failure_reason();
        throw IoError(str(path), std::string("cannot read PNG: ") + (why ? why : "unknown error"));
    }
    Rgba8Image img;
    img.width = w;
    img.height = h;
    img.pixels.assign(data, data + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4u);
    stbi_image_free(data);
    return img;
}

void writePfm(const std::filesystem::path& path, const Image& image, PfmChannels channels) {
    if (image.width() <= 0 || image.height() <= 0) {
        throw IoError(str(path), "cannot write PFM: image is empty");
    }
    const int nc = channels == PfmChannels::Rgba ? 4 : 3;
    std::string out = (nc == 4 ? "PF4\n" : "PF\n") + std::to_string(image.width()) + " " +
                      std::to_string(image.height()) + "\n-1.0\n";
    const bool swap = std::endian::native == std::endian::big;
    out.reserve(out.size() + image.pixelCount() * static_cast<std::size_t>(nc) * 4u);
    for (int y = image.height() - 1; y >= 0; --y) {
        for (int x = 0; x < image.width(); ++x) {
            const vec4& p = image.at(x, y);
            for (int c = 0; c < nc; ++c) {
                putFloat(out, p[c], swap);
            }
        }
    }
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    if (!f) {
        throw IoError(str(path), "cannot open for writing (is the directory writable?)");
    }
    f.write(out.data(), static_cast<std::streamsize>(out.size()));
    if (!f) {
        throw IoError(str(path), "write failed (disk full?)");
    }
}

Image readPfm(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        throw IoError(str(path), "cannot open PFM (no such file or not readable)");
    }
    const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    // Header: three whitespace-separated tokens after the magic, then exactly one whitespace byte.
    std::size_t pos = 0;
    auto token = [&]() -> std::string {
        while (pos < data.size() && std::isspace(static_cast<unsigned char>(data[pos]))) {
            ++pos;
        }
        const std::size_t start = pos;
        while (pos < data.size() && !std::isspace(static_cast<unsigned char>(data[pos])) &&
               pos - start < 32) {
            ++pos;
        }
        return data.substr(start, pos - start);
    };
    const std::string magic = token();
    int nc = 0;
    if (magic == "PF4") {
        nc = 4;
    } else if (magic == "PF") {
        nc = 3;
    } else if (magic == "Pf") {
        nc = 1;
    } else {
        throw IoError(str(path), "not a PFM file: expected magic PF, Pf or PF4, got \"" +
                                     magic.substr(0, 8) + "\"");
    }
    const std::string ws = token();
    const std::string hs = token();
    const std::string ss = token();
    int w = 0;
    int h = 0;
    double scale = 0.0;
    try {
        std::size_t used = 0;
        w = std::stoi(ws, &used);
        if (used != ws.size()) {
            throw std::invalid_argument("width");
        }
        h = std::stoi(hs, &used);
        if (used != hs.size()) {
            throw std::invalid_argument("height");
        }
        scale = std::stod(ss, &used);
        if (used != ss.size()) {
            throw std::invalid_argument("scale");
        }
    } catch (const std::exception&) {
        throw IoError(str(path), "bad PFM header: expected \"<width> <height> <scale>\", got \"" +
                                     ws + " " + hs + " " + ss + "\"");
    }
    if (w <= 0 || h <= 0 || w > kMaxSide || h > kMaxSide) {
        throw IoError(str(path), "bad PFM size " + std::to_string(w) + "x" + std::to_string(h) +
                                     ": expected 1 ... " + std::to_string(kMaxSide) + " per side");
    }
    if (!(scale != 0.0) || !std::isfinite(scale)) {
        throw IoError(str(path), "bad PFM scale \"" + ss + "\": expected a non-zero number");
    }
    if (pos >= data.size() || !std::isspace(static_cast<unsigned char>(data[pos]))) {
        throw IoError(str(path), "bad PFM header: no separator before the pixel data");
    }
    ++pos;
    const std::size_t need = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) *
                             static_cast<std::size_t>(nc) * 4u;
    if (data.size() - pos < need) {
        throw IoError(str(path), "truncated PFM: expected " + std::to_string(need) +
                                     " bytes of pixels, found " +
                                     std::to_string(data.size() - pos));
    }
    const bool fileLittle = scale < 0.0;
    const bool swap = fileLittle != (std::endian::native == std::endian::little);
    Image img(w, h);
    const char* p = data.data() + pos;
    for (int y = h - 1; y >= 0; --y) {
        for (int x = 0; x < w; ++x) {
            float v[4] = {0.0f, 0.0f, 0.0f, 1.0f};
            for (int c = 0; c < nc; ++c) {
                v[c] = getFloat(p, swap);
                p += 4;
            }
            if (nc == 1) {
                v[1] = v[0];
                v[2] = v[0];
            }
            img.at(x, y) = vec4(v[0], v[1], v[2], v[3]);
        }
    }
    return img;
}

}  // namespace focal::io
