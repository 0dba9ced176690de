// TauMode::Auto: the noise estimate on the phantom with white and with correlated noise of a known
// sigma, the operator's noise gain against its closed form and against measured white noise, and
// the auto mask's precision and recall against the phantom's label surfaces at sigma 0, 1, 2 mm.
// METHOD §2 (tau auto), §8; docs/FEATURES.md ("Automatic tau").
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <string>
#include <vector>

#include "renderer/core/hash.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/features/noise_estimate.h"
#include "renderer/features/smoothing.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/mask_quality.h"

namespace focal {
namespace {

using test::coveredFraction;
using test::labelBoundary;

constexpr double kTrueNoiseHu = synthetic::PhantomHu::kNoiseSigma;  // 12 HU
// The in-plane Gaussian that correlates the test noise, like a soft-tissue reconstruction kernel:
// neighbours 1.4 mm apart correlate by exp(-1.4^2 / (4 * 0.8^2)) = 0.47.
constexpr double kBlurMm = 0.8;

// The phantom at the feature tests' size: half the default in-plane resolution, 2.5 mm slices.
synthetic::PhantomOptions testPhantomOptions(bool noise) {
    synthetic::PhantomOptions po;
    po.dims = ivec3(128, 128, 60);
    po.spacingMm = dvec3(1.4, 1.4, 2.5);
    po.noise = noise;
    return po;
}

// Unit-variance noise per voxel: the sum of 12 hashed uniforms minus 6 (Irwin-Hall).
double hashedNormal(std::uint32_t linear) {
    double sum = 0.0;
    for (std::uint32_t r = 0; r < 12; ++r) {
        sum += static_cast<double>(lowbias32(linear * 12u + r + 0x9e3779b9u) >> 8) / 16777216.0;
    }
    return sum - 6.0;
}

// CT-like noise: white noise blurred in-plane by a Gaussian of `blurMm` (as a reconstruction
// kernel correlates neighbouring pixels of a slice), scaled back to `sigmaHu` exactly (the sum of
// the squared taps), added to the noise-free phantom and rounded to int16.
// Not inlined: GCC 12 inlines it into noisyPhantoms() and then warns, wrongly, that a vector
// frees a non-heap pointer (-Wfree-nonheap-object).
[[gnu::noinline]] VolumePtr withCorrelatedNoise(const Volume& clean, double sigmaHu,
                                                double blurMm) {
    const ivec3 n = clean.dims();
    const dvec3 s = clean.spacingMm();
    const std::vector<float> kx = gaussianKernel(blurMm / s.x);
    const std::vector<float> ky = gaussianKernel(blurMm / s.y);
    double sumSquares = 0.0;
    for (const float a : kx) {
        for (const float b : ky) {
            sumSquares += static_cast<double>(a) * a * b * b;
        }
    }
    const double scale = sigmaHu / std::sqrt(sumSquares);
    const int rx = static_cast<int>(kx.size() / 2);
    const int ry = static_cast<int>(ky.size() / 2);
    const auto at = [&](int i, int j, int k) {
        return static_cast<std::size_t>(i + n.x * (j + n.y * k));
    };
    std::vector<double> white(clean.voxelCount());
    for (std::size_t l = 0; l < white.size(); ++l) {
        white[l] = hashedNormal(static_cast<std::uint32_t>(l));
    }
    // Periodic in-plane so that every voxel gets the same kernel (stationary noise).
    std::vector<double> rows(white.size(), 0.0);
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i)
                for (int t = -rx; t <= rx; ++t)
                    rows[at(i, j, k)] +=
                        kx[static_cast<std::size_t>(t + rx)] * white[at((i + t + n.x) % n.x, j, k)];
    std::vector<std::int16_t> out(white.size());
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                double v = 0.0;
                for (int t = -ry; t <= ry; ++t)
                    v += ky[static_cast<std::size_t>(t + ry)] * rows[at(i, (j + t + n.y) % n.y, k)];
                out[at(i, j, k)] =
                    static_cast<std::int16_t>(std::lround(clean.value(i, j, k) + scale * v));
            }
    return Volume::fromInt16(clean.geometry(), std::move(out), clean.info());
}

struct NoisyPhantom {
    std::string name;
    VolumePtr ct;
};

std::vector<NoisyPhantom> noisyPhantoms() {
    const synthetic::Phantom clean = synthetic::makeAbdominalPhantom(testPhantomOptions(false));
    return {{"white", synthetic::makeAbdominalPhantom(testPhantomOptions(true)).ct},
            {"correlated", withCorrelatedNoise(*clean.ct, kTrueNoiseHu, kBlurMm)}};
}

FeatureSettings autoSettings(double sigmaMm) {
    FeatureSettings s;
    s.tauMode = TauMode::Auto;
    s.tau = 0.0;  // the default k
    s.sigmaMm = sigmaMm;
    return s;
}

