// FeatureSettings, FeatureVolumes (gradient, |g|, boundary mask) and FeatureCache.
// METHOD §0 (frames, clamp-to-edge trilinear, nested lerp), §2 (features), §7 (build only what is
// read). Choices: gradient stored world-frame as int16 x3 with one per-volume scale; |g| float;
// mask uint8; no contour volume (dmip reads the mask and f or |g| itself, docs/FEATURES.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/progress.h"
#include "renderer/core/trilinear.h"
#include "renderer/core/volume.h"

namespace focal {

// The 3x3x3 derivative operator (METHOD §2). All three share the frame handling and border rule.
enum class GradientOperator : std::uint8_t { ZuckerHummel, Central, Sobel };
const char* toString(GradientOperator op);  // "zh", "central", "sobel"
std::optional<GradientOperator> gradientOperatorFromString(
    std::string_view s);  // also "zucker-hummel"

// How tau (and tauLow) are read: value/mm, a percentile in [0, 100] of |g| over voxels |g| >=
// eps, or (Auto) a multiple k of the estimated noise of |g|: tau = k * sigma_n * noise gain of the
// operator (renderer/features/noise_estimate.h), k = 0 meaning the default k (docs/FEATURES.md).
// Auto is last so that the integers of the others stay as they are.
enum class TauMode : std::uint8_t { Absolute, Percentile, Auto };
const char* toString(TauMode mode);  // "absolute", "percentile", "auto"
std::optional<TauMode> tauModeFromString(std::string_view s);

// What `dmip` takes the maximum of over the mask voxels' cells (METHOD §2's contour volume, which
// dmip evaluates where it samples instead of storing it): the value f or |g|.
enum class ContourSource : std::uint8_t { Value, GradientMagnitude };
const char* toString(ContourSource source);  // "value", "gradient"
std::optional<ContourSource> contourSourceFromString(std::string_view s);

struct FeatureSettings {
    GradientOperator gradientOperator = GradientOperator::ZuckerHummel;
    double sigmaMm =
        0.0;  // Gaussian pre-smoothing scale in mm; 0 = off (changes gradient/mask only)
    TauMode tauMode = TauMode::Absolute;
    double tau = 0.0;  // absolute value/mm, or percentile; 0 reproduces the paper
    bool hysteresis = false;
    double tauLow = 0.0;  // hysteresis low threshold, same mode as tau; tau is then the high one
    ContourSource contourSource = ContourSource::Value;
};
bool operator==(const FeatureSettings& a, const FeatureSettings& b);

// Which parts to build. |g| is built whenever anything is asked (mask, bricks and eps need it).
struct FeatureRequest {
    bool gradient = false;  // world gradient vectors (normals, shading, silhouette)
    bool mask = false;      // boundary mask (boundary and dmip contexts, the mask debug view)
};

// Immutable feature data of one volume. Parts are shared between FeatureVolumes objects that agree
// on the settings that affect them (so a tau change reuses the gradient). Per-sample access is
// inline, allocation-free and virtual-free. Index-space points p are clamped to [0, n-1] per axis
// (METHOD §0); a NaN coordinate is treated as 0. Only call an accessor whose has*() is true.
class FeatureVolumes {
public:
    // Parts (public so the cache and tests can share them; renderer code uses the accessors below).
    struct Magnitude {
        std::vector<float> values;  // |g| in value/mm, world frame, per voxel (x fastest)
        float maxValue = 0.0f;
        float epsilon = 0.0f;  // 1e-6 * (max - min) / s_min (METHOD §2)
    };
    struct Gradient {
        std::vector<std::array<std::int16_t, 3>> quantised;  // g_world / scale, rounded
        float scale = 0.0f;                                  // value/mm per quantisation step
    };
    struct Mask {
        std::vector<std::uint8_t> values;  // 1 = boundary voxel
        float tauAbsolute = 0.0f;          // the tau actually applied (value/mm), after percentile
        float tauLowAbsolute = 0.0f;  // hysteresis low threshold applied (== tauAbsolute if off)
        std::uint64_t boundaryVoxels = 0;
        float noiseSigma = 0.0f;  // TauMode::Auto: the estimated image noise sigma_n (value)
        float noiseGain = 0.0f;   // TauMode::Auto: RMS |g| per unit of white noise (1/mm)
    };

    FeatureVolumes(const Volume& volume, FeatureSettings settings,
                   std::shared_ptr<const Magnitude> magnitude,
                   std::shared_ptr<const Gradient> gradient, std::shared_ptr<const Mask> mask);

