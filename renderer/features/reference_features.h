// ReferenceFeatures: the reference mode's own feature set (smoothing, gradient, |g|, boundary mask)
// computed in double from the volume, never from the interactive float / int16 parts it judges.
// METHOD §2 (features, eps, delta), §4 (reference). Choices: docs/RENDERING.md "The reference
// mode".
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/trilinear.h"
#include "renderer/core/volume.h"
#include "renderer/features/feature_volumes.h"

namespace focal {

// The parts FeatureVolumes holds, in double, with the same settings, rules and accessors:
// Gaussian pre-smoothing (taps normalised in double, radius ceil(3 sigma_i), clamp-to-edge, axes
// with sigma_i < 0.05 voxel left alone), the operator's 3x3x3 differences with one-sided borders,
// g_world = A^-T g_idx, |g|, eps = 1e-6 (max - min) / s_min, tau (an exact nearest-rank percentile
// of the double |g|, or the auto tau of the volume's noise estimate), NMS and hysteresis. The NMS
// keeps METHOD's relative tie band delta = 1e-4: a neighbour within delta * G of G counts as a tie
// (kept on the +u side, not on the -u side), so the reference mask is METHOD's mask evaluated in
// double, not a different definition. Per voxel: |g| 8 B, gradient 24 B (when asked), mask 1 B;
// while building, the smoothed or cleaned field 8 B and one more 8 B for the smoothing's second
// buffer.
class ReferenceFeatures {
public:
    // Builds what `request` asks (|g| whenever anything is asked), as FeatureVolumes::build does.
    // Per-row parallel passes and serial exact percentile / hysteresis: the same bytes for any
    // thread count. `cancelled` (may be null) is polled per row; when it says stop, build returns
    // null and frees what it allocated.
    static std::shared_ptr<const ReferenceFeatures> build(
        const Volume& volume, const FeatureSettings& settings, FeatureRequest request,
        const std::function<bool()>* cancelled = nullptr);

    const FeatureSettings& settings() const { return m_settings; }
    ivec3 dims() const { return m_dims; }
    bool hasMagnitude() const { return !m_magnitude.empty(); }
    bool hasGradient() const { return !m_gradient.empty(); }
    bool hasMask() const { return !m_mask.empty(); }

    double epsilon() const { return m_epsilon; }
    double maxMagnitude() const { return m_maxMagnitude; }
    double tauAbsolute() const { return m_tau; }
    double tauLowAbsolute() const { return m_tauLow; }
    std::uint64_t boundaryVoxels() const { return m_boundaryVoxels; }
    std::size_t memoryBytes() const;

    std::size_t linearIndex(int i, int j, int k) const {
        return static_cast<std::size_t>(i) +
               static_cast<std::size_t>(m_dims.x) *
                   (static_cast<std::size_t>(j) +
                    static_cast<std::size_t>(m_dims.y) * static_cast<std::size_t>(k));
    }

    // Voxel values (x fastest), value/mm, world frame.
    const dvec3& gradientAtVoxel(int i, int j, int k) const {
        return m_gradient[linearIndex(i, j, k)];
    }
    double magnitudeAtVoxel(int i, int j, int k) const { return m_magnitude[linearIndex(i, j, k)]; }
    bool maskAtVoxel(int i, int j, int k) const { return m_mask[linearIndex(i, j, k)] != 0; }

    // Index-space point p, clamped to [0, n - 1] per axis (NaN reads as 0), as FeatureVolumes.
    dvec3 gradientAt(const dvec3& p) const {
        const TrilinearCorners<double> k = corners(p);
        const dvec3* b = m_gradient.data() + k.base;
        return trilinearBlend(k, [b](std::ptrdiff_t o) { return b[o]; });
    }
    double magnitudeAt(const dvec3& p) const {
        const TrilinearCorners<double> k = corners(p);
        const double* b = m_magnitude.data() + k.base;
        return trilinearBlend(k, [b](std::ptrdiff_t o) { return b[o]; });
    }
    // Nearest voxel (round half up, clamped) of the double point: the hard mask of Eq. 1.
    bool maskNearest(const dvec3& p) const {
        return m_mask[linearIndex(nearest(p.x, m_dims.x), nearest(p.y, m_dims.y),
                                  nearest(p.z, m_dims.z))] != 0;
    }
    // Trilinear of the 0/1 mask: the soft mask in [0, 1].
    double maskAt(const dvec3& p) const {
        const TrilinearCorners<double> k = corners(p);
        const std::uint8_t* b = m_mask.data() + k.base;
        return trilinearBlend(k, [b](std::ptrdiff_t o) { return static_cast<double>(b[o]); });
    }

private:
    ReferenceFeatures() = default;
    static int nearest(double x, int n) {
        const double c = !(x >= 0.0) ? 0.0 : std::min(x, static_cast<double>(n - 1));
        return static_cast<int>(c + 0.5);
    }
    TrilinearCorners<double> corners(const dvec3& p) const {
        const std::ptrdiff_t stride[3] = {1, m_dims.x,
                                          static_cast<std::ptrdiff_t>(m_dims.x) * m_dims.y};
        return trilinearCorners(p, m_dims, stride);
    }

    FeatureSettings m_settings;
    ivec3 m_dims{0};
    std::vector<double> m_magnitude;
    std::vector<dvec3> m_gradient;
    std::vector<std::uint8_t> m_mask;
    double m_epsilon = 0.0;
    double m_maxMagnitude = 0.0;
    double m_tau = 0.0;
    double m_tauLow = 0.0;
    std::uint64_t m_boundaryVoxels = 0;
};

using ReferenceFeaturesPtr = std::shared_ptr<const ReferenceFeatures>;

// The reference features of the last request, kept while the requests stay equal (the same
// volume content, settings and parts): a renderer's reference frames of one scene (a workbench
// preview and its full frame, the views of a bench) build them once. clear() frees them; a
// renderer calls it on its first frame that is not a reference frame. get() is thread-safe;
// copies share the features.
class ReferenceFeatureCache {
public:
    ReferenceFeatureCache() = default;
    ReferenceFeatureCache(const ReferenceFeatureCache& other);
    ReferenceFeatureCache& operator=(const ReferenceFeatureCache& other);

    // Null when `cancelled` stopped the build (nothing is kept then).
    ReferenceFeaturesPtr get(const Volume& volume, const FeatureSettings& settings,
                             FeatureRequest request, const std::function<bool()>* cancelled);
    void clear();
    int builds() const;  // builds since construction

private:
    mutable std::mutex m_mutex;
    std::uint64_t m_hash = 0;
    ivec3 m_dims{0};
    FeatureSettings m_settings;
    FeatureRequest m_request;
    ReferenceFeaturesPtr m_features;
    int m_builds = 0;
};

}  // namespace focal
