// The reference mode's double feature set: cleaned double field, double Gaussian smoothing, the
// 3x3x3 operators, world gradient, |g|, eps, exact percentile tau, NMS with METHOD's delta, and
// hysteresis. METHOD §2, §4. Choices: per-row parallel passes (any thread count, same bytes).
#include "renderer/features/reference_features.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <atomic>
#include <cmath>
#include <limits>

#include "renderer/features/noise_estimate.h"

namespace focal {

namespace {

// METHOD §2's relative tie band, exactly 1e-4 (the float mask's kNmsDelta is its float rounding).
constexpr double kReferenceNmsDelta = 1e-4;
constexpr double kValueLimit = 1e18;

// Polled per row by every parallel pass; once true it stays true.
class CancelPoll {
public:
    explicit CancelPoll(const std::function<bool()>* cancelled) : m_cancelled(cancelled) {}
    bool stop() {
        if (m_stopped.load(std::memory_order_relaxed)) {
            return true;
        }
        if (m_cancelled != nullptr && *m_cancelled && (*m_cancelled)()) {
            m_stopped.store(true, std::memory_order_relaxed);
            return true;
        }
        return false;
    }
    bool stopped() const { return m_stopped.load(std::memory_order_relaxed); }

private:
    const std::function<bool()>* m_cancelled;
    std::atomic<bool> m_stopped{false};
};

template <typename Body>
bool forEachRow(int rows, CancelPoll& poll, Body&& body) {
    tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& rg) {
        for (int row = rg.begin(); row != rg.end(); ++row) {
            if (poll.stop()) {
                return;
            }
            body(row);
        }
    });
    return !poll.stopped();
}

// The volume's values in double: NaN -> the finite minimum, +-Inf -> the finite max / min,
// everything clamped to +-1e18 (the float features' clean-up, without its float rounding).
std::vector<double> cleanedField(const Volume& volume) {
    const double lo = std::clamp(static_cast<double>(volume.minValue()), -kValueLimit, kValueLimit);
    const double hi = std::clamp(static_cast<double>(volume.maxValue()), -kValueLimit, kValueLimit);
    std::vector<double> out(volume.voxelCount());
    for (std::size_t v = 0; v < out.size(); ++v) {
        const double x = static_cast<double>(volume.valueAt(v));
        out[v] = std::isnan(x) ? lo : std::clamp(x, lo, hi);
    }
    return out;
}

// Normalised Gaussian taps in double for sigma in voxels (gaussianKernel's rule: r = ceil(3
// sigma), {1} below 0.05 voxel).
std::vector<double> gaussianTaps(double sigmaVoxels) {
    if (!(sigmaVoxels >= 0.05) || !std::isfinite(sigmaVoxels)) {
        return {1.0};
    }
    const int r = static_cast<int>(std::ceil(3.0 * std::min(sigmaVoxels, 1e4)));
    std::vector<double> w(static_cast<std::size_t>(2 * r + 1));
    double sum = 0.0;
    for (int k = -r; k <= r; ++k) {
        const double v = std::exp(-0.5 * k * k / (sigmaVoxels * sigmaVoxels));
        w[static_cast<std::size_t>(k + r)] = v;
        sum += v;
    }
    for (double& x : w) {
        x /= sum;
    }
    return w;
}

// One separable pass along `axis`, clamp-to-edge: out(v) = sum_t w_t in(v + (t - r) e_axis).
bool smoothAxis(const std::vector<double>& in, std::vector<double>& out, ivec3 n, int axis,
                const std::vector<double>& w, CancelPoll& poll) {
    const int r = static_cast<int>(w.size() / 2);
    const auto nx = static_cast<std::size_t>(n.x);
    return forEachRow(n.y * n.z, poll, [&](int row) {
        const int j = row % n.y;
        const int k = row / n.y;
        double* dst = out.data() + nx * static_cast<std::size_t>(row);
        for (int i = 0; i < n.x; ++i) {
            double acc = 0.0;
            for (int t = 0; t < static_cast<int>(w.size()); ++t) {
                ivec3 c(i, j, k);
                c[axis] = std::clamp(c[axis] + t - r, 0, n[axis] - 1);
                const std::size_t src =
                    static_cast<std::size_t>(c.x) +
                    nx * (static_cast<std::size_t>(c.y) +
                          static_cast<std::size_t>(n.y) * static_cast<std::size_t>(c.z));
                acc += w[static_cast<std::size_t>(t)] * in[src];
            }
            dst[static_cast<std::size_t>(i)] = acc;
        }
    });
}