    // Wall time per build stage (ms), 0 for a stage that did not run.
    struct BuildTimings {
        double smoothingMs = 0.0;
        double magnitudeMs = 0.0;
        double vectorsAndMaskMs = 0.0;  // quantised gradient and/or NMS (one fused pass)
        double percentileMs = 0.0;
        double hysteresisMs = 0.0;
    };

    // Builds the requested parts without a cache (tests, CLI). Throws Cancelled when progress says
    // stop (everything allocated is freed); every pass asks it at least every 1/64 of its work.
    static std::shared_ptr<const FeatureVolumes> build(const VolumePtr& volume,
                                                       const FeatureSettings& settings,
                                                       FeatureRequest request,
                                                       const ProgressCallback& progress = {},
                                                       BuildTimings* timings = nullptr);

    const FeatureSettings& settings() const { return m_settings; }
    ivec3 dims() const { return m_dims; }
    bool hasMagnitude() const { return m_mag != nullptr; }
    bool hasGradient() const { return m_grad != nullptr; }
    bool hasMask() const { return m_mask != nullptr; }

    // eps of METHOD §2 (value/mm): |g| < eps is flat (never boundary, never a silhouette term).
    float epsilon() const { return m_epsilon; }
    float maxMagnitude() const { return m_magnitude ? m_magnitude->maxValue : 0.0f; }
    float gradientScale() const { return m_gradScale; }  // max quantisation error is scale / 2
    float tauAbsolute() const { return m_maskPart ? m_maskPart->tauAbsolute : 0.0f; }
    float tauLowAbsolute() const { return m_maskPart ? m_maskPart->tauLowAbsolute : 0.0f; }
    // TauMode::Auto only (else 0): the noise estimate and the operator's gain tau came from.
    float noiseSigma() const { return m_maskPart ? m_maskPart->noiseSigma : 0.0f; }
    float noiseGain() const { return m_maskPart ? m_maskPart->noiseGain : 0.0f; }
    std::uint64_t boundaryVoxels() const { return m_maskPart ? m_maskPart->boundaryVoxels : 0; }
    double boundaryFraction() const;  // boundary voxels / all voxels

    std::size_t linearIndex(int i, int j, int k) const {
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(m_dims.x) *
                   (static_cast<std::size_t>(j) +
                    static_cast<std::size_t>(m_dims.y) * static_cast<std::size_t>(k));
    }

    // --- gradient, world frame, value/mm ---
    vec3 gradientAtVoxel(int i, int j, int k) const {
        return gradientAtLinear(linearIndex(i, j, k));
    }
    vec3 gradientAtLinear(std::size_t l) const {
        const auto& q = m_grad[l];
        return vec3(static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2])) *
               m_gradScale;
    }
    // Trilinear (nested lerp) of the voxel gradients at index-space point p.
    vec3 gradientAt(const vec3& p) const {
        const TrilinearCorners<float> k = corners(p);
        return trilinearBlend(k, [this, &k](std::ptrdiff_t o) {
            return gradientAtLinear(static_cast<std::size_t>(k.base + o));
        });
    }

    // --- |g|, value/mm ---
    float magnitudeAtVoxel(int i, int j, int k) const { return m_mag[linearIndex(i, j, k)]; }
    float magnitudeAt(const vec3& p) const { return trilinear(m_mag, p); }

    // --- boundary mask ---
    bool maskAtVoxel(int i, int j, int k) const { return m_mask[linearIndex(i, j, k)] != 0; }
    // Nearest voxel (round half up, clamped): the hard mask the paper's Eq. 1 reads.
    bool maskNearest(const vec3& p) const {
        return m_mask[linearIndex(nearest(p.x, m_dims.x), nearest(p.y, m_dims.y),
                                  nearest(p.z, m_dims.z))] != 0;
    }
    // Trilinear of the 0/1 mask: the soft mask in [0, 1].
    float maskAt(const vec3& p) const { return trilinear(m_mask, p); }

    // Raw arrays (x fastest), for the brick grid, debug views and writers; null when not built.
    const float* magnitudeData() const { return m_mag; }
    const std::uint8_t* maskData() const { return m_mask; }
    const std::shared_ptr<const Magnitude>& magnitudePart() const { return m_magnitude; }
    const std::shared_ptr<const Gradient>& gradientPart() const { return m_gradient; }
    const std::shared_ptr<const Mask>& maskPart() const { return m_maskPart; }
    std::size_t memoryBytes() const;  // bytes held by the parts

