// Noise estimate (lagged in-plane pair differences, robust), the operator's noise gain (the
// smoothing and gradient code run on an impulse) and the automatic tau they give.
// METHOD §2 (tau auto); choices in noise_estimate.h and docs/FEATURES.md ("Automatic tau").
#include "renderer/features/noise_estimate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "renderer/features/gradient.h"
#include "renderer/features/smoothing.h"

namespace focal {
namespace {

constexpr double kDefaultLagMm = 2.5;
constexpr int kBlockLags = 3;  // a block is this many lags wide on each in-plane axis
constexpr std::size_t kMinBlocks = 20;
constexpr std::size_t kGradientBlocks = 256;
constexpr double kNoiseOnlyTolerance = 0.25;  // of sigma_n
constexpr double kHuLow = -150.0;
constexpr double kHuHigh = 250.0;

int lagFor(double spacingMm, double lagMm, int lagVoxels) {
    if (lagVoxels > 0) {
        return lagVoxels;
    }
    const double mm = lagMm > 0.0 ? lagMm : kDefaultLagMm;
    return std::max(2, static_cast<int>(std::ceil(mm / spacingMm - 1e-9)));
}

// The half-sample mode (Bickel): the midpoint of the densest half, halved again until three
// values are left. The flat blocks' estimates pile up at sigma_n; blocks that hold structure
// spread far above it, and are most blocks on an edge-dense image, so a median would not do.
double halfSampleMode(std::vector<double> x) {
    std::sort(x.begin(), x.end());
    std::size_t lo = 0;
    std::size_t n = x.size();
    while (n > 3) {
        const std::size_t half = (n + 1) / 2;
        std::size_t best = lo;
        double width = std::numeric_limits<double>::infinity();
        for (std::size_t i = lo; i + half <= lo + n; ++i) {
            const double w = x[i + half - 1] - x[i];
            if (w < width) {
                width = w;
                best = i;
            }
        }
        lo = best;
        n = half;
    }
    double sum = 0.0;
    for (std::size_t i = lo; i < lo + n; ++i) {
        sum += x[i];
    }
    return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

// One estimate per block of kBlockLags lags square in one slice whose voxels are all in range:
// sqrt(mean of (f(x) - f(x + lag))^2 / 2) over the pairs inside it, along i and along j.
struct Block {
    int i0 = 0;
    int j0 = 0;
    int k = 0;
    double sigma = 0.0;
};

std::vector<Block> flatBlocks(const Volume& v, int lagX, int lagY, double lo, double hi,
                              bool open) {
    const ivec3 n = v.dims();
    const int wx = kBlockLags * lagX;
    const int wy = kBlockLags * lagY;
    const auto inRange = [lo, hi, open](float x) {
        return open ? (x > lo && x < hi) : (x >= lo && x <= hi);
    };
    std::vector<Block> out;
    for (int k = 0; k < n.z; ++k) {
        for (int bj = 0; bj + wy <= n.y; bj += wy) {
            for (int bi = 0; bi + wx <= n.x; bi += wx) {
                bool flatTissue = true;
                for (int j = bj; j < bj + wy && flatTissue; ++j) {
                    for (int i = bi; i < bi + wx; ++i) {
                        if (!inRange(v.value(i, j, k))) {
                            flatTissue = false;
                            break;
                        }
                    }
                }
                if (!flatTissue) {
                    continue;
                }
                double sum = 0.0;
                std::size_t pairs = 0;
                for (int j = bj; j < bj + wy; ++j) {
                    for (int i = bi; i < bi + wx; ++i) {
                        const double a = static_cast<double>(v.value(i, j, k));
                        if (i + lagX < bi + wx) {
                            const double d = a - static_cast<double>(v.value(i + lagX, j, k));
                            sum += d * d;
                            ++pairs;
                        }
                        if (j + lagY < bj + wy) {
                            const double d = a - static_cast<double>(v.value(i, j + lagY, k));
                            sum += d * d;
                            ++pairs;
                        }
                    }
                }
                out.push_back(Block{bi, bj, k, std::sqrt(sum / static_cast<double>(pairs) / 2.0)});
            }
        }
    }
    return out;
}

NoiseEstimate fromBlocks(const std::vector<Block>& blocks) {
    NoiseEstimate e;
    if (blocks.size() < kMinBlocks) {
        return e;
    }
    std::vector<double> sigmas(blocks.size());
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        sigmas[b] = blocks[b].sigma;
    }
    const double mode = halfSampleMode(sigmas);
    e.sigma = std::isfinite(mode) ? mode : 0.0;
    e.blocks = blocks.size();
    return e;
}

// The flat-tissue blocks of `volume` and the estimate they give.
NoiseEstimate estimateWithBlocks(const Volume& volume, double lagMm, int lagVoxels,
                                 std::vector<Block>& blocks) {
    const dvec3 s = volume.spacingMm();
    const int lagX = lagFor(s.x, lagMm, lagVoxels);
    const int lagY = lagFor(s.y, lagMm, lagVoxels);
    NoiseEstimate e;
    if (volume.info().valueUnit == "HU") {
        blocks = flatBlocks(volume, lagX, lagY, kHuLow, kHuHigh, false);
        e = fromBlocks(blocks);
    }
    if (e.blocks < kMinBlocks) {
        // Not CT in HU, or too little soft tissue: every value strictly inside the volume's
        // range, which still leaves out clipped and padded voxels.
        blocks = flatBlocks(volume, lagX, lagY, volume.minValue(), volume.maxValue(), true);
        e = fromBlocks(blocks);
    }
    e.lagVoxelsX = lagX;
    e.lagVoxelsY = lagY;
    return e;
}

// RMS |g| of the image's own noise after the smoothing and the operator: the half-sample mode over
// the noise-only blocks (own estimate within 25 % of sigma_n) of the RMS |g| at their voxels (the
// mode, as blocks beside an edge pick up its |g| at their rims). Each is
// computed by the smoothing and gradient code on a crop around the block, with margins so wide that
// the values are those of the whole volume's field; at most kGradientBlocks blocks, evenly spread
// over the list, keep it cheap.
double measuredNoiseGradient(const Volume& volume, const FeatureSettings& settings,
                             const NoiseEstimate& e, const std::vector<Block>& blocks) {
    if (e.blocks < kMinBlocks) {
        return 0.0;
    }
    const ivec3 n = volume.dims();
    const dvec3 s = volume.spacingMm();
    ivec3 margin;
    for (int a = 0; a < 3; ++a) {
        const double sigmaVoxels = settings.sigmaMm > 0.0 ? settings.sigmaMm / s[a] : 0.0;
        margin[a] = static_cast<int>(gaussianKernel(sigmaVoxels).size() / 2) + 2;
    }
    const int wx = kBlockLags * e.lagVoxelsX;
    const int wy = kBlockLags * e.lagVoxelsY;
    // Most blocks in the tissue range hold structure (the estimate is their mode, not their
    // median): only those whose own estimate lies near sigma_n are taken as noise alone.
    std::vector<const Block*> noiseOnly;
    for (const Block& blk : blocks) {
        if (std::abs(blk.sigma - e.sigma) <= kNoiseOnlyTolerance * e.sigma) {
            noiseOnly.push_back(&blk);
        }
    }
    const std::size_t step = std::max<std::size_t>(1, noiseOnly.size() / kGradientBlocks);
    std::vector<double> rms;
    std::vector<float> row;
    for (std::size_t b = step / 2; b < noiseOnly.size(); b += step) {
        const Block& blk = *noiseOnly[b];
        const ivec3 lo = glm::max(ivec3(blk.i0, blk.j0, blk.k) - margin, ivec3(0));
        const ivec3 hi = glm::min(ivec3(blk.i0 + wx, blk.j0 + wy, blk.k + 1) + margin, n);
        VolumeGeometry g = volume.geometry();
        g.dims = hi - lo;
        std::vector<float> crop(static_cast<std::size_t>(g.dims.x) *
                                static_cast<std::size_t>(g.dims.y) *
                                static_cast<std::size_t>(g.dims.z));
        std::size_t at = 0;
        for (int k = lo.z; k < hi.z; ++k) {
            for (int j = lo.y; j < hi.y; ++j) {
                for (int i = lo.x; i < hi.x; ++i) {
                    crop[at++] = volume.value(i, j, k);
                }
            }
        }
        const VolumePtr probe = Volume::fromFloat(g, crop);
        const std::vector<float> field =
            settings.sigmaMm > 0.0 ? gaussianSmooth(*probe, {}, settings.sigmaMm) : crop;
        const GradientRowKernel kernel(fieldView(*probe, field), settings.gradientOperator,
                                       probe->indexFromWorldLinear());
        row.assign(3 * static_cast<std::size_t>(g.dims.x), 0.0f);
        float* gx = row.data();
        float* gy = gx + g.dims.x;
        float* gz = gy + g.dims.x;
        double sum = 0.0;
        for (int j = blk.j0; j < blk.j0 + wy; ++j) {
            kernel.computeRow(j - lo.y, blk.k - lo.z, gx, gy, gz);
            for (int i = blk.i0; i < blk.i0 + wx; ++i) {
                const auto c = static_cast<std::size_t>(i - lo.x);
                sum += static_cast<double>(gx[c]) * gx[c] + static_cast<double>(gy[c]) * gy[c] +
                       static_cast<double>(gz[c]) * gz[c];
            }
        }
        const double value = std::sqrt(sum / static_cast<double>(wx * wy));
        if (std::isfinite(value)) {
            rms.push_back(value);
        }
    }
    if (rms.empty()) {
        return 0.0;
    }
    return halfSampleMode(rms);
}

}  // namespace

NoiseEstimate estimateNoise(const Volume& volume, double lagMm, int lagVoxels) {
    std::vector<Block> blocks;
    return estimateWithBlocks(volume, lagMm, lagVoxels, blocks);
}

double operatorNoiseGain(const Volume& volume, GradientOperator op, double sigmaMm) {
    const dvec3 s = volume.spacingMm();
    VolumeGeometry g = volume.geometry();
    // Wide enough that neither the smoothing nor the gradient of the impulse meets a border.
    for (int a = 0; a < 3; ++a) {
        const double sigmaVoxels = sigmaMm > 0.0 ? sigmaMm / s[a] : 0.0;
        const int radius = static_cast<int>(gaussianKernel(sigmaVoxels).size() / 2);
        g.dims[a] = 2 * radius + 5;
    }
    g.originMm = dvec3(0.0);
    const std::size_t count = static_cast<std::size_t>(g.dims.x) *
                              static_cast<std::size_t>(g.dims.y) *
                              static_cast<std::size_t>(g.dims.z);
    std::vector<float> impulse(count, 0.0f);
    const ivec3 c = g.dims / 2;
    impulse[static_cast<std::size_t>(c.x) +
            static_cast<std::size_t>(g.dims.x) *
                (static_cast<std::size_t>(c.y) +
                 static_cast<std::size_t>(g.dims.y) * static_cast<std::size_t>(c.z))] = 1.0f;
    const VolumePtr probe = Volume::fromFloat(g, impulse);
    const std::vector<float> field = sigmaMm > 0.0 ? gaussianSmooth(*probe, {}, sigmaMm) : impulse;
    const GradientRowKernel kernel(fieldView(*probe, field), op, probe->indexFromWorldLinear());
    std::vector<float> row(3 * static_cast<std::size_t>(g.dims.x));
    float* gx = row.data();
    float* gy = gx + g.dims.x;
    float* gz = gy + g.dims.x;
    double sum = 0.0;
    for (int k = 0; k < g.dims.z; ++k) {
        for (int j = 0; j < g.dims.y; ++j) {
            kernel.computeRow(j, k, gx, gy, gz);
            for (int i = 0; i < g.dims.x; ++i) {
                sum += static_cast<double>(gx[i]) * gx[i] + static_cast<double>(gy[i]) * gy[i] +
                       static_cast<double>(gz[i]) * gz[i];
            }
        }
    }
    return std::sqrt(sum);
}

AutoTau autoTau(const Volume& volume, const FeatureSettings& settings) {
    AutoTau a;
    std::vector<Block> blocks;
    a.noise = estimateWithBlocks(volume, 0.0, 0, blocks);
    a.whiteGainPerMm = operatorNoiseGain(volume, settings.gradientOperator, settings.sigmaMm);
    a.noiseGradient = measuredNoiseGradient(volume, settings, a.noise, blocks);
    a.gainPerMm = a.noise.sigma > 0.0 ? a.noiseGradient / a.noise.sigma : 0.0;
    const double k = settings.tau > 0.0 && std::isfinite(settings.tau) ? settings.tau : kAutoTauK;
    const double kLow =
        settings.tauLow > 0.0 && std::isfinite(settings.tauLow) ? settings.tauLow : kAutoTauLowK;
    const double unit = a.noiseGradient;
    a.tauHigh = std::isfinite(k * unit) ? k * unit : 0.0;
    a.tauLow = settings.hysteresis ? std::min(kLow * unit, a.tauHigh) : a.tauHigh;
    if (!std::isfinite(a.tauLow)) {
        a.tauLow = 0.0;
    }
    return a;
}

}  // namespace focal
