// Separable Gaussian pre-smoothing of a volume for feature extraction (gradient, mask, silhouette).
// METHOD §2: scale sigma in mm, per-axis sigma_i = sigma / s_i voxels, 0 = off.
// Choices: kernel radius ceil(3 sigma_i), weights normalised to sum 1, clamp-to-edge borders, axes
// with sigma_i < 0.05 voxel are left alone; non-finite inputs are replaced first (see
// featureInput).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "renderer/core/progress.h"
#include "renderer/core/volume.h"

namespace focal {

// Normalised 1-D Gaussian taps for sigma in voxels: size 2r + 1, r = ceil(3 sigma); {1} when tiny.
std::vector<float> gaussianKernel(double sigmaVoxels);

// The field feature extraction reads: a float copy of the volume with non-finite voxels replaced
// (NaN -> min, +Inf -> max, -Inf -> min of the finite values) and values clamped to +-1e18, or an
// empty vector when the voxels can be read directly (int16, or float that is already clean).
std::vector<float> sanitisedFeatureInput(const Volume& volume);

// Smooths `input` (float, or the volume's voxels when input is empty) with sigmaMm; returns the
// smoothed float field. Parallel (TBB) and deterministic; progress fraction runs over [f0, f1].
std::vector<float> gaussianSmooth(const Volume& volume, const std::vector<float>& input,
                                  double sigmaMm, const ProgressCallback& progress = {},
                                  double f0 = 0.0, double f1 = 1.0);

namespace detail {

// Progress and cancellation for a parallel stage: workers call advance() (thread-safe); the user's
// callback is called serialised (try-lock), from whichever thread gets there, once 5 ms have
// passed or 1/1024 of the stage's units were done since the last call: a stale build is told to
// stop within a millisecond or two of work (a liver pass is ~1-3 s), and at least every 1/64 of a
// pass however the time goes. A false return sets cancelled(); workers stop at their next check
// and finish() throws Cancelled, so no exception crosses a TBB task boundary.
class StageProgress {
public:
    StageProgress(const ProgressCallback& callback, std::string stage, double f0, double f1,
                  std::size_t totalUnits);
    bool cancelled() const { return m_cancelled.load(std::memory_order_relaxed); }
    void advance(std::size_t units);
    void finish();  // throws Cancelled when cancelled, else reports the stage's end fraction

private:
    const ProgressCallback& m_callback;
    std::string m_stage;
    double m_f0;
    double m_f1;
    std::size_t m_total;
    std::size_t m_step;  // units between two calls at most (1/1024 of the total)
    std::atomic<std::size_t> m_done{0};
    std::atomic<std::size_t> m_nextCall;
    std::atomic<bool> m_cancelled{false};
    std::atomic<std::int64_t> m_lastNs{0};
    std::mutex m_callMutex;
    double m_reported = 0.0;  // guarded by m_callMutex
    std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now();
};

// Resizes `v` (empty) to `count` value-initialised elements in 64 steps, asking `progress` (which
// may throw Cancelled) between them: zeroing and first touching a CT-sized buffer (125 MB of |g|
// on the liver) is tens of milliseconds that a newer request would otherwise wait for.
template <typename T>
void growZeroed(std::vector<T>& v, std::size_t count, const ProgressCallback& progress,
                double fraction, const std::string& stage) {
    v.reserve(count);
    const std::size_t chunk = std::max<std::size_t>((count + 63) / 64, 1);
    while (v.size() < count) {
        reportProgress(progress, fraction, stage);
        v.resize(std::min(count, v.size() + chunk));
    }
}

}  // namespace detail
}  // namespace focal