TEST(AutoTau, NoiseEstimateIsWithin15PercentOfWhiteAndOfCorrelatedNoise) {
    for (const NoisyPhantom& p : noisyPhantoms()) {
        const NoiseEstimate e = estimateNoise(*p.ct);
        RecordProperty(p.name + "_sigma", std::to_string(e.sigma));
        EXPECT_NEAR(e.sigma, kTrueNoiseHu, 0.15 * kTrueNoiseHu) << p.name;
        EXPECT_GT(e.blocks, 1000u) << p.name;
    }
}

// Why the estimator takes pairs >= 3 mm apart: neighbours (the white-noise assumption of
// Laplacian or lag-1 estimators such as Immerkaer's) miss the correlated noise's variance.
TEST(AutoTau, AdjacentPairsUnderestimateCorrelatedNoiseWhereLaggedPairsDoNot) {
    const VolumePtr correlated = noisyPhantoms()[1].ct;
    const double adjacent = estimateNoise(*correlated, 0.0, 1).sigma;
    const double lagged = estimateNoise(*correlated).sigma;
    RecordProperty("adjacent", std::to_string(adjacent));
    RecordProperty("lagged", std::to_string(lagged));
    EXPECT_LT(adjacent, 0.85 * kTrueNoiseHu);
    EXPECT_GT(lagged, 0.85 * kTrueNoiseHu);
}

// Zucker-Hummel on 1 mm voxels without smoothing: each world component is a sum of 18 weighted
// differences, variance 2 (1 + 4/2 + 4/3) / 12.2757^2 per unit of white noise.
TEST(AutoTau, NoiseGainEqualsTheClosedFormOfZuckerHummel) {
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(8), dvec3(1.0), dmat3(1.0));
    const VolumePtr v = Volume::fromFloat(g, std::vector<float>(512, 0.0f));
    const double norm = 2.0 * (1.0 + 4.0 / std::sqrt(2.0) + 4.0 / std::sqrt(3.0));
    const double closedForm = std::sqrt(3.0 * 2.0 * (1.0 + 2.0 + 4.0 / 3.0)) / norm;
    EXPECT_NEAR(operatorNoiseGain(*v, GradientOperator::ZuckerHummel, 0.0), closedForm,
                1e-5 * closedForm);
}

// On the anisotropic grid and with smoothing, the gain must predict the RMS |g| that white noise
// gives: measured on a 96 x 96 x 40 volume of pure hashed noise.
TEST(AutoTau, NoiseGainPredictsTheRmsGradientOfWhiteNoise) {
    const VolumeGeometry g =
        synthetic::centredGeometry(ivec3(96, 96, 40), dvec3(0.7, 0.7, 2.5), dmat3(1.0));
    std::vector<float> noise(static_cast<std::size_t>(96 * 96 * 40));
    for (std::size_t l = 0; l < noise.size(); ++l) {
        noise[l] = static_cast<float>(hashedNormal(static_cast<std::uint32_t>(l)));
    }
    const VolumePtr v = Volume::fromFloat(g, noise);
    for (const double sigmaMm : {0.0, 1.0, 2.0}) {
        FeatureSettings s;
        s.sigmaMm = sigmaMm;
        const auto f = FeatureVolumes::build(v, s, FeatureRequest{false, true});
        // |g| away from the borders, where the operator is one-sided or the smoothing clamps.
        double sum = 0.0;
        std::size_t count = 0;
        const int margin = 8;
        for (int k = 3; k < 40 - 3; ++k)
            for (int j = margin; j < 96 - margin; ++j)
                for (int i = margin; i < 96 - margin; ++i) {
                    const double m = f->magnitudeAtVoxel(i, j, k);
                    sum += m * m;
                    ++count;
                }
        const double measured = std::sqrt(sum / static_cast<double>(count));
        const double gain = operatorNoiseGain(*v, GradientOperator::ZuckerHummel, sigmaMm);
        EXPECT_NEAR(gain, measured, 0.03 * measured) << "sigma " << sigmaMm;
    }
}

