// The analytic volumes carry the values their formulas say (they are the oracles of METHOD §8).
#include "renderer/synthetic/analytic_volumes.h"

#include <gtest/gtest.h>

namespace focal::synthetic {
namespace {

TEST(AnalyticVolumes, CentredGeometryPutsIndexBoxCentreAtOrigin) {
    const auto v = makeConstant(centredGeometry({9, 5, 4}, {0.5, 1.0, 3.0}), 0.0f);
    EXPECT_NEAR(glm::length(v->centreWorld()), 0.0, 1e-12);
}

TEST(AnalyticVolumes, RampHasItsSlopeInWorldMm) {
    const auto v = makeRamp(centredGeometry({6, 6, 6}, {0.7, 0.7, 2.5}), {1.0, 2.0, 3.0}, 5.0);
    EXPECT_NEAR(v->value(1, 0, 0) - v->value(0, 0, 0), 0.7, 1e-5);
    EXPECT_NEAR(v->value(0, 0, 1) - v->value(0, 0, 0), 7.5, 1e-5);
}

TEST(AnalyticVolumes, DeltaAndSphere) {
    const auto d = makeDelta(centredGeometry({3, 3, 3}), {1, 1, 1}, 2.0f);
    EXPECT_EQ(d->value(1, 1, 1), 2.0f);
    EXPECT_EQ(d->value(0, 1, 1), 0.0f);
    const auto s = makeSphere(centredGeometry({11, 11, 11}), dvec3(0.0), 3.0, 100.0f, 0.0f);
    EXPECT_EQ(s->value(5, 5, 5), 100.0f);
    EXPECT_EQ(s->value(0, 5, 5), 0.0f);
    EXPECT_EQ(s->value(8, 5, 5), 100.0f);  // distance exactly 3 mm counts as inside
}

TEST(AnalyticVolumes, TrilinearProductIsReproducedBySampling) {
    const auto v = makeTrilinearProduct(centredGeometry({4, 4, 4}), 1.0, 0.5);
    EXPECT_NEAR(v->sample(dvec3(1.5, 2.25, 0.5)), 1.5 * 2.25 * 0.5 + 0.5, 1e-6);
}

}  // namespace
}  // namespace focal::synthetic
