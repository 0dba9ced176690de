// Compositing and shading (METHOD §3, §4): the invariant 0 <= C <= 1 - T <= 1 under random
// samples, the step correction's invariance under cell splitting, and Eq. 2 checked by hand
// (including |g| = 0, |g^.V| rounding above 1, and the two-sided headlight).
#include "renderer/classify/compositing.h"

#include <gtest/gtest.h>

#include <random>

#include "renderer/classify/shading.h"
#include "renderer/classify/transfer_function.h"

namespace focal {
namespace {

TEST(Compositing, InvariantHoldsForRandomSamplesAndLayers) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int ray = 0; ray < 2000; ++ray) {
        Accumulator acc;
        const int n = 1 + static_cast<int>(u(rng) * 300.0f);
        for (int k = 0; k < n; ++k) {
            if (u(rng) < 0.1f) {
                acc.addPremultiplied(premultiply(vec3(u(rng), u(rng), u(rng)), u(rng)));
            } else {
                acc.add(vec3(u(rng), u(rng), u(rng)), u(rng) < 0.05f ? 1.0f : u(rng) * u(rng));
            }
            const Rgba r = acc.result();
            ASSERT_GE(r.a, 0.0f);
            ASSERT_LE(r.a, 1.0f);
            for (float c : {r.r, r.g, r.b}) {
                ASSERT_GE(c, 0.0f);
                ASSERT_LE(c, r.a);  // C <= 1 - T
            }
        }
    }
}

TEST(Compositing, WhiteOpaqueSampleGivesExactlyWhite) {
    Accumulator acc;
    acc.add(vec3(1.0f), 1.0f);
    const Rgba r = acc.result();
    EXPECT_EQ(r.a, 1.0f);
    EXPECT_EQ(r.r, 1.0f);
    EXPECT_TRUE(acc.terminated(1.0f / 255.0f));
}

TEST(Compositing, StepCorrectionIsInvariantUnderSplittingACell) {
    // (1 - a(dt1)) (1 - a(dt2)) == 1 - a(dt1 + dt2): changing h changes only discretisation.
    for (double a : {0.01, 0.3, 0.9, 0.999}) {
        for (double r : {0.1, 0.5, 1.7}) {
            const double whole = correctOpacity(a, r);
            const double half = correctOpacity(a, r / 2.0);
            EXPECT_NEAR(1.0 - whole, (1.0 - half) * (1.0 - half), 1e-14);
        }
    }
    EXPECT_EQ(correctOpacity(1.0, 1.0), -std::expm1(std::log1p(-(1.0 - 1.0 / 16777216.0))));
    EXPECT_EQ(correctOpacity(std::nan(""), 1.0), 0.0);
    EXPECT_EQ(correctOpacity(0.5, 0.0), 0.0);
}

TEST(Compositing, FastStepCorrectionIsWithinTwoMillionthsOfTheExactForm) {
    double worst = 0.0;
    for (int i = 0; i <= 4000; ++i) {
        const double a = i < 2000 ? i / 2000.0 * 0.03 : (i - 2000) / 2000.0;  // dense near 0
        for (double r : {0.01, 0.1, 0.3715, 0.5, 1.0, 1.7, 2.0, 4.0, 9.0}) {
            const double exact = correctOpacity(static_cast<double>(static_cast<float>(a)), r);
            const float fast = fastCorrectOpacity(static_cast<float>(a), static_cast<float>(r));
            ASSERT_GE(fast, 0.0f);
            ASSERT_LE(fast, 1.0f);
            worst = std::max(worst, std::abs(static_cast<double>(fast) - exact));
        }
    }
    EXPECT_LE(worst, 2e-6);
    EXPECT_EQ(fastCorrectOpacity(0.0f, 1.0f),
              0.0f);  // exactly zero stays zero (skipping relies on it)
    EXPECT_EQ(fastCorrectOpacity(std::nanf(""), 1.0f), 0.0f);
    EXPECT_EQ(fastCorrectOpacity(0.5, 1.0), correctOpacity(0.5, 1.0));  // double: the exact form
}

