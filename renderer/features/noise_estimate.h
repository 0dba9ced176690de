// The automatic boundary threshold: a robust estimate of the image noise sigma_n, the noise gain
// of the gradient operator at a smoothing scale, and tau = k * sigma_n * gain (METHOD §2, tau
// auto). Choices (docs/FEATURES.md, "Automatic tau"): in-plane voxel pairs >= 3 mm apart, soft
// tissue only.
#pragma once

#include <cstdint>

#include "renderer/core/volume.h"
#include "renderer/features/feature_volumes.h"

namespace focal {

// The default multiples of the noise of |g| (tau = k * sigma_n * gain) when FeatureSettings::tau
// (or tauLow) is 0 in TauMode::Auto; chosen on the phantom with white and correlated noise
// (docs/FEATURES.md, "Automatic tau").
inline constexpr double kAutoTauK = 4.0;
inline constexpr double kAutoTauLowK = 2.0;

struct NoiseEstimate {
    double sigma = 0.0;        // noise standard deviation, value units (HU for CT); 0 if unknown
    std::uint64_t blocks = 0;  // flat-tissue blocks the estimate rests on
    int lagVoxelsX = 0;        // pair distance along i and j, voxels
    int lagVoxelsY = 0;
};

// sigma_n from the differences of voxel pairs a fixed in-plane distance (lag) apart, pooled per
// block of 3 x 3 lags in one slice whose voxels are all in the flat-tissue range: for HU volumes
// [-150, 250] HU (fat to enhanced soft tissue: no air, lung, clipped -1024, padding such as -1500
// or -2000, no bone), else the open interval (min, max) of the volume. var(f(x) - f(x + lag)) =
// 2 sigma_n^2 (1 - rho(lag)): a lag beyond the correlation length of the reconstruction kernel
// (>= 2.5 mm and >= 2 voxels) measures sigma_n itself where adjacent voxels (the white-noise
// assumption) would not. sigma_n is the half-sample mode of the block estimates: blocks across an
// edge or a texture lie above it. Serial, so the same for any thread count. `lagMm` <= 0 uses the
// default; `lagVoxels` > 0 fixes the lag (1: the white-noise estimator the tests compare with).
NoiseEstimate estimateNoise(const Volume& volume, double lagMm = 0.0, int lagVoxels = 0);

// RMS |g| (value/mm) that white noise of unit variance gives after the Gaussian pre-smoothing at
// sigmaMm and the operator, in the world frame of `volume` (spacing, direction): the root of the
// sum of the squared impulse responses of the three world components, computed by running the
// smoothing and the gradient code on an impulse.
double operatorNoiseGain(const Volume& volume, GradientOperator op, double sigmaMm);

// tau (and the hysteresis low tau) that TauMode::Auto gives for `settings` on `volume`. CT noise
// is correlated by the reconstruction kernel, so the gain of the operator on it is not the white
// gain: smoothing removes less of it. The gain used is measured on the image's own noise: the RMS
// |g| (smoothing and operator as set) over up to 256 of the estimate's blocks that hold noise
// alone (their own estimate within 25 % of sigma_n; the half-sample mode), divided by sigma_n. tau
// = k * sigma_n * gain = k * that RMS |g|. Host-side and serial: the GL feature builder can take
// the same tau.
struct AutoTau {
    NoiseEstimate noise;
    double whiteGainPerMm = 0.0;  // operatorNoiseGain: what white noise of sigma_n would give
    double noiseGradient = 0.0;   // measured RMS |g| of the noise, value/mm
    double gainPerMm = 0.0;       // noiseGradient / sigma_n
    double tauHigh = 0.0;         // value/mm
    double tauLow = 0.0;          // value/mm (== tauHigh without hysteresis)
};
AutoTau autoTau(const Volume& volume, const FeatureSettings& settings);

}  // namespace focal
