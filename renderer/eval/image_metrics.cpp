// METHOD §4 error metrics: covered-pixel RMSE / max / alpha error, PSNR, and the SSIM variant
// documented in image_metrics.h, all accumulated in double in a fixed order (deterministic).
// Choices: non-finite values count as an error of 1 and as 0 inside SSIM; SSIM needs 11x11.
#include "renderer/eval/image_metrics.h"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace focal {

namespace {

constexpr int kRadius = 5;  // 11 x 11 window
constexpr double kSigma = 1.5;
constexpr double kC1 = 0.01 * 0.01;
constexpr double kC2 = 0.03 * 0.03;

void requireSameSize(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height()) {
        throw std::invalid_argument("image metrics: sizes differ (" + std::to_string(a.width()) +
                                    "x" + std::to_string(a.height()) + " vs " +
                                    std::to_string(b.width()) + "x" + std::to_string(b.height()) +
                                    ")");
    }
}

bool covered(const vec4& p) {
    return !std::isfinite(p.w) || p.w > kCoverageAlpha;
}

double channelError(float a, float b) {
    if (!std::isfinite(a) || !std::isfinite(b)) {
        return 1.0;
    }
    return static_cast<double>(a) - static_cast<double>(b);
}

std::array<double, 2 * kRadius + 1> gaussian() {
    std::array<double, 2 * kRadius + 1> g{};
    double sum = 0.0;
    for (int k = -kRadius; k <= kRadius; ++k) {
        g[static_cast<std::size_t>(k + kRadius)] =
            std::exp(-static_cast<double>(k * k) / (2.0 * kSigma * kSigma));
        sum += g[static_cast<std::size_t>(k + kRadius)];
    }
    for (double& w : g) {
        w /= sum;
    }
    return g;
}

// 'valid' separable Gaussian filter of a w x h plane: output (w - 10) x (h - 10).
std::vector<double> filterValid(const std::vector<double>& in, int w, int h) {
    static const auto g = gaussian();
    const int ow = w - 2 * kRadius;
    const int oh = h - 2 * kRadius;
    std::vector<double> tmp(static_cast<std::size_t>(ow) * static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < ow; ++x) {
            double s = 0.0;
            for (int k = 0; k <= 2 * kRadius; ++k) {
                s += g[static_cast<std::size_t>(k)] *
                     in[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                        static_cast<std::size_t>(x + k)];
            }
            tmp[static_cast<std::size_t>(y) * static_cast<std::size_t>(ow) +
                static_cast<std::size_t>(x)] = s;
        }
    }
    std::vector<double> out(static_cast<std::size_t>(ow) * static_cast<std::size_t>(oh));
    for (int y = 0; y < oh; ++y) {
        for (int x = 0; x < ow; ++x) {
            double s = 0.0;
            for (int k = 0; k <= 2 * kRadius; ++k) {
                s += g[static_cast<std::size_t>(k)] *
                     tmp[static_cast<std::size_t>(y + k) * static_cast<std::size_t>(ow) +
                         static_cast<std::size_t>(x)];
            }
            out[static_cast<std::size_t>(y) * static_cast<std::size_t>(ow) +
                static_cast<std::size_t>(x)] = s;
        }
    }
    return out;
}

