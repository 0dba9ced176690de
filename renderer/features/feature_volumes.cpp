// FeatureSettings, FeatureVolumes (gradient, |g|, boundary mask) and FeatureCache.
// METHOD §2 (features, eps rule, tau), §7 (build only what is read, once).
// Choices: two passes over rows (|g|, then quantised gradient + NMS fused); per-row outputs only,
// so any TBB split gives the same bytes; non-finite |g| (overflow) is stored as 0 (flat).
#include "renderer/features/feature_volumes.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "renderer/core/check.h"
#include "renderer/features/boundary_mask.h"
#include "renderer/features/gradient.h"
#include "renderer/features/noise_estimate.h"
#include "renderer/features/smoothing.h"

namespace focal {

const char* toString(GradientOperator op) {
    switch (op) {
        case GradientOperator::ZuckerHummel:
            return "zh";
        case GradientOperator::Central:
            return "central";
        case GradientOperator::Sobel:
            return "sobel";
    }
    return "zh";
}

std::optional<GradientOperator> gradientOperatorFromString(std::string_view s) {
    if (s == "zh" || s == "zucker-hummel" || s == "zuckerhummel")
        return GradientOperator::ZuckerHummel;
    if (s == "central")
        return GradientOperator::Central;
    if (s == "sobel")
        return GradientOperator::Sobel;
    return std::nullopt;
}

const char* toString(TauMode mode) {
    switch (mode) {
        case TauMode::Percentile:
            return "percentile";
        case TauMode::Auto:
            return "auto";
        case TauMode::Absolute:
            break;
    }
    return "absolute";
}

std::optional<TauMode> tauModeFromString(std::string_view s) {
    if (s == "absolute")
        return TauMode::Absolute;
    if (s == "percentile")
        return TauMode::Percentile;
    if (s == "auto")
        return TauMode::Auto;
    return std::nullopt;
}

const char* toString(ContourSource source) {
    return source == ContourSource::GradientMagnitude ? "gradient" : "value";
}

std::optional<ContourSource> contourSourceFromString(std::string_view s) {
    if (s == "value")
        return ContourSource::Value;
    if (s == "gradient")
        return ContourSource::GradientMagnitude;
    return std::nullopt;
}

bool operator==(const FeatureSettings& a, const FeatureSettings& b) {
    return a.gradientOperator == b.gradientOperator && a.sigmaMm == b.sigmaMm &&
           a.tauMode == b.tauMode && a.tau == b.tau && a.hysteresis == b.hysteresis &&
           a.tauLow == b.tauLow && a.contourSource == b.contourSource;
}

FeatureVolumes::FeatureVolumes(const Volume& volume, FeatureSettings settings,
                               std::shared_ptr<const Magnitude> magnitude,
                               std::shared_ptr<const Gradient> gradient,
                               std::shared_ptr<const Mask> mask)
    : m_settings(settings),
      m_dims(volume.dims()),
      m_count(volume.voxelCount()),
      m_magnitude(std::move(magnitude)),
      m_gradient(std::move(gradient)),
      m_maskPart(std::move(mask)) {
    if (m_magnitude) {
        FOCAL_CHECK(m_magnitude->values.size() == m_count, "|g| matches the volume");
        m_mag = m_magnitude->values.data();
        m_epsilon = m_magnitude->epsilon;
    }
    if (m_gradient) {
        FOCAL_CHECK(m_gradient->quantised.size() == m_count, "gradient matches the volume");
        m_grad = m_gradient->quantised.data();
        m_gradScale = m_gradient->scale;
    }
    if (m_maskPart) {
        FOCAL_CHECK(m_maskPart->values.size() == m_count, "mask matches the volume");
        m_mask = m_maskPart->values.data();
    }
}

double FeatureVolumes::boundaryFraction() const {
    return m_count == 0 ? 0.0
                        : static_cast<double>(boundaryVoxels()) / static_cast<double>(m_count);
}

std::size_t FeatureVolumes::memoryBytes() const {
    std::size_t b = 0;
    if (m_magnitude)
        b += m_magnitude->values.size() * sizeof(float);
    if (m_gradient)
        b += m_gradient->quantised.size() * sizeof(m_gradient->quantised[0]);
    if (m_maskPart)
        b += m_maskPart->values.size();
    return b;
}

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Parts {
    std::shared_ptr<const std::vector<float>> smoothed;  // sigma > 0: the field the passes read
    std::shared_ptr<const FeatureVolumes::Magnitude> mag;
    std::shared_ptr<const FeatureVolumes::Gradient> grad;
    std::shared_ptr<const FeatureVolumes::Mask> mask;
};

float resolveTau(TauMode mode, double tau, const FeatureVolumes::Magnitude& mag,
                 const ProgressCallback& progress) {
    double t = tau;
    if (mode == TauMode::Percentile) {
        // The percentile's own fractions would run backwards here: the build stays at 0.55.
        const ProgressCallback at = [&progress](double, const std::string& stage) {
            return !progress || progress(0.55, stage);
        };
        t = exactPercentile(mag.values.data(), mag.values.size(), mag.epsilon, tau, at);
    }
    if (!(t > 0.0) || !std::isfinite(t)) {
        return 0.0f;  // negative, NaN or Inf settings fall back to the paper's tau = 0
    }
    return static_cast<float>(std::min(t, static_cast<double>(std::numeric_limits<float>::max())));
}

inline std::int16_t quantise(float g, float invScale) {
    float q = g * invScale;
    q = q > 32767.0f ? 32767.0f : (q < -32767.0f ? -32767.0f : q);
    if (!(q == q)) {
        q = 0.0f;
    }
    // round half away from zero by hand: std::lrint may be a libm call (errno), this vectorises
    return static_cast<std::int16_t>(q + (q >= 0.0f ? 0.5f : -0.5f));
}

// Builds what `request` needs and `have` lacks (a smoothed field in `have` is used, not rebuilt).
// Fractions: smoothing 0-0.25, |g| -0.55, percentile and pass 2 -0.9, hysteresis -1.
Parts ensureParts(const Volume& volume, const FeatureSettings& s, FeatureRequest request,
                  Parts have, const ProgressCallback& progress,
                  FeatureVolumes::BuildTimings* timings) {
    FeatureVolumes::BuildTimings local;
    FeatureVolumes::BuildTimings& t = timings != nullptr ? *timings : local;
    if (!request.gradient && !request.mask) {
        return have;
    }
    const bool needMag = !have.mag;
    const bool needGrad = request.gradient && !have.grad;
    const bool needMask = request.mask && !have.mask;
    if (!needMag && !needGrad && !needMask) {
        return have;
    }
    const ivec3 n = volume.dims();
    const std::size_t count = volume.voxelCount();
    const auto nx = static_cast<std::size_t>(n.x);
    const int rows = n.y * n.z;

    const bool smooth = s.sigmaMm > 0.0;
    std::vector<float> sanitised;
    if (!smooth || !have.smoothed) {
        sanitised = sanitisedFeatureInput(volume);
    }
    if (smooth && !have.smoothed) {
        const auto t0 = Clock::now();
        have.smoothed = std::make_shared<const std::vector<float>>(
            gaussianSmooth(volume, sanitised, s.sigmaMm, progress, 0.0, 0.25));
        t.smoothingMs = msSince(t0);
    }
    const ScalarFieldView view = fieldView(volume, smooth ? *have.smoothed : sanitised);
    const GradientRowKernel kernel(view, s.gradientOperator, volume.indexFromWorldLinear());

    if (needMag) {
        const auto t0 = Clock::now();
        auto mag = std::make_shared<FeatureVolumes::Magnitude>();
        detail::growZeroed(mag->values, count, progress, 0.25, "gradient magnitude");
        std::vector<float> rowMax(static_cast<std::size_t>(rows), 0.0f);
        detail::StageProgress pr(progress, "gradient magnitude", 0.25, 0.55,
                                 static_cast<std::size_t>(rows));
        tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& rg) {
            std::vector<float> g(3 * nx);
            float* gx = g.data();
            float* gy = gx + nx;
            float* gz = gy + nx;
            for (int row = rg.begin(); row != rg.end(); ++row) {
                if (pr.cancelled()) {
                    return;
                }
                kernel.computeRow(row % n.y, row / n.y, gx, gy, gz);
                float* out = mag->values.data() + nx * static_cast<std::size_t>(row);
                float m = 0.0f;
                for (std::size_t i = 0; i < nx; ++i) {
                    float v = std::sqrt(gx[i] * gx[i] + gy[i] * gy[i] + gz[i] * gz[i]);
                    v = v <= std::numeric_limits<float>::max() ? v : 0.0f;  // overflow/NaN: flat
                    out[i] = v;
                    m = std::max(m, v);
                }
                rowMax[static_cast<std::size_t>(row)] = m;
                pr.advance(1);
            }
        });
        pr.finish();
        mag->maxValue = *std::max_element(rowMax.begin(), rowMax.end());
        const double range = static_cast<double>(volume.maxValue()) - volume.minValue();
        const double eps = 1e-6 * range / volume.minSpacingMm();  // METHOD §2
        mag->epsilon =
            std::isfinite(eps) && eps > 0.0 ? static_cast<float>(std::min(eps, 1e30)) : 0.0f;
        have.mag = std::move(mag);
        t.magnitudeMs = msSince(t0);
    }

    const FeatureVolumes::Magnitude& mag = *have.mag;
    if (needGrad || needMask) {
        std::shared_ptr<FeatureVolumes::Gradient> grad;
        std::shared_ptr<FeatureVolumes::Mask> mask;
        NmsParams nms;
        float tauHigh = 0.0f;
        // The thresholds first, the big buffers after: a build superseded during the percentile
        // has fewer bytes to give back.
        float tauLow = 0.0f;
        float noiseSigma = 0.0f;
        float noiseGain = 0.0f;
        if (needMask) {
            const auto tp = Clock::now();
            reportProgress(progress, 0.55, "percentile");  // also a cancel point
            AutoTau automatic;
            if (s.tauMode == TauMode::Auto) {
                automatic = autoTau(volume, s);
                tauHigh = resolveTau(TauMode::Absolute, automatic.tauHigh, mag, progress);
                tauLow =
                    s.hysteresis
                        ? std::min(resolveTau(TauMode::Absolute, automatic.tauLow, mag, progress),
                                   tauHigh)
                        : tauHigh;
            } else {
                tauHigh = resolveTau(s.tauMode, s.tau, mag, progress);
                tauLow = s.hysteresis
                             ? std::min(resolveTau(s.tauMode, s.tauLow, mag, progress), tauHigh)
                             : tauHigh;
            }
            noiseSigma = static_cast<float>(automatic.noise.sigma);
            noiseGain = static_cast<float>(automatic.gainPerMm);
            t.percentileMs = s.tauMode == TauMode::Percentile ? msSince(tp) : 0.0;
        }
        if (needGrad) {
            grad = std::make_shared<FeatureVolumes::Gradient>();
            detail::growZeroed(grad->quantised, count, progress, 0.55,
                               needMask ? "boundary mask" : "gradient");
            grad->scale = mag.maxValue > 0.0f ? mag.maxValue / 32767.0f : 0.0f;
        }
        if (needMask) {
            mask = std::make_shared<FeatureVolumes::Mask>();
            detail::growZeroed(mask->values, count, progress, 0.55, "boundary mask");
            mask->tauAbsolute = tauHigh;
            mask->tauLowAbsolute = tauLow;
            mask->noiseSigma = noiseSigma;
            mask->noiseGain = noiseGain;
            nms.indexFromWorld = mat3(volume.indexFromWorldLinear());
            nms.tau = tauLow;
            nms.epsilon = mag.epsilon;
        }
        const auto t0 = Clock::now();
        const float invScale = grad && grad->scale > 0.0f ? 1.0f / grad->scale : 0.0f;
        std::vector<std::size_t> rowCount(static_cast<std::size_t>(rows), 0);
        detail::StageProgress pr(progress, needMask ? "boundary mask" : "gradient", 0.55, 0.9,
                                 static_cast<std::size_t>(rows));
        tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& rg) {
            std::vector<float> g(3 * nx);
            float* gx = g.data();
            float* gy = gx + nx;
            float* gz = gy + nx;
            for (int row = rg.begin(); row != rg.end(); ++row) {
                if (pr.cancelled()) {
                    return;
                }
                const int j = row % n.y;
                const int k = row / n.y;
                kernel.computeRow(j, k, gx, gy, gz);
                const std::size_t base = nx * static_cast<std::size_t>(row);
                if (grad) {
                    auto* q = grad->quantised.data() + base;
                    for (std::size_t i = 0; i < nx; ++i) {
                        q[i] = {quantise(gx[i], invScale), quantise(gy[i], invScale),
                                quantise(gz[i], invScale)};
                    }
                }
                if (mask) {
                    rowCount[static_cast<std::size_t>(row)] = nonMaximumSuppressionRow(
                        mag.values.data(), n, j, k, gx, gy, gz, nms, mask->values.data() + base);
                }
                pr.advance(1);
            }
        });
        pr.finish();
        t.vectorsAndMaskMs = msSince(t0);
        if (mask) {
            std::uint64_t total = 0;
            for (const std::size_t c : rowCount)
                total += c;
            if (s.hysteresis) {
                const auto th = Clock::now();
                total = applyHysteresis(mask->values.data(), mag.values.data(), n, tauHigh,
                                        progress, 0.9, 1.0);
                t.hysteresisMs = msSince(th);
            }
            mask->boundaryVoxels = total;
            have.mask = std::move(mask);
        }
        if (grad) {
            have.grad = std::move(grad);
        }
    }

    reportProgress(progress, 1.0, "features");
    return have;
}

}  // namespace

