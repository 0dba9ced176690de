// Data tests (label data): features of the real volumes in ../shared/data are finite, the mask is a
// thin non-empty set, the flipped engine frame gives the same bytes with 1 and 2 threads, and the
// brick grid skips most of the liver for boundary modes. METHOD §2, §7, §8. Skipped when data
// absent.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>

#include "io/volume_loader.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "tests/test_util.h"

namespace focal::test {
namespace {

void expectFinite(const FeatureVolumes& f, std::size_t count) {
    for (std::size_t n = 0; n < count; ++n) {
        ASSERT_TRUE(std::isfinite(f.magnitudeData()[n])) << n;
    }
}

TEST(RealDataFeatures, LiverSmoothedPercentileMaskIsThinAndBricksSkip) {
    FOCAL_REQUIRE_DATA(data);
    const VolumePtr v = io::loadVolume((data / "liver_ct_3dircadb1_17").string());
    FeatureSettings s;
    s.sigmaMm = 1.0;
    s.tauMode = TauMode::Percentile;
    s.tau = 90.0;
    const auto f = FeatureVolumes::build(v, s, FeatureRequest{false, true});
    expectFinite(*f, v->voxelCount());
    // NMS keeps at most the 10 % above tau, thinned to about one voxel per edge
    EXPECT_GT(f->boundaryFraction(), 0.005);
    EXPECT_LT(f->boundaryFraction(), 0.10);
    const BrickGrid g = BrickGrid::build(*v, f.get());
    int empty = 0;
    for (int id = 0; id < g.brickCount(); ++id) {
        empty += g.brick(id).anyMask ? 0 : 1;
    }
    EXPECT_GT(empty, g.brickCount() / 2);  // air and homogeneous organs hold no boundary
}

TEST(RealDataFeatures, EngineFlippedFrameIsDeterministicAcrossThreadCounts) {
    FOCAL_REQUIRE_DATA(data);
    const VolumePtr v = io::loadVolume((data / "engine_ct" / "engine.nii.gz").string());
    FeatureSettings s;
    s.sigmaMm = 0.5;
    s.tauMode = TauMode::Percentile;
    s.tau = 85.0;
    s.hysteresis = true;
    s.tauLow = 70.0;
    const FeatureRequest all{true, true};
    FeatureVolumesPtr one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = FeatureVolumes::build(v, s, all);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = FeatureVolumes::build(v, s, all);
    }
    const std::size_t n = v->voxelCount();
    expectFinite(*one, n);
    EXPECT_EQ(std::memcmp(one->magnitudeData(), two->magnitudeData(), n * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(one->maskData(), two->maskData(), n), 0);
    EXPECT_EQ(std::memcmp(one->gradientPart()->quantised.data(),
                          two->gradientPart()->quantised.data(), n * 6),
              0);
    EXPECT_GT(one->boundaryVoxels(), 0u);
}

}  // namespace
}  // namespace focal::test
