// Volume: geometry round trips and trilinear sampling exactness (METHOD §0).
#include "renderer/core/volume.h"

#include <gtest/gtest.h>

#include "renderer/synthetic/analytic_volumes.h"

namespace focal {
namespace {

TEST(Volume, WorldFromIndexRoundTripWithFlippedAnisotropicFrame) {
    const dmat3 flip(-1, 0, 0, 0, -1, 0, 0, 0, 1);
    VolumeGeometry g = synthetic::centredGeometry({8, 6, 4}, {0.7, 0.7, 2.5}, flip);
    g.originMm = {127.0, 127.0, -64.0};
    const auto v = synthetic::makeConstant(g, 3.0f);
    const dvec3 idx(2.25, 4.5, 1.75);
    const dvec3 w = v->worldFromIndex(idx);
    EXPECT_NEAR(w.x, 127.0 - 2.25 * 0.7, 1e-12);
    EXPECT_NEAR(w.z, -64.0 + 1.75 * 2.5, 1e-12);
    const dvec3 back = v->indexFromWorld(w);
    EXPECT_NEAR(glm::length(back - idx), 0.0, 1e-12);
    const dvec3 w4 = transformPoint(v->worldFromIndex(), idx);
    EXPECT_NEAR(glm::length(w4 - w), 0.0, 1e-12);
}

TEST(Volume, TrilinearIsExactOnLinearFieldAndClampsToEdge) {
    const VolumeGeometry g = synthetic::centredGeometry({5, 4, 3});
    const auto v = synthetic::makeRamp(g, {2.0, -1.0, 0.5}, 10.0);
    // Inside: exact (the field is linear, lerp reproduces it up to float rounding).
    EXPECT_NEAR(v->sample(dvec3(1.25, 2.5, 0.75)), 10.0 + 2.5 - 2.5 + 0.375, 1e-12);
    EXPECT_NEAR(v->sample(vec3(1.25f, 2.5f, 0.75f)), 10.375f, 1e-5f);
    // Outside the grid: clamp-to-edge.
    EXPECT_EQ(v->sample(dvec3(-3.0, 0.0, 0.0)), v->sample(dvec3(0.0, 0.0, 0.0)));
    EXPECT_EQ(v->sample(dvec3(9.0, 3.0, 2.0)), static_cast<double>(v->value(4, 3, 2)));
}

TEST(Volume, ConstantFieldSamplesExactlyEverywhere) {
    const auto v = synthetic::makeConstant(synthetic::centredGeometry({3, 3, 3}), 0.1f);
    for (float x : {-0.5f, 0.0f, 0.3f, 1.7f, 2.5f}) {
        EXPECT_EQ(v->sample(vec3(x, 2.0f - x, x * 0.5f)), 0.1f);
    }
}

TEST(Volume, NanCoordinatesDoNotReadOutOfBounds) {
    const auto v = synthetic::makeConstant(synthetic::centredGeometry({2, 2, 2}), 5.0f);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(v->sample(vec3(nan, nan, nan)), 5.0f);
}

TEST(Volume, RejectsUnusableGeometry) {
    VolumeGeometry g = synthetic::centredGeometry({2, 2, 2});
    g.spacingMm.y = 0.0;
    EXPECT_THROW(Volume::fromFloat(g, std::vector<float>(8)), std::invalid_argument);
    g = synthetic::centredGeometry({2, 2, 2});
    EXPECT_THROW(Volume::fromFloat(g, std::vector<float>(7)), std::invalid_argument);
}

TEST(Volume, ContentHashSeesOneVoxelChange) {
    const VolumeGeometry g = synthetic::centredGeometry({4, 4, 4});
    std::vector<float> a(64, 1.0f);
    std::vector<float> b = a;
    b[37] = 1.0001f;
    EXPECT_NE(Volume::fromFloat(g, a)->contentHash(), Volume::fromFloat(g, b)->contentHash());
    EXPECT_EQ(Volume::fromFloat(g, a)->contentHash(), Volume::fromFloat(g, a)->contentHash());
}

}  // namespace
}  // namespace focal
