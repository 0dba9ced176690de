// Deterministic per-pixel hash for jitter (METHOD §1): j = (lowbias32(x + W*y + seed*W*H) >> 8) *
// 2^-24. x, y are absolute pixel coordinates, never tile-local, so the picture does not depend on
// tiling. The same function (and constants) is used by the CPU renderer and any GPU backend.
#pragma once

#include <cstdint>

namespace focal {

// lowbias32 by Chris Wellons (public domain hash-prospector result): good avalanche, 2 multiplies.
inline constexpr std::uint32_t lowbias32(std::uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

// Jitter in [0, 1) with 24 bits, exactly representable in float.
inline constexpr float pixelJitter(std::uint32_t x, std::uint32_t y, std::uint32_t width,
                                   std::uint32_t height, std::uint32_t seed) {
    const std::uint32_t key = x + width * y + seed * width * height;  // wraps mod 2^32 by design
    return static_cast<float>(lowbias32(key) >> 8) * (1.0f / 16777216.0f);
}

}  // namespace focal