// Correlated noise keeps more of its |g| through the smoothing than white noise does, so tau
// rests on the |g| of the image's own noise: on a flat 40 HU slab of the test's correlated noise,
// the measured noise gradient is the RMS |g| of the build (away from the borders), within 10 %.
TEST(AutoTau, TauRestsOnTheGradientOfTheImagesOwnCorrelatedNoise) {
    const synthetic::PhantomOptions po = testPhantomOptions(false);
    VolumeGeometry g;
    g.dims = po.dims;
    g.spacingMm = po.spacingMm;
    const VolumePtr slab = Volume::fromInt16(
        g,
        std::vector<std::int16_t>(static_cast<std::size_t>(po.dims.x * po.dims.y * po.dims.z), 40));
    const VolumePtr noisy = withCorrelatedNoise(*slab, kTrueNoiseHu, kBlurMm);
    for (const double sigmaMm : {0.0, 1.0, 2.0}) {
        FeatureSettings s = autoSettings(sigmaMm);
        const AutoTau a = autoTau(*noisy, s);
        const auto f = FeatureVolumes::build(noisy, s, FeatureRequest{false, true});
        double sum = 0.0;
        std::size_t count = 0;
        const ivec3 n = po.dims;
        for (int k = 4; k < n.z - 4; ++k)
            for (int j = 8; j < n.y - 8; ++j)
                for (int i = 8; i < n.x - 8; ++i) {
                    const double m = f->magnitudeAtVoxel(i, j, k);
                    sum += m * m;
                    ++count;
                }
        const double measured = std::sqrt(sum / static_cast<double>(count));
        RecordProperty("sigma" + std::to_string(static_cast<int>(sigmaMm)) + "_white_gain",
                       std::to_string(a.whiteGainPerMm));
        RecordProperty("sigma" + std::to_string(static_cast<int>(sigmaMm)) + "_gain",
                       std::to_string(a.gainPerMm));
        EXPECT_NEAR(a.noiseGradient, measured, 0.10 * measured) << "sigma " << sigmaMm;
        EXPECT_NEAR(f->tauAbsolute(), kAutoTauK * a.noiseGradient, 1e-4 * f->tauAbsolute());
    }
}

TEST(AutoTau, MaskPrecisionAndRecallAgainstThePhantomSurfaces) {
    const synthetic::Phantom clean = synthetic::makeAbdominalPhantom(testPhantomOptions(false));
    const std::vector<std::uint8_t> surfaces = labelBoundary(*clean.labels);
    const ivec3 n = clean.ct->dims();
    for (const NoisyPhantom& p : noisyPhantoms()) {
        for (const double sigmaMm : {0.0, 1.0, 2.0}) {
            const auto f =
                FeatureVolumes::build(p.ct, autoSettings(sigmaMm), FeatureRequest{false, true});
            const double precision = coveredFraction(f->maskData(), surfaces.data(), n);
            const double recall = coveredFraction(surfaces.data(), f->maskData(), n);
            const std::string tag = p.name + "_sigma" + std::to_string(static_cast<int>(sigmaMm));
            RecordProperty(tag + "_precision", std::to_string(precision));
            RecordProperty(tag + "_recall", std::to_string(recall));
            RecordProperty(tag + "_tau", std::to_string(f->tauAbsolute()));
            EXPECT_GE(precision, 0.9) << tag << " tau " << f->tauAbsolute();
            EXPECT_GE(recall, 0.8) << tag << " tau " << f->tauAbsolute();
            EXPECT_NEAR(f->noiseSigma(), kTrueNoiseHu, 0.15 * kTrueNoiseHu) << tag;
        }
    }
}

TEST(AutoTau, TauIsKTimesTheNoiseTimesTheGainAndTheLowOneLikewise) {
    const VolumePtr ct = noisyPhantoms()[0].ct;
    FeatureSettings s = autoSettings(1.0);
    s.hysteresis = true;
    const auto f = FeatureVolumes::build(ct, s, FeatureRequest{false, true});
    const double unit = static_cast<double>(f->noiseSigma()) * f->noiseGain();
    EXPECT_NEAR(f->tauAbsolute(), kAutoTauK * unit, 1e-4 * kAutoTauK * unit);
    EXPECT_NEAR(f->tauLowAbsolute(), kAutoTauLowK * unit, 1e-4 * kAutoTauK * unit);
    s.tau = 5.0;  // an explicit k
    s.tauLow = 2.0;
    const auto g = FeatureVolumes::build(ct, s, FeatureRequest{false, true});
    EXPECT_NEAR(g->tauAbsolute(), 5.0 * unit, 1e-4 * 5.0 * unit);
    EXPECT_NEAR(g->tauLowAbsolute(), 2.0 * unit, 1e-4 * 5.0 * unit);
}

TEST(AutoTau, SameMaskWithOneAndEightThreads) {
    const VolumePtr ct = noisyPhantoms()[1].ct;
    std::vector<std::uint8_t> masks[2];
    float taus[2] = {0.0f, 0.0f};
    for (int t = 0; t < 2; ++t) {
        tbb::global_control threads(tbb::global_control::max_allowed_parallelism, t == 0 ? 1 : 8);
        const auto f = FeatureVolumes::build(ct, autoSettings(1.0), FeatureRequest{false, true});
        masks[t].assign(f->maskData(), f->maskData() + ct->voxelCount());
        taus[t] = f->tauAbsolute();
    }
    EXPECT_EQ(taus[0], taus[1]);
    EXPECT_TRUE(masks[0] == masks[1]);
}

TEST(AutoTau, ModeNamesRoundTrip) {
    EXPECT_STREQ(toString(TauMode::Auto), "auto");
    EXPECT_EQ(tauModeFromString("auto"), TauMode::Auto);
    EXPECT_EQ(tauModeFromString("Auto"), std::nullopt);
}

}  // namespace
}  // namespace focal