// Mean SSIM over the valid pixels, per channel then averaged over the 4 channels: .first over
// the valid pixels that are covered (all valid pixels when none is), .second over all of them.
std::pair<double, double> ssimImpl(const Image& a, const Image& b) {
    const int w = a.width();
    const int h = a.height();
    const std::size_t n = a.pixelCount();
    const int ow = w - 2 * kRadius;
    const int oh = h - 2 * kRadius;
    std::vector<char> mask(static_cast<std::size_t>(ow) * static_cast<std::size_t>(oh), 0);
    bool any = false;
    for (int y = 0; y < oh; ++y) {
        for (int x = 0; x < ow; ++x) {
            const bool c =
                covered(a.at(x + kRadius, y + kRadius)) || covered(b.at(x + kRadius, y + kRadius));
            mask[static_cast<std::size_t>(y) * static_cast<std::size_t>(ow) +
                 static_cast<std::size_t>(x)] = c ? 1 : 0;
            any = any || c;
        }
    }
    double totalCovered = 0.0;
    double totalAll = 0.0;
    std::vector<double> x(n), y(n), xx(n), yy(n), xy(n);
    for (int c = 0; c < 4; ++c) {
        for (std::size_t i = 0; i < n; ++i) {
            const float fa = a.pixels()[i][c];
            const float fb = b.pixels()[i][c];
            const double va = std::isfinite(fa) ? static_cast<double>(fa) : 0.0;
            const double vb = std::isfinite(fb) ? static_cast<double>(fb) : 0.0;
            x[i] = va;
            y[i] = vb;
            xx[i] = va * va;
            yy[i] = vb * vb;
            xy[i] = va * vb;
        }
        const auto mx = filterValid(x, w, h);
        const auto my = filterValid(y, w, h);
        const auto mxx = filterValid(xx, w, h);
        const auto myy = filterValid(yy, w, h);
        const auto mxy = filterValid(xy, w, h);
        double sumCovered = 0.0;
        double sumAll = 0.0;
        std::size_t countCovered = 0;
        for (std::size_t i = 0; i < mx.size(); ++i) {
            const double sx = mxx[i] - mx[i] * mx[i];
            const double sy = myy[i] - my[i] * my[i];
            const double sxy = mxy[i] - mx[i] * my[i];
            const double num = (2.0 * mx[i] * my[i] + kC1) * (2.0 * sxy + kC2);
            const double den = (mx[i] * mx[i] + my[i] * my[i] + kC1) * (sx + sy + kC2);
            const double v = num / den;
            sumAll += v;
            if (mask[i]) {
                sumCovered += v;
                ++countCovered;
            }
        }
        const double meanAll = sumAll / static_cast<double>(mx.size());
        totalAll += meanAll;
        totalCovered += any ? sumCovered / static_cast<double>(countCovered) : meanAll;
    }
    return {totalCovered / 4.0, totalAll / 4.0};
}

}  // namespace

std::optional<double> ssimFull(const Image& a, const Image& b) {
    requireSameSize(a, b);
    if (a.width() < 2 * kRadius + 1 || a.height() < 2 * kRadius + 1) {
        return std::nullopt;
    }
    return ssimImpl(a, b).second;
}

ImageMetrics compareImages(const Image& a, const Image& b) {
    requireSameSize(a, b);
    ImageMetrics m;
    m.totalPixels = a.pixelCount();
    double sum2 = 0.0;
    double alphaSum2 = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        const vec4& pa = a.pixels()[i];
        const vec4& pb = b.pixels()[i];
        if (!covered(pa) && !covered(pb)) {
            continue;
        }
        ++m.coveredPixels;
        for (int c = 0; c < 4; ++c) {
            const double e = channelError(pa[c], pb[c]);
            sum2 += e * e;
            m.maxAbs = std::max(m.maxAbs, std::abs(e));
            if (c == 3) {
                alphaSum2 += e * e;
                m.alphaMaxAbs = std::max(m.alphaMaxAbs, std::abs(e));
            }
        }
    }
    if (m.coveredPixels > 0) {
        const auto n = static_cast<double>(m.coveredPixels);
        m.rmse = std::sqrt(sum2 / (4.0 * n));
        m.alphaRmse = std::sqrt(alphaSum2 / n);
    }
    m.psnrDb = m.rmse > 0.0 ? -20.0 * std::log10(m.rmse) : std::numeric_limits<double>::infinity();
    if (a.width() >= 2 * kRadius + 1 && a.height() >= 2 * kRadius + 1) {
        const auto [ssimCovered, ssimAll] = ssimImpl(a, b);
        m.ssim = ssimCovered;
        m.ssimFull = ssimAll;
    }
    return m;
}

Image signedDifference(const Image& a, const Image& b) {
    requireSameSize(a, b);
    Image d(a.width(), a.height());
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        for (int c = 0; c < 4; ++c) {
            d.pixels()[i][c] = static_cast<float>(channelError(a.pixels()[i][c], b.pixels()[i][c]));
        }
    }
    return d;
}

Image differenceVisual(const Image& a, const Image& b, float gain) {
    requireSameSize(a, b);
    Image d(a.width(), a.height());
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        double s = 0.0;
        for (int c = 0; c < 4; ++c) {
            s += channelError(a.pixels()[i][c], b.pixels()[i][c]);
        }
        const float v = std::clamp(static_cast<float>(0.25 * s) * gain, -1.0f, 1.0f);
        const float mag = std::isfinite(v) ? std::abs(v) : 1.0f;
        d.pixels()[i] = v >= 0.0f ? vec4(mag, 0.0f, 0.0f, 1.0f) : vec4(0.0f, 0.0f, mag, 1.0f);
    }
    return d;
}

}  // namespace focal
