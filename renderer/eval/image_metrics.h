// Error metrics between two images (METHOD §4): RMSE and max |error| on premultiplied RGBA over
// the covered pixels (either alpha > 1/255), PSNR, SSIM (Gaussian 11x11, sigma 1.5, K1 0.01,
// K2 0.03, range 1, per channel, mean), alpha error, and signed difference images.
#pragma once

#include <cstddef>
#include <optional>

#include "renderer/core/image.h"

namespace focal {

inline constexpr float kCoverageAlpha = 1.0f / 255.0f;

struct ImageMetrics {
    std::size_t coveredPixels = 0;  // pixels where either image has alpha > 1/255
    std::size_t totalPixels = 0;
    double rmse = 0.0;    // sqrt(mean over covered pixels and the 4 RGBA channels of (a - b)^2)
    double maxAbs = 0.0;  // max over covered pixels and the 4 channels of |a - b|
    // 10 log10(1 / rmse^2) dB (data range 1); +inf when rmse == 0 (writers print it as null).
    double psnrDb = 0.0;
    // SSIM variant: per RGBA channel the SSIM map of Wang et al. with an 11x11 Gaussian window
    // (sigma 1.5, weights normalised to sum 1), population (weighted) statistics, C1 = (0.01)^2,
    // C2 = (0.03)^2, evaluated at every pixel whose whole window lies inside the image ("valid",
    // as MATLAB's ssim and scikit-image crop); `ssim` is the mean of that map over the valid
    // pixels that are covered (all valid pixels when none is covered), averaged over the 4
    // channels; `ssimFull` over all valid pixels. Empty when the image is smaller than 11x11.
    std::optional<double> ssim;
    std::optional<double> ssimFull;
    double alphaRmse = 0.0;  // the alpha channel alone, over the covered pixels
    double alphaMaxAbs = 0.0;
};

// Throws std::invalid_argument when the sizes differ. Non-finite pixel values count as an
// error of 1 in that channel (so a NaN never hides in a mean).
ImageMetrics compareImages(const Image& a, const Image& b);

// SSIM as described in ImageMetrics over all valid pixels (nullopt below 11x11), for tests.
std::optional<double> ssimFull(const Image& a, const Image& b);

// a - b per channel, alpha included (may be negative; for PFM output and further analysis).
Image signedDifference(const Image& a, const Image& b);
// A viewable difference: d = mean of (a - b) over r, g, b, alpha channels times gain; positive
// d red, negative blue, |d| clamped to 1; opaque (alpha 1, premultiplied).
Image differenceVisual(const Image& a, const Image& b, float gain = 1.0f);

}  // namespace focal