std::shared_ptr<const FeatureVolumes> FeatureVolumes::build(const VolumePtr& volume,
                                                            const FeatureSettings& settings,
                                                            FeatureRequest request,
                                                            const ProgressCallback& progress,
                                                            BuildTimings* timings) {
    FOCAL_CHECK(volume != nullptr, "a volume");
    const Parts p = ensureParts(*volume, settings, request, {}, progress, timings);
    return std::make_shared<const FeatureVolumes>(*volume, settings, p.mag, p.grad, p.mask);
}

FeatureVolumesPtr FeatureCache::get(const VolumePtr& volume, const FeatureSettings& settings,
                                    FeatureRequest request, const ProgressCallback& progress) {
    FOCAL_CHECK(volume != nullptr, "a volume");
    const bool any = request.gradient || request.mask;
    const std::uint64_t h = volume->contentHash();
    const SmoothKey sk{h, settings.sigmaMm};
    const GradKey gk{h, static_cast<int>(settings.gradientOperator), settings.sigmaMm};
    const MaskKey mk{h,
                     static_cast<int>(settings.gradientOperator),
                     settings.sigmaMm,
                     static_cast<int>(settings.tauMode),
                     settings.tau,
                     settings.hysteresis,
                     settings.hysteresis ? settings.tauLow : 0.0};
    const auto find = [this](auto& map, const auto& key) {
        const auto it = map.find(key);
        if (it == map.end()) {
            return decltype(it->second.first){};
        }
        it->second.second = ++m_tick;
        return it->second.first;
    };
    // Only the parts this request reads are looked up (and so only they are returned).
    Parts have;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (any) {
            have.mag = find(m_magnitudes, gk);
        }
        if (request.gradient) {
            have.grad = find(m_gradients, gk);
        }
        if (request.mask) {
            have.mask = find(m_masks, mk);
        }
        const bool complete =
            have.mag && (!request.gradient || have.grad) && (!request.mask || have.mask);
        if (any && !complete && settings.sigmaMm > 0.0) {
            have.smoothed = find(m_smoothed, sk);
        }
    }
    const Parts before = have;
    have = ensureParts(*volume, settings, request, have, progress, nullptr);
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        std::uint64_t& tick = m_tick;
        const auto store = [&tick](auto& map, const auto& key, auto& part, int& counter,
                                   std::size_t keep) {
            if (!part)
                return;
            auto [it, inserted] = map.emplace(key, std::make_pair(part, std::uint64_t{0}));
            if (inserted) {
                ++counter;
            } else {
                part = it->second.first;  // a concurrent get stored it first: share that one
            }
            it->second.second = ++tick;
            while (map.size() > keep) {
                auto oldest = map.begin();
                for (auto e = map.begin(); e != map.end(); ++e) {
                    if (e->second.second < oldest->second.second)
                        oldest = e;
                }
                map.erase(oldest);
            }
        };
        const bool builtAny = (have.smoothed != before.smoothed) || (have.mag != before.mag) ||
                              (have.grad != before.grad) || (have.mask != before.mask);
        if (have.smoothed != before.smoothed)
            store(m_smoothed, sk, have.smoothed, m_stats.smoothingBuilds, kKeepSmoothed);
        if (have.mag != before.mag)
            store(m_magnitudes, gk, have.mag, m_stats.magnitudeBuilds, kKeepPerKind);
        if (have.grad != before.grad)
            store(m_gradients, gk, have.grad, m_stats.gradientBuilds, kKeepPerKind);
        if (have.mask != before.mask)
            store(m_masks, mk, have.mask, m_stats.maskBuilds, kKeepPerKind);
        if (!builtAny)
            ++m_stats.hits;
        m_recent.erase(std::remove(m_recent.begin(), m_recent.end(), h), m_recent.end());
        m_recent.push_back(h);
        evictLocked(h);
    }
    return std::make_shared<const FeatureVolumes>(*volume, settings, have.mag, have.grad,
                                                  have.mask);
}

void FeatureCache::evictLocked(std::uint64_t keepHash) {
    while (m_recent.size() > std::max<std::size_t>(m_maxVolumes, 1)) {
        const std::uint64_t old = m_recent.front();
        m_recent.erase(m_recent.begin());
        if (old == keepHash)
            continue;
        const auto drop = [old](auto& map) {
            for (auto it = map.begin(); it != map.end();) {
                it = std::get<0>(it->first) == old ? map.erase(it) : std::next(it);
            }
        };
        drop(m_smoothed);
        drop(m_magnitudes);
        drop(m_gradients);
        drop(m_masks);
    }
}

void FeatureCache::clear() {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_smoothed.clear();
    m_magnitudes.clear();
    m_gradients.clear();
    m_masks.clear();
    m_recent.clear();
}

FeatureCache::Stats FeatureCache::stats() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_stats;
}

}  // namespace focal