std::array<double, 3> weightClasses(GradientOperator op) {
    switch (op) {
        case GradientOperator::ZuckerHummel: {
            const double s = 1.0 + 4.0 / std::sqrt(2.0) + 4.0 / std::sqrt(3.0);
            return {1.0 / s, 1.0 / std::sqrt(2.0) / s, 1.0 / std::sqrt(3.0) / s};
        }
        case GradientOperator::Central:
            return {1.0, 0.0, 0.0};
        case GradientOperator::Sobel:
            return {4.0 / 16.0, 2.0 / 16.0, 1.0 / 16.0};
    }
    return {1.0, 0.0, 0.0};
}

// The world gradient of one row of a double field (METHOD §2: along the derivative axis (f(hi) -
// f(lo)) / (hi - lo) with lo, hi clamped, so one-sided at a border and 0 on a one-voxel axis;
// transverse neighbours clamped; per weight class the differences are summed, then weighted).
class GradientRows {
public:
    GradientRows(const std::vector<double>& field, ivec3 n, GradientOperator op,
                 const dmat3& indexFromWorld)
        : m_f(field),
          m_n(n),
          m_c(weightClasses(op)),
          m_worldFromIndexGrad(glm::transpose(indexFromWorld)) {}

    void row(int j, int k, dvec3* out) const {
        for (int i = 0; i < m_n.x; ++i) {
            const ivec3 v(i, j, k);
            dvec3 gIdx(0.0);
            for (int a = 0; a < 3; ++a) {
                const int b = (a + 1) % 3;
                const int c = (a + 2) % 3;
                const int lo = std::max(v[a] - 1, 0);
                const int hi = std::min(v[a] + 1, m_n[a] - 1);
                if (hi == lo) {
                    continue;
                }
                double byClass[3] = {0.0, 0.0, 0.0};
                for (int db = -1; db <= 1; ++db) {
                    for (int dc = -1; dc <= 1; ++dc) {
                        ivec3 p = v;
                        p[b] = std::clamp(v[b] + db, 0, m_n[b] - 1);
                        p[c] = std::clamp(v[c] + dc, 0, m_n[c] - 1);
                        ivec3 q = p;
                        p[a] = hi;
                        q[a] = lo;
                        byClass[(db != 0 ? 1 : 0) + (dc != 0 ? 1 : 0)] += at(p) - at(q);
                    }
                }
                gIdx[a] = (m_c[0] * byClass[0] + m_c[1] * byClass[1] + m_c[2] * byClass[2]) /
                          static_cast<double>(hi - lo);
            }
            out[i] = m_worldFromIndexGrad * gIdx;
        }
    }

private:
    double at(const ivec3& p) const {
        return m_f[static_cast<std::size_t>(p.x) +
                   static_cast<std::size_t>(m_n.x) *
                       (static_cast<std::size_t>(p.y) +
                        static_cast<std::size_t>(m_n.y) * static_cast<std::size_t>(p.z))];
    }
    const std::vector<double>& m_f;
    ivec3 m_n;
    std::array<double, 3> m_c;
    dmat3 m_worldFromIndexGrad;
};

// Nearest rank ceil(p/100 N) (1-based) among the values >= minValue; 0 when none qualifies.
double nearestRankPercentile(const std::vector<double>& values, double minValue, double p) {
    std::vector<double> kept;
    for (const double x : values) {
        if (x >= minValue) {
            kept.push_back(x);
        }
    }
    if (kept.empty()) {
        return 0.0;
    }
    const double pc = std::clamp(std::isnan(p) ? 0.0 : p, 0.0, 100.0);
    auto rank = static_cast<std::size_t>(std::ceil(pc / 100.0 * static_cast<double>(kept.size())));
    rank = std::clamp<std::size_t>(rank, 1, kept.size()) - 1;
    std::nth_element(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(rank), kept.end());
    return kept[rank];
}

double resolveTau(TauMode mode, double tau, const std::vector<double>& magnitude, double eps) {
    const double t = mode == TauMode::Percentile ? nearestRankPercentile(magnitude, eps, tau) : tau;
    return t > 0.0 && std::isfinite(t) ? t : 0.0;  // negative, NaN or Inf: the paper's tau = 0
}

