// Image files: 8-bit PNG (via stb) and float PFM, written and read back (golden tests, the CLI's
// --out / --float). Every problem is an io::IoError naming the file. METHOD §4 (images compared).
// Choices: PFM "PF" holds premultiplied RGB; our "PF4" variant adds alpha (4 floats per pixel).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "renderer/core/image.h"

namespace focal::io {

// 8-bit RGBA, row 0 = top, 4 bytes per pixel.
struct Rgba8Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> pixels;
};

// PNG of image.toRgba8(background): premultiplied colour composited over the background, opaque.
void writePng(const std::filesystem::path& path, const Image& image,
              const vec3& background = vec3(0.0f));
void writePng(const std::filesystem::path& path, const Rgba8Image& image);
// Any PNG stb reads, expanded to RGBA.
Rgba8Image readPng(const std::filesystem::path& path);

// PFM layout: a text header "<magic>\n<width> <height>\n-1.0\n" (negative scale = little-endian
// floats) and rows from the bottom row up, as the PFM convention has it.
//   Rgb  -> magic "PF": the standard 3-channel file, premultiplied RGB; alpha is dropped.
//   Rgba -> magic "PF4": our 4-channel variant, premultiplied RGBA (what golden images use).
enum class PfmChannels : std::uint8_t { Rgb, Rgba };
void writePfm(const std::filesystem::path& path, const Image& image,
              PfmChannels channels = PfmChannels::Rgba);
// Reads "PF4" (RGBA), "PF" (RGB, alpha 1) and "Pf" (grey to RGB, alpha 1), either endianness,
// rows flipped back so that row 0 is the top. Non-finite values are kept as stored.
Image readPfm(const std::filesystem::path& path);

}  // namespace focal::io
