// GPU features against the CPU's (METHOD §2, §8 "Backends"): the boundary mask's Dice >= 0.999
// over mask voxels and |g| within 1e-3 relative where |g| >= eps, on the phantom for sigma 0 and
// 1 mm, absolute and percentile tau, hysteresis; a tau change reruns only the mask pass.
#include "renderer/gl/gl_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "io/volume_loader.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/gl_test_context.h"
#include "tests/test_util.h"

namespace focal::test {
namespace {

struct Agreement {
    double dice = 1.0;
    std::size_t disagreements = 0;
    std::size_t maskCpu = 0;
    double worstRelMag = 0.0;
};

Agreement compare(const gl::GlFeatureBuilder& gpu, const FeatureVolumes& cpu, std::size_t n) {
    Agreement a;
    std::size_t both = 0, gpuCount = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const bool c = cpu.maskData()[i] != 0;
        const bool g = gpu.mask()[i] != 0;
        a.maskCpu += c ? 1 : 0;
        gpuCount += g ? 1 : 0;
        both += c && g ? 1 : 0;
        a.disagreements += c != g ? 1 : 0;
        const float mc = cpu.magnitudeData()[i];
        if (mc >= cpu.epsilon() && mc > 0.0f) {
            a.worstRelMag = std::max(a.worstRelMag,
                                     static_cast<double>(std::fabs(gpu.magnitude()[i] - mc) / mc));
        }
    }
    const std::size_t total = a.maskCpu + gpuCount;
    a.dice = total > 0 ? 2.0 * static_cast<double>(both) / static_cast<double>(total) : 1.0;
    return a;
}

void expectAgreement(gl::GlFeatureBuilder& gpu, const VolumePtr& v, const FeatureSettings& s,
                     const std::string& what) {
    gpu.build(*v, s);
    FeatureRequest r;
    r.mask = true;
    r.gradient = true;
    const auto cpu = FeatureVolumes::build(v, s, r);
    const Agreement a = compare(gpu, *cpu, v->voxelCount());
    EXPECT_GE(a.dice, 0.999) << what;
    EXPECT_LE(a.worstRelMag, 1e-3) << what;
    EXPECT_NEAR(gpu.tauAbsolute(), cpu->maskPart()->tauAbsolute,
                1e-6 * std::fabs(cpu->maskPart()->tauAbsolute))
        << what;
    EXPECT_GT(a.maskCpu, 0u) << what;
    std::printf(
        "gl_features %s: Dice %.6f, %zu of %zu mask voxels disagree, |g| rel %.2e, "
        "gradient %.1f ms, mask %.1f ms\n",
        what.c_str(), a.dice, a.disagreements, a.maskCpu, a.worstRelMag, gpu.gradientMs(),
        gpu.maskMs());
}

// The `slices` middle slices of an int16 volume, in the same world frame.
[[maybe_unused]] VolumePtr middleSlab(const Volume& v, int slices) {
    const ivec3 n = v.dims();
    const int z0 = std::max(0, (n.z - slices) / 2);
    const int nz = std::min(slices, n.z);
    VolumeGeometry g = v.geometry();
    g.dims = ivec3(n.x, n.y, nz);
    g.originMm = v.worldFromIndex(dvec3(0.0, 0.0, z0));
    const std::size_t plane = static_cast<std::size_t>(n.x) * static_cast<std::size_t>(n.y);
    const auto src = v.int16Voxels();
    std::vector<std::int16_t> out(src.begin() + static_cast<std::ptrdiff_t>(plane * z0),
                                  src.begin() + static_cast<std::ptrdiff_t>(plane * (z0 + nz)));
    return Volume::fromInt16(g, std::move(out), v.info());
}

TEST(GlFeatures, PhantomMatchesTheCpuFeatures) {
    FOCAL_REQUIRE_GL();
    const auto ph =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(64, 64, 32)));
    gl::GlFeatureBuilder gpu(*ctx);
    for (double sigma : {0.0, 1.0}) {
        FeatureSettings s;
        s.sigmaMm = sigma;
        expectAgreement(gpu, ph.ct, s, "sigma " + std::to_string(sigma) + " tau 0");
        s.tauMode = TauMode::Percentile;
        s.tau = 90.0;
        expectAgreement(gpu, ph.ct, s, "sigma " + std::to_string(sigma) + " tau p90");
        s.hysteresis = true;
        s.tauLow = 75.0;
        expectAgreement(gpu, ph.ct, s, "sigma " + std::to_string(sigma) + " hysteresis p75-p90");
    }
    FeatureSettings sobel;
    sobel.gradientOperator = GradientOperator::Sobel;
    expectAgreement(gpu, ph.ct, sobel, "sobel");
}

TEST(GlFeatures, AutoTauIsTheCpuNoiseEstimatesTau) {
    FOCAL_REQUIRE_GL();
    const auto ph =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(64, 64, 32)));
    gl::GlFeatureBuilder gpu(*ctx);
    FeatureSettings s;
    s.sigmaMm = 1.0;
    s.tauMode = TauMode::Auto;
    expectAgreement(gpu, ph.ct, s, "auto tau");
    const auto cpu = FeatureVolumes::build(ph.ct, s, FeatureRequest{true, true});
    EXPECT_GT(gpu.noiseSigma(), 0.0f);
    EXPECT_EQ(gpu.noiseSigma(), cpu->maskPart()->noiseSigma);
    EXPECT_GT(gpu.tauAbsolute(), 0.0f);
    s.hysteresis = true;
    expectAgreement(gpu, ph.ct, s, "auto tau with hysteresis");
    EXPECT_LT(gpu.tauLowAbsolute(), gpu.tauAbsolute());
}

TEST(GlFeatures, ATauChangeDoesNotRecomputeTheGradient) {
    FOCAL_REQUIRE_GL();
    const auto ph =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(48, 48, 24)));
    gl::GlFeatureBuilder gpu(*ctx);
    FeatureSettings s;
    s.sigmaMm = 1.0;
    gpu.build(*ph.ct, s);
    EXPECT_EQ(gpu.gradientBuilds(), 1);
    s.tauMode = TauMode::Percentile;
    for (double tau : {50.0, 80.0, 95.0}) {
        s.tau = tau;
        gpu.build(*ph.ct, s);
    }
    s.hysteresis = true;
    s.tauLow = 40.0;
    gpu.build(*ph.ct, s);
    EXPECT_EQ(gpu.gradientBuilds(), 1);
    s.sigmaMm = 2.0;  // a sigma change rebuilds it
    gpu.build(*ph.ct, s);
    EXPECT_EQ(gpu.gradientBuilds(), 2);
}

TEST(GlFeatures, LiverCtMatchesTheCpuFeatures) {
    FOCAL_REQUIRE_DATA(data);
    FOCAL_REQUIRE_GL();
    VolumePtr v = io::loadVolume((data / "liver_ct_3dircadb1_17").string());
#ifdef FOCAL_GL_FEATURES_SLAB
    // The sanitizer pass looks for memory errors, which a slab of the CT reaches on the same
    // paths: the whole CT took 93 s of that pass on 2 cores (Release tests it whole).
    v = middleSlab(*v, FOCAL_GL_FEATURES_SLAB);
#endif
    gl::GlFeatureBuilder gpu(*ctx);
    FeatureSettings s;
    s.sigmaMm = 1.0;
    s.tauMode = TauMode::Percentile;
    s.tau = 95.0;
    expectAgreement(gpu, v, s, "liver sigma 1 tau p95");
}

}  // namespace
}  // namespace focal::test