// Canny-like hysteresis: keeps the mask voxels 26-connected through mask voxels to one with
// |g| >= tauHigh. Serial flood fill: the result is a set, whatever the visiting order.
std::uint64_t hysteresis(std::vector<std::uint8_t>& mask, const std::vector<double>& magnitude,
                         ivec3 n, double tauHigh) {
    constexpr std::uint8_t kKept = 2;
    const auto nx = static_cast<std::size_t>(n.x);
    const std::size_t nxy = nx * static_cast<std::size_t>(n.y);
    std::vector<std::size_t> stack;
    for (std::size_t seed = 0; seed < mask.size(); ++seed) {
        if (mask[seed] != 1 || !(magnitude[seed] >= tauHigh)) {
            continue;
        }
        mask[seed] = kKept;
        stack.push_back(seed);
        while (!stack.empty()) {
            const std::size_t v = stack.back();
            stack.pop_back();
            const int i = static_cast<int>(v % nx);
            const int j = static_cast<int>((v / nx) % static_cast<std::size_t>(n.y));
            const int k = static_cast<int>(v / nxy);
            for (int kk = std::max(k - 1, 0); kk <= std::min(k + 1, n.z - 1); ++kk) {
                for (int jj = std::max(j - 1, 0); jj <= std::min(j + 1, n.y - 1); ++jj) {
                    for (int ii = std::max(i - 1, 0); ii <= std::min(i + 1, n.x - 1); ++ii) {
                        const std::size_t w = static_cast<std::size_t>(ii) +
                                              nx * static_cast<std::size_t>(jj) +
                                              nxy * static_cast<std::size_t>(kk);
                        if (mask[w] == 1) {
                            mask[w] = kKept;
                            stack.push_back(w);
                        }
                    }
                }
            }
        }
    }
    std::uint64_t kept = 0;
    for (std::uint8_t& m : mask) {
        m = m == kKept ? 1 : 0;
        kept += m;
    }
    return kept;
}

double trilinear(const std::vector<double>& data, ivec3 n, const dvec3& p) {
    const std::ptrdiff_t stride[3] = {1, n.x, static_cast<std::ptrdiff_t>(n.x) * n.y};
    const TrilinearCorners<double> k = trilinearCorners(p, n, stride);
    const double* b = data.data() + k.base;
    return trilinearBlend(k, [b](std::ptrdiff_t o) { return b[o]; });
}

}  // namespace

