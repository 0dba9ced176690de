// Separable Gaussian pre-smoothing for feature extraction, and the feature stage's progress helper.
// METHOD §2: sigma in mm, per-axis sigma / s_i voxels, 0 = off; only gradient/mask/silhouette see
// it. Choices: radius ceil(3 sigma_i), normalised taps (summed in double), clamp-to-edge; fixed
// order.
#include "renderer/features/smoothing.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace focal {

namespace detail {

StageProgress::StageProgress(const ProgressCallback& callback, std::string stage, double f0,
                             double f1, std::size_t totalUnits)
    : m_callback(callback),
      m_stage(std::move(stage)),
      m_f0(f0),
      m_f1(f1),
      m_total(std::max<std::size_t>(totalUnits, 1)),
      m_step(std::max<std::size_t>(m_total / 1024, 1)),
      m_nextCall(m_step) {
    if (m_callback && !m_callback(m_f0, m_stage)) {
        m_cancelled.store(true);
    }
}

void StageProgress::advance(std::size_t units) {
    const std::size_t done = m_done.fetch_add(units, std::memory_order_relaxed) + units;
    if (!m_callback || cancelled()) {
        return;
    }
    const auto nowNs = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::steady_clock::now() - m_start)
                           .count();
    if (done < m_nextCall.load(std::memory_order_relaxed) &&
        nowNs - m_lastNs.load(std::memory_order_relaxed) < 5'000'000) {
        return;
    }
    // A worker that finds the lock taken skips: the holder is asking the callback right now.
    std::unique_lock<std::mutex> lock(m_callMutex, std::try_to_lock);
    if (!lock.owns_lock()) {
        return;
    }
    m_lastNs.store(nowNs, std::memory_order_relaxed);
    m_nextCall.store(std::max(done, m_done.load(std::memory_order_relaxed)) + m_step,
                     std::memory_order_relaxed);
    // re-read under the lock and never report less than before: fractions stay monotone
    const std::size_t now = std::max(done, m_done.load(std::memory_order_relaxed));
    const double frac = std::min(1.0, static_cast<double>(now) / static_cast<double>(m_total));
    m_reported = std::max(m_reported, m_f0 + (m_f1 - m_f0) * frac);
    if (!m_callback(m_reported, m_stage)) {
        m_cancelled.store(true);
    }
}

void StageProgress::finish() {
    if (cancelled()) {
        throw Cancelled();
    }
    reportProgress(m_callback, m_f1, m_stage);
}

}  // namespace detail

std::vector<float> gaussianKernel(double sigmaVoxels) {
    if (!(sigmaVoxels >= 0.05) || !std::isfinite(sigmaVoxels)) {
        return {1.0f};
    }
    const int r = static_cast<int>(std::ceil(3.0 * std::min(sigmaVoxels, 1e4)));
    std::vector<double> w(static_cast<std::size_t>(2 * r + 1));
    double sum = 0.0;
    for (int k = -r; k <= r; ++k) {
        const double v = std::exp(-0.5 * k * k / (sigmaVoxels * sigmaVoxels));
        w[static_cast<std::size_t>(k + r)] = v;
        sum += v;
    }
    std::vector<float> out(w.size());
    for (std::size_t n = 0; n < w.size(); ++n) {
        out[n] = static_cast<float>(w[n] / sum);
    }
    return out;
}

std::vector<float> sanitisedFeatureInput(const Volume& volume) {
    if (volume.voxelType() == VoxelType::Int16) {
        return {};
    }
    constexpr float kLimit = 1e18f;
    const std::vector<float>& v = volume.floatVoxels();
    bool clean = true;
    for (const float x : v) {
        clean = clean && (x >= -kLimit && x <= kLimit);  // false for NaN and Inf too
    }
    if (clean) {
        return {};
    }
    const float lo = std::clamp(volume.minValue(), -kLimit, kLimit);
    const float hi = std::clamp(volume.maxValue(), -kLimit, kLimit);
    std::vector<float> out(v.size());
    for (std::size_t n = 0; n < v.size(); ++n) {
        const float x = v[n];
        out[n] = std::isnan(x) ? lo : std::clamp(x, lo, hi);
    }
    return out;
}

