// Data tests (label data): the automatic tau on the real CTs in ../shared/data. The liver's auto
// mask marks 1-10 % of the voxels inside the body; the GE head's estimate ignores its -1500
// padding. METHOD §2 (tau auto); docs/FEATURES.md ("Automatic tau"). Skipped when data absent.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "io/volume_loader.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/features/noise_estimate.h"
#include "tests/test_util.h"

namespace focal::test {
namespace {

// Inside the body: soft tissue, fat and bone (above -500 HU), not the air around it or in lungs.
double maskFractionInsideBody(const Volume& v, const FeatureVolumes& f) {
    std::uint64_t body = 0;
    std::uint64_t marked = 0;
    for (std::size_t n = 0; n < v.voxelCount(); ++n) {
        if (v.valueAt(n) > -500.0f) {
            ++body;
            marked += f.maskData()[n] != 0 ? 1 : 0;
        }
    }
    return body == 0 ? 0.0 : static_cast<double>(marked) / static_cast<double>(body);
}

TEST(RealDataAutoTau, LiverAutoMaskMarksOneToTenPercentOfTheBody) {
    FOCAL_REQUIRE_DATA(data);
    const VolumePtr v = io::loadVolume((data / "liver_ct_3dircadb1_17").string());
    // At the default sigma, 0. With sigma = 1 mm it is 12.2 % (docs/FEATURES.md): smoothing turns
    // the liver's texture into ridges that pass the noise threshold.
    FeatureSettings s;
    s.tauMode = TauMode::Auto;
    const auto f = FeatureVolumes::build(v, s, FeatureRequest{false, true});
    const double fraction = maskFractionInsideBody(*v, *f);
    RecordProperty("noise_hu", std::to_string(f->noiseSigma()));
    RecordProperty("tau", std::to_string(f->tauAbsolute()));
    RecordProperty("body_fraction", std::to_string(fraction));
    EXPECT_GT(f->noiseSigma(), 1.0f);
    EXPECT_GE(fraction, 0.01) << "tau " << f->tauAbsolute();
    EXPECT_LE(fraction, 0.10) << "tau " << f->tauAbsolute();
}

TEST(RealDataAutoTau, GeHeadNoiseEstimateRestsOnTissueNotOnPadding) {
    FOCAL_REQUIRE_DATA(data);
    const VolumePtr v = io::loadVolume((data / "head_ct_ge_gantry_tilt").string());
    const NoiseEstimate e = estimateNoise(*v);
    RecordProperty("noise_hu", std::to_string(e.sigma));
    RecordProperty("blocks", std::to_string(e.blocks));
    // Brain CT noise is a few HU: far below the 476 HU step from the -1500 padding to air.
    EXPECT_GT(e.sigma, 1.0);
    EXPECT_LT(e.sigma, 30.0);
    EXPECT_GT(e.blocks, 1000u);
}

}  // namespace
}  // namespace focal::test