std::shared_ptr<const ReferenceFeatures> ReferenceFeatures::build(
    const Volume& volume, const FeatureSettings& settings, FeatureRequest request,
    const std::function<bool()>* cancelled) {
    std::shared_ptr<ReferenceFeatures> out(new ReferenceFeatures());
    out->m_settings = settings;
    out->m_dims = volume.dims();
    if (!request.gradient && !request.mask) {
        return out;
    }
    CancelPoll poll(cancelled);
    const ivec3 n = volume.dims();
    const std::size_t count = volume.voxelCount();
    const auto nx = static_cast<std::size_t>(n.x);
    const int rows = n.y * n.z;

    std::vector<double> field = cleanedField(volume);
    if (settings.sigmaMm > 0.0) {
        const dvec3 s = volume.spacingMm();
        std::vector<double> next(count);
        for (int a = 0; a < 3; ++a) {
            const std::vector<double> w = gaussianTaps(settings.sigmaMm / s[a]);
            if (w.size() <= 1) {
                continue;
            }
            if (!smoothAxis(field, next, n, a, w, poll)) {
                return nullptr;
            }
            field.swap(next);
        }
    }
    const GradientRows gradient(field, n, settings.gradientOperator, volume.indexFromWorldLinear());

    out->m_magnitude.assign(count, 0.0);
    if (request.gradient) {
        out->m_gradient.assign(count, dvec3(0.0));
    }
    std::vector<double> rowMax(static_cast<std::size_t>(rows), 0.0);
    const bool done = forEachRow(rows, poll, [&](int row) {
        std::vector<dvec3> g(nx);
        gradient.row(row % n.y, row / n.y, g.data());
        const std::size_t base = nx * static_cast<std::size_t>(row);
        double m = 0.0;
        for (std::size_t i = 0; i < nx; ++i) {
            double v = std::sqrt(glm::dot(g[i], g[i]));
            v = std::isfinite(v) ? v : 0.0;  // overflow / NaN: flat, as the float features
            out->m_magnitude[base + i] = v;
            m = std::max(m, v);
            if (request.gradient) {
                out->m_gradient[base + i] = g[i];
            }
        }
        rowMax[static_cast<std::size_t>(row)] = m;
    });
    if (!done) {
        return nullptr;
    }
    out->m_maxMagnitude = *std::max_element(rowMax.begin(), rowMax.end());
    const double range = static_cast<double>(volume.maxValue()) - volume.minValue();
    const double eps = 1e-6 * range / volume.minSpacingMm();  // METHOD §2
    out->m_epsilon = std::isfinite(eps) && eps > 0.0 ? std::min(eps, 1e30) : 0.0;

    if (!request.mask) {
        return out;
    }
    const std::vector<double>& mag = out->m_magnitude;
    if (settings.tauMode == TauMode::Auto) {
        // The noise estimate reads the volume, not the features: its thresholds, unrounded.
        const AutoTau automatic = autoTau(volume, settings);
        out->m_tau = resolveTau(TauMode::Absolute, automatic.tauHigh, mag, out->m_epsilon);
        out->m_tauLow =
            settings.hysteresis
                ? std::min(resolveTau(TauMode::Absolute, automatic.tauLow, mag, out->m_epsilon),
                           out->m_tau)
                : out->m_tau;
    } else {
        out->m_tau = resolveTau(settings.tauMode, settings.tau, mag, out->m_epsilon);
        out->m_tauLow =
            settings.hysteresis
                ? std::min(resolveTau(settings.tauMode, settings.tauLow, mag, out->m_epsilon),
                           out->m_tau)
                : out->m_tau;
    }
    out->m_mask.assign(count, 0);
    const double threshold = std::max(out->m_tauLow, out->m_epsilon);
    const dmat3& ainv = volume.indexFromWorldLinear();
    const bool masked = forEachRow(rows, poll, [&](int row) {
        const int j = row % n.y;
        const int k = row / n.y;
        const std::size_t base = nx * static_cast<std::size_t>(row);
        std::vector<dvec3> own;
        const dvec3* g = nullptr;
        if (request.gradient) {
            g = out->m_gradient.data() + base;
        } else {
            own.resize(nx);
            gradient.row(j, k, own.data());
            g = own.data();
        }
        for (int i = 0; i < n.x; ++i) {
            const auto ui = static_cast<std::size_t>(i);
            const double G = mag[base + ui];
            if (!(G >= threshold) || !(G > 0.0)) {
                continue;  // flat or below tau: never boundary
            }
            const dvec3 d = ainv * (g[ui] / G);
            const dvec3 ad = glm::abs(d);
            const int a = ad.x >= ad.y ? (ad.x >= ad.z ? 0 : 2) : (ad.y >= ad.z ? 1 : 2);
            const double dInf = ad[a];
            if (!(dInf > 0.0) || !std::isfinite(dInf)) {
                continue;
            }
            const dvec3 u = d / dInf;
            const dvec3 v(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
            // A neighbour within delta * G is a tie: kept ahead (+u), not behind (-u).
            const double tol = kReferenceNmsDelta * G;
            if (G >= trilinear(mag, n, v + u) - tol && G > trilinear(mag, n, v - u) + tol) {
                out->m_mask[base + ui] = 1;
            }
        }
    });
    if (!masked) {
        return nullptr;
    }
    if (settings.hysteresis) {
        out->m_boundaryVoxels = hysteresis(out->m_mask, mag, n, out->m_tau);
    } else {
        std::uint64_t c = 0;
        for (const std::uint8_t m : out->m_mask) {
            c += m;
        }
        out->m_boundaryVoxels = c;
    }
    return out;
}

ReferenceFeatureCache::ReferenceFeatureCache(const ReferenceFeatureCache& other) {
    *this = other;
}

ReferenceFeatureCache& ReferenceFeatureCache::operator=(const ReferenceFeatureCache& other) {
    if (this == &other) {
        return *this;
    }
    std::scoped_lock lock(m_mutex, other.m_mutex);
    m_hash = other.m_hash;
    m_dims = other.m_dims;
    m_settings = other.m_settings;
    m_request = other.m_request;
    m_features = other.m_features;
    m_builds = other.m_builds;
    return *this;
}

ReferenceFeaturesPtr ReferenceFeatureCache::get(const Volume& volume,
                                                const FeatureSettings& settings,
                                                FeatureRequest request,
                                                const std::function<bool()>* cancelled) {
    {
        const std::lock_guard<std::mutex> lock(m_mutex);
        if (m_features && m_hash == volume.contentHash() && m_dims == volume.dims() &&
            m_settings == settings && m_request.gradient == request.gradient &&
            m_request.mask == request.mask) {
            return m_features;
        }
        m_features.reset();  // free the old set before building the new one
    }
    ReferenceFeaturesPtr built = ReferenceFeatures::build(volume, settings, request, cancelled);
    if (built) {
        const std::lock_guard<std::mutex> lock(m_mutex);
        m_hash = volume.contentHash();
        m_dims = volume.dims();
        m_settings = settings;
        m_request = request;
        m_features = built;
        ++m_builds;
    }
    return built;
}

void ReferenceFeatureCache::clear() {
    const std::lock_guard<std::mutex> lock(m_mutex);
    m_features.reset();
}

int ReferenceFeatureCache::builds() const {
    const std::lock_guard<std::mutex> lock(m_mutex);
    return m_builds;
}

std::size_t ReferenceFeatures::memoryBytes() const {
    return m_magnitude.size() * sizeof(double) + m_gradient.size() * sizeof(dvec3) + m_mask.size();
}

}  // namespace focal
