// Non-maximum-suppression boundary mask, exact percentile of |g| and Canny-like hysteresis.
// METHOD §2: u = d/||d||_inf, d = A^-1·n; asymmetric >= / > with delta = 1e-4 relative tolerance.
// Choices: G must also be > 0 and >= eps; radix select on order-preserving float keys (exact).
#include "renderer/features/boundary_mask.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace focal {

namespace {

inline void clampAxis(float x, int n, int& i0, int& i1, float& t) {
    const float c = !(x >= 0.0f) ? 0.0f : std::min(x, static_cast<float>(n - 1));
    i0 = static_cast<int>(c);
    i1 = std::min(i0 + 1, n - 1);
    t = c - static_cast<float>(i0);
}

inline std::uint32_t orderKey(float v) {
    std::uint32_t b;
    std::memcpy(&b, &v, sizeof b);
    return (b & 0x80000000u) != 0 ? ~b : (b | 0x80000000u);
}

inline float fromOrderKey(std::uint32_t k) {
    const std::uint32_t b = (k & 0x80000000u) != 0 ? (k & 0x7fffffffu) : ~k;
    float v;
    std::memcpy(&v, &b, sizeof v);
    return v;
}

}  // namespace

float trilinearAt(const float* data, ivec3 dims, const vec3& p) {
    int x0, x1, y0, y1, z0, z1;
    float tx, ty, tz;
    clampAxis(p.x, dims.x, x0, x1, tx);
    clampAxis(p.y, dims.y, y0, y1, ty);
    clampAxis(p.z, dims.z, z0, z1, tz);
    const auto nx = static_cast<std::size_t>(dims.x);
    const auto nxy = nx * static_cast<std::size_t>(dims.y);
    const auto at = [&](int i, int j, int k) {
        return data[static_cast<std::size_t>(i) + nx * static_cast<std::size_t>(j) +
                    nxy * static_cast<std::size_t>(k)];
    };
    const float a = lerp(lerp(at(x0, y0, z0), at(x1, y0, z0), tx),
                         lerp(at(x0, y1, z0), at(x1, y1, z0), tx), ty);
    const float b = lerp(lerp(at(x0, y0, z1), at(x1, y0, z1), tx),
                         lerp(at(x0, y1, z1), at(x1, y1, z1), tx), ty);
    return lerp(a, b, tz);
}

namespace {

// |g| at v + u where u[a] = +-1 exactly (the dominant axis): the point lies on the grid plane
// v_a + u_a, where METHOD's nested-lerp trilinear has weight 0 on axis a, i.e. equals this bilinear
// lerp over the other two axes in the same (x, y, z) order, bit for bit.
inline float onPlane(const float* data, ivec3 dims, std::size_t nx, std::size_t nxy, int a,
                     const vec3& p) {
    int c[3][2];
    float t[3];
    for (int ax = 0; ax < 3; ++ax) {
        clampAxis(p[ax], dims[ax], c[ax][0], c[ax][1], t[ax]);
    }
    const auto at = [&](int i, int j, int k) {
        return data[static_cast<std::size_t>(i) + nx * static_cast<std::size_t>(j) +
                    nxy * static_cast<std::size_t>(k)];
    };
    // clampAxis gives t = 0 on the dominant axis (an integer after clamping), so one corner each
    if (a == 0) {
        const int i = c[0][0];
        return lerp(lerp(at(i, c[1][0], c[2][0]), at(i, c[1][1], c[2][0]), t[1]),
                    lerp(at(i, c[1][0], c[2][1]), at(i, c[1][1], c[2][1]), t[1]), t[2]);
    }
    if (a == 1) {
        const int j = c[1][0];
        return lerp(lerp(at(c[0][0], j, c[2][0]), at(c[0][1], j, c[2][0]), t[0]),
                    lerp(at(c[0][0], j, c[2][1]), at(c[0][1], j, c[2][1]), t[0]), t[2]);
    }
    const int k = c[2][0];
    return lerp(lerp(at(c[0][0], c[1][0], k), at(c[0][1], c[1][0], k), t[0]),
                lerp(at(c[0][0], c[1][1], k), at(c[0][1], c[1][1], k), t[0]), t[1]);
}

}  // namespace

std::size_t nonMaximumSuppressionRow(const float* magnitude, ivec3 dims, int j, int k,
                                     const float* gx, const float* gy, const float* gz,
                                     const NmsParams& params, std::uint8_t* out) {
    const auto nx = static_cast<std::size_t>(dims.x);
    const std::size_t nxy = nx * static_cast<std::size_t>(dims.y);
    const std::size_t base = nx * static_cast<std::size_t>(j) + nxy * static_cast<std::size_t>(k);
    const float threshold = std::max(params.tau, params.epsilon);
    const mat3& ainv = params.indexFromWorld;
    std::size_t count = 0;
    for (int i = 0; i < dims.x; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        const float g = magnitude[base + ui];
        out[ui] = 0;
        if (!(g >= threshold) || !(g > 0.0f)) {
            continue;  // flat or below tau: never boundary (also catches NaN)
        }
        const vec3 nrm = vec3(gx[ui], gy[ui], gz[ui]) / g;
        const vec3 d = ainv * nrm;
        const vec3 ad = glm::abs(d);
        const int a = ad.x >= ad.y ? (ad.x >= ad.z ? 0 : 2) : (ad.y >= ad.z ? 1 : 2);
        const float dInf = ad[a];
        if (!(dInf > 0.0f) || !std::isfinite(dInf)) {
            continue;
        }
        const vec3 u = d / dInf;  // u[a] = +-1 exactly
        const vec3 v(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k));
        const float tol = params.delta * g;
        if (!(g >= onPlane(magnitude, dims, nx, nxy, a, v + u) - tol)) {
            continue;
        }
        if (g > onPlane(magnitude, dims, nx, nxy, a, v - u) + tol) {
            out[ui] = 1;
            ++count;
        }
    }
    return count;
}