private:
    static int nearest(float x, int n) {
        // !(x >= 0) also catches NaN
        const float c = !(x >= 0.0f) ? 0.0f : std::min(x, static_cast<float>(n - 1));
        return static_cast<int>(c + 0.5f);
    }
    TrilinearCorners<float> corners(const vec3& p) const {
        const std::ptrdiff_t stride[3] = {1, m_dims.x,
                                          static_cast<std::ptrdiff_t>(m_dims.x) * m_dims.y};
        return trilinearCorners(p, m_dims, stride);
    }
    template <typename T>
    float trilinear(const T* data, const vec3& p) const {
        const TrilinearCorners<float> k = corners(p);
        const T* b = data + k.base;
        return trilinearBlend(k, [b](std::ptrdiff_t o) { return static_cast<float>(b[o]); });
    }

    FeatureSettings m_settings;
    ivec3 m_dims{0};
    std::size_t m_count = 0;
    std::shared_ptr<const Magnitude> m_magnitude;
    std::shared_ptr<const Gradient> m_gradient;
    std::shared_ptr<const Mask> m_maskPart;
    const float* m_mag = nullptr;
    const std::array<std::int16_t, 3>* m_grad = nullptr;
    const std::uint8_t* m_mask = nullptr;
    float m_gradScale = 0.0f;
    float m_epsilon = 0.0f;
};

using FeatureVolumesPtr = std::shared_ptr<const FeatureVolumes>;

// Lazily builds and keeps feature parts keyed by (volume contentHash, the settings that affect each
// part): the smoothed field by sigma; |g| and the gradient also by the operator; the mask also by
// the tau settings. So a tau or hysteresis change builds only a mask, from the kept |g| and
// smoothed field; an operator change reuses the smoothed field; a sigma change builds every part
// again. Camera, TF and focal changes never reach it. get() is thread-safe; two concurrent misses
// may both build, the first stored result wins.
class FeatureCache {
public:
    explicit FeatureCache(std::size_t maxVolumes = 2) : m_maxVolumes(maxVolumes) {}

    // Returns features with exactly the requested parts (|g| whenever anything is asked), the
    // bytes FeatureVolumes::build gives: the modes look at hasGradient(), so a part kept for an
    // earlier request must not change this one's picture. Cancelled as build() is; a cancelled
    // call stores nothing and frees what it allocated.
    FeatureVolumesPtr get(const VolumePtr& volume, const FeatureSettings& settings,
                          FeatureRequest request, const ProgressCallback& progress = {});
    void clear();

    struct Stats {
        int smoothingBuilds = 0;  // Gaussian pre-smoothing runs (sigma > 0 only)
        int magnitudeBuilds = 0;
        int gradientBuilds = 0;
        int maskBuilds = 0;
        int hits = 0;  // get() calls that built nothing
    };
    Stats stats() const;

private:
    using SmoothKey = std::tuple<std::uint64_t, double>;     // hash, sigma
    using GradKey = std::tuple<std::uint64_t, int, double>;  // hash, operator, sigma
    using MaskKey = std::tuple<std::uint64_t, int, double, int, double, bool, double>;

    void evictLocked(std::uint64_t keepHash);

    mutable std::mutex m_mutex;
    std::size_t m_maxVolumes;
    std::vector<std::uint64_t> m_recent;  // most recent last
    // Each entry: (part, last use tick). At most kKeepPerKind of each kind are kept (least recently
    // used dropped), so dragging a sigma or tau slider does not pile up volumes; parts still held
    // by a FeatureVolumes stay alive through their shared_ptr.
    static constexpr std::size_t kKeepPerKind = 4;
    // The smoothed field (a float per voxel) of the last sigma only: a tau change needs it for the
    // mask's gradient rows, and smoothing again costs nearly as much as the mask pass itself
    // (liver, sigma 1 mm: 0.70 s against 0.84 s, docs/FEATURES.md).
    static constexpr std::size_t kKeepSmoothed = 1;
    template <typename P>
    using Entry = std::pair<std::shared_ptr<const P>, std::uint64_t>;
    std::uint64_t m_tick = 0;
    std::map<SmoothKey, Entry<std::vector<float>>> m_smoothed;
    std::map<GradKey, Entry<FeatureVolumes::Magnitude>> m_magnitudes;
    std::map<GradKey, Entry<FeatureVolumes::Gradient>> m_gradients;
    std::map<MaskKey, Entry<FeatureVolumes::Mask>> m_masks;
    Stats m_stats;
};

}  // namespace focal