namespace {

template <typename T>
void passX(const T* in, float* out, ivec3 n, const std::vector<float>& w,
           detail::StageProgress& pr) {
    const int r = static_cast<int>(w.size() / 2);
    const auto nx = static_cast<std::size_t>(n.x);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, n.y * n.z, 16), [&](const tbb::blocked_range<int>& rg) {
            if (pr.cancelled()) {
                return;
            }
            std::vector<float> pad(nx + 2 * static_cast<std::size_t>(r));
            for (int row = rg.begin(); row != rg.end(); ++row) {
                if (pr.cancelled()) {
                    return;
                }
                pr.advance(1);  // per row: the cancel poll must not wait for a whole chunk
                const T* src = in + nx * static_cast<std::size_t>(row);
                float* dst = out + nx * static_cast<std::size_t>(row);
                for (int i = -r; i < n.x + r; ++i) {
                    pad[static_cast<std::size_t>(i + r)] =
                        static_cast<float>(src[std::clamp(i, 0, n.x - 1)]);
                }
                std::fill(dst, dst + nx, 0.0f);
                for (std::size_t t = 0; t < w.size(); ++t) {
                    const float wt = w[t];
                    const float* p = pad.data() + t;
                    for (std::size_t i = 0; i < nx; ++i) {
                        dst[i] += wt * p[i];
                    }
                }
            }
        });
}

// axis 1 (y) or 2 (z): out row (j, k) = sum_t w_t * in row (j + t - r, k) or (j, k + t - r)
template <typename T>
void passYZ(const T* in, float* out, ivec3 n, int axis, const std::vector<float>& w,
            detail::StageProgress& pr) {
    const int r = static_cast<int>(w.size() / 2);
    const auto nx = static_cast<std::size_t>(n.x);
    const int len = axis == 1 ? n.y : n.z;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, n.y * n.z, 16), [&](const tbb::blocked_range<int>& rg) {
            if (pr.cancelled()) {
                return;
            }
            for (int row = rg.begin(); row != rg.end(); ++row) {
                if (pr.cancelled()) {
                    return;
                }
                pr.advance(1);  // per row: the cancel poll must not wait for a whole chunk
                const int j = row % n.y;
                const int k = row / n.y;
                float* dst = out + nx * static_cast<std::size_t>(row);
                std::fill(dst, dst + nx, 0.0f);
                for (int t = 0; t < static_cast<int>(w.size()); ++t) {
                    const int c = std::clamp((axis == 1 ? j : k) + t - r, 0, len - 1);
                    const int srcRow = axis == 1 ? c + n.y * k : j + n.y * c;
                    const T* src = in + nx * static_cast<std::size_t>(srcRow);
                    const float wt = w[static_cast<std::size_t>(t)];
                    for (std::size_t i = 0; i < nx; ++i) {
                        dst[i] += wt * static_cast<float>(src[i]);
                    }
                }
            }
        });
}

template <typename T>
void runPass(const T* in, float* out, ivec3 n, int axis, const std::vector<float>& w,
             detail::StageProgress& pr) {
    if (axis == 0) {
        passX(in, out, n, w, pr);
    } else {
        passYZ(in, out, n, axis, w, pr);
    }
}

}  // namespace

std::vector<float> gaussianSmooth(const Volume& volume, const std::vector<float>& input,
                                  double sigmaMm, const ProgressCallback& progress, double f0,
                                  double f1) {
    const ivec3 n = volume.dims();
    const dvec3 s = volume.spacingMm();
    std::vector<float> kernels[3];
    int passes = 0;
    for (int a = 0; a < 3; ++a) {
        kernels[a] = gaussianKernel(sigmaMm > 0.0 ? sigmaMm / s[a] : 0.0);
        passes += kernels[a].size() > 1 ? 1 : 0;
    }
    const std::size_t count = volume.voxelCount();
    const std::size_t rows = static_cast<std::size_t>(n.y) * static_cast<std::size_t>(n.z);
    detail::StageProgress pr(progress, "smoothing", f0, f1,
                             rows * static_cast<std::size_t>(std::max(passes, 1)));
    // Both buffers before the first pass, so the fractions reported while they grow stay at f0.
    std::vector<float> a;
    detail::growZeroed(a, count, progress, f0, "smoothing");
    std::vector<float> b;
    if (passes > 1) {
        detail::growZeroed(b, count, progress, f0, "smoothing");
    }
    bool first = true;
    for (int axis = 0; axis < 3; ++axis) {
        const std::vector<float>& w = kernels[axis];
        if (w.size() <= 1) {
            continue;
        }
        if (first) {
            if (!input.empty()) {
                runPass(input.data(), a.data(), n, axis, w, pr);
            } else if (volume.voxelType() == VoxelType::Int16) {
                runPass(volume.int16Voxels().data(), a.data(), n, axis, w, pr);
            } else {
                runPass(volume.floatVoxels().data(), a.data(), n, axis, w, pr);
            }
            first = false;
        } else {
            runPass(a.data(), b.data(), n, axis, w, pr);
            a.swap(b);
        }
        if (pr.cancelled()) {
            break;
        }
    }
    if (first) {  // every axis below the smallest useful sigma: a plain float copy
        for (std::size_t v = 0; v < count; ++v) {
            a[v] = !input.empty() ? input[v] : volume.valueAt(v);
        }
    }
    pr.finish();
    return a;
}

}  // namespace focal