float exactPercentile(const float* values, std::size_t count, float minValue, double percentile,
                      const ProgressCallback& progress) {
    // Each pass in 1024 chunks with a cancel point before each: the passes are serial, and on the
    // liver one takes tens of ms.
    const std::size_t chunk = std::max<std::size_t>(count / 1024, 1);
    const double perVoxel = count > 0 ? 0.5 / static_cast<double>(count) : 0.0;
    const auto eachChunk = [&](double f0, auto&& body) {
        for (std::size_t v0 = 0; v0 < count; v0 += chunk) {
            reportProgress(progress, f0 + static_cast<double>(v0) * perVoxel, "percentile");
            const std::size_t v1 = std::min(count, v0 + chunk);
            for (std::size_t v = v0; v < v1; ++v) {
                body(values[v]);
            }
        }
    };
    // two 16-bit radix passes over order-preserving keys: exact, and independent of any chunking
    std::vector<std::uint64_t> hist(65536, 0);
    std::size_t n = 0;
    eachChunk(0.0, [&](float x) {
        if (x >= minValue) {
            ++hist[orderKey(x) >> 16];
            ++n;
        }
    });
    if (n == 0) {
        return 0.0f;
    }
    const double p = std::clamp(std::isnan(percentile) ? 0.0 : percentile, 0.0, 100.0);
    auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(n)));
    rank = std::clamp<std::size_t>(rank, 1, n) - 1;  // 0-based
    std::uint32_t hi = 0;
    std::size_t below = 0;
    for (; hi < 65536; ++hi) {
        if (below + hist[hi] > rank) {
            break;
        }
        below += hist[hi];
    }
    std::fill(hist.begin(), hist.end(), 0);
    eachChunk(0.5, [&](float x) {
        if (x >= minValue) {
            const std::uint32_t key = orderKey(x);
            if ((key >> 16) == hi) {
                ++hist[key & 0xffffu];
            }
        }
    });
    std::uint32_t lo = 0;
    for (; lo < 65536; ++lo) {
        if (below + hist[lo] > rank) {
            break;
        }
        below += hist[lo];
    }
    return fromOrderKey((hi << 16) | lo);
}

std::size_t applyHysteresis(std::uint8_t* mask, const float* magnitude, ivec3 dims, float tauHigh,
                            const ProgressCallback& progress, double f0, double f1) {
    const auto nx = static_cast<std::size_t>(dims.x);
    const auto nxy = nx * static_cast<std::size_t>(dims.y);
    const std::size_t count = nxy * static_cast<std::size_t>(dims.z);
    constexpr std::uint8_t kKept = 2;
    // A cancel point after every 1/1024 of a voxel count of work (so at least every 1/64 of the
    // pass): a seed scanned or a voxel relabelled is one unit, a voxel filled 27 (its neighbours
    // are read), so the points are about evenly spaced in time, and one seed that fills the whole
    // mask is interrupted too.
    const std::size_t step = std::max<std::size_t>(count / 1024, 1);
    const double half = 0.5 * (f1 - f0) / static_cast<double>(std::max<std::size_t>(count, 1));
    std::size_t work = 0;
    const auto tick = [&](std::size_t where, std::size_t units) {  // where: 0 .. 2 count
        work += units;
        if (work >= step) {
            work = 0;
            reportProgress(progress, f0 + half * static_cast<double>(where), "hysteresis");
        }
    };
    reportProgress(progress, f0, "hysteresis");
    std::vector<std::size_t> stack;
    std::size_t kept = 0;
    for (std::size_t seed = 0; seed < count; ++seed) {
        tick(seed, 1);
        if (mask[seed] != 1 || !(magnitude[seed] >= tauHigh)) {
            continue;
        }
        mask[seed] = kKept;
        ++kept;
        stack.push_back(seed);
        while (!stack.empty()) {
            tick(seed, 27);
            const std::size_t v = stack.back();
            stack.pop_back();
            const int i = static_cast<int>(v % nx);
            const int j = static_cast<int>((v / nx) % static_cast<std::size_t>(dims.y));
            const int k = static_cast<int>(v / nxy);
            for (int dk = -1; dk <= 1; ++dk) {
                const int kk = k + dk;
                if (kk < 0 || kk >= dims.z)
                    continue;
                for (int dj = -1; dj <= 1; ++dj) {
                    const int jj = j + dj;
                    if (jj < 0 || jj >= dims.y)
                        continue;
                    for (int di = -1; di <= 1; ++di) {
                        const int ii = i + di;
                        if (ii < 0 || ii >= dims.x)
                            continue;
                        const std::size_t w = static_cast<std::size_t>(ii) +
                                              nx * static_cast<std::size_t>(jj) +
                                              nxy * static_cast<std::size_t>(kk);
                        if (mask[w] == 1) {
                            mask[w] = kKept;
                            ++kept;
                            stack.push_back(w);
                        }
                    }
                }
            }
        }
    }
    for (std::size_t v = 0; v < count; ++v) {
        tick(count + v, 1);
        mask[v] = mask[v] == kKept ? 1 : 0;
    }
    reportProgress(progress, f1, "hysteresis");
    return kept;
}

}  // namespace focal