TEST(Shading, SilhouetteMatchesEquation2ByHand) {
    const vec3 v(0.0f, 0.0f, 1.0f);
    const float kn = 0.2f, ks = 1.5f, n = 3.0f, eps = 1e-3f;
    // Perpendicular gradient: |g.V| = 0 -> kn + ks.
    EXPECT_FLOAT_EQ(silhouetteTerm(vec3(5.0f, 0.0f, 0.0f), v, kn, ks, n, eps), kn + ks);
    // Parallel gradient (either sign): |g.V| = 1 -> kn.
    EXPECT_FLOAT_EQ(silhouetteTerm(vec3(0.0f, 0.0f, -7.0f), v, kn, ks, n, eps), kn);
    // 60 degrees: |g.V| = 0.5 -> kn + ks * 0.5^3.
    const vec3 g60(std::sqrt(3.0f) / 2.0f, 0.0f, 0.5f);
    EXPECT_NEAR(silhouetteTerm(g60 * 4.0f, v, kn, ks, n, eps), kn + ks * 0.125f, 1e-6f);
    // |g| = 0 and |g| < eps: kn (flat, no direction).
    EXPECT_EQ(silhouetteTerm(vec3(0.0f), v, kn, ks, n, eps), kn);
    EXPECT_EQ(silhouetteTerm(vec3(1e-4f, 0.0f, 0.0f), v, kn, ks, n, eps), kn);
    // |g^.V| rounding above 1 (a gradient exactly along V, float division): min(1, .) keeps the
    // base at 0, never a NaN from pow(negative, n).
    const vec3 along(0.0f, 0.0f, 3.0000002f);
    const vec3 vOdd = glm::normalize(vec3(1e-4f, 0.0f, 1.0f));
    for (float s : {1.0f, 3.0000002f, 1e7f}) {
        const float r = silhouetteTerm(vOdd * s, vOdd, kn, ks, 2.5f, eps);
        EXPECT_TRUE(std::isfinite(r));
        EXPECT_NEAR(r, kn, 1e-6f);
    }
    EXPECT_EQ(silhouetteTerm(along, v, kn, ks, 2.5f, eps), kn);
    // NaN gradient: flat.
    EXPECT_EQ(silhouetteTerm(vec3(std::nanf("")), v, kn, ks, n, eps), kn);
    // Double precision agrees.
    EXPECT_NEAR(silhouetteTerm(dvec3(g60), dvec3(v), 0.2, 1.5, 3.0, 1e-3), 0.2 + 1.5 * 0.125, 1e-6);
}

TEST(Shading, HeadlightIsTwoSidedAndClamped) {
    LightingSettings l;
    const vec3 v(0.0f, 0.0f, 1.0f);
    const float front = headlightCosine(vec3(0.0f, 0.0f, -2.0f), v, 1e-6f);
    const float back = headlightCosine(vec3(0.0f, 0.0f, 2.0f), v, 1e-6f);
    EXPECT_EQ(front, 1.0f);
    EXPECT_EQ(back, 1.0f);  // the normal is flipped to face the eye
    EXPECT_EQ(headlightCosine(vec3(0.0f), v, 1e-6f), 1.0f);  // flat: fully lit
    const vec3 c = shadeHeadlight(vec3(0.5f), 1.0f, l);
    EXPECT_NEAR(c.x, 0.5f * (l.ambient + l.diffuse) + l.specular, 1e-6f);
    const vec3 grazing = shadeHeadlight(vec3(1.0f), 0.0f, l);
    EXPECT_NEAR(grazing.x, l.ambient, 1e-6f);
    const vec3 bright = shadeHeadlight(vec3(1.0f), 1.0f, l);
    EXPECT_LE(bright.x, 1.0f);  // clamped so premultiplied colour stays <= alpha
}

}  // namespace
}  // namespace focal
