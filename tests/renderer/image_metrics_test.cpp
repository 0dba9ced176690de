// Image and metric tests (METHOD §4): hand-computed RMSE / max / PSNR / alpha error on tiny
// images with the background excluded, SSIM(x, x) = 1, SSIM of a known pair against values
// worked out independently (constant images: closed form), and toRgba8 compositing.
#include "renderer/eval/image_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace focal {
namespace {

TEST(Image, ConstructClearAndDepth) {
    Image img(3, 2, true);
    EXPECT_EQ(img.pixelCount(), 6u);
    EXPECT_TRUE(img.hasDepth());
    EXPECT_TRUE(std::isinf(img.depthAt(2, 1)));
    img.at(2, 1) = vec4(0.1f, 0.2f, 0.3f, 0.4f);
    EXPECT_EQ(img.pixels()[5], vec4(0.1f, 0.2f, 0.3f, 0.4f));
    img.clear();
    EXPECT_EQ(img.at(2, 1), vec4(0.0f));
    EXPECT_THROW(Image(-1, 2), std::invalid_argument);
}

TEST(Image, ToRgba8CompositesOverTheBackground) {
    Image img(2, 1);
    img.at(0, 0) = vec4(0.25f, 0.0f, 0.5f, 0.5f);  // premultiplied
    img.at(1, 0) = vec4(std::nanf(""), 0.0f, 0.0f, 0.0f);
    const auto px = img.toRgba8(vec3(1.0f, 0.0f, 0.2f));
    ASSERT_EQ(px.size(), 8u);
    EXPECT_EQ(px[0], 191);  // 0.25 + 0.5 * 1 = 0.75 -> 191.25 -> 191
    EXPECT_EQ(px[1], 0);
    EXPECT_EQ(px[2], 153);  // 0.5 + 0.5 * 0.2 = 0.6 -> 153
    EXPECT_EQ(px[3], 255);
    EXPECT_EQ(px[4], 255);  // NaN colour -> 0, plus the full background
    EXPECT_EQ(px[6], 51);
    EXPECT_EQ(toByte(0.5f / 255.0f), 1);  // round to nearest
    EXPECT_EQ(toByte(0.49f / 255.0f), 0);
    EXPECT_EQ(toByte(2.0f), 255);
}

TEST(ImageMetrics, HandComputedOnATinyImage) {
    // 2 x 2: pixel 0 covered in both, pixel 1 only in b, pixel 2 in neither (differs, but is
    // background: excluded), pixel 3 alpha exactly 1/255 in a and 0 in b (not covered).
    Image a(2, 2);
    Image b(2, 2);
    a.pixels()[0] = vec4(0.5f, 0.5f, 0.5f, 1.0f);
    b.pixels()[0] = vec4(0.4f, 0.5f, 0.5f, 1.0f);  // errors (0.1, 0, 0, 0)
    a.pixels()[1] = vec4(0.0f);
    b.pixels()[1] = vec4(0.2f, 0.0f, 0.0f, 0.2f);  // errors (-0.2, 0, 0, -0.2)
    a.pixels()[2] = vec4(0.001f, 0.0f, 0.0f, 0.002f);
    a.pixels()[3] = vec4(0.0f, 0.0f, 0.0f, 1.0f / 255.0f);
    const ImageMetrics m = compareImages(a, b);
    EXPECT_EQ(m.coveredPixels, 2u);
    EXPECT_EQ(m.totalPixels, 4u);
    // Sum of squares = 0.01 + 0.04 + 0.04 = 0.09 over 2 pixels x 4 channels.
    const double rmse = std::sqrt(0.09 / 8.0);
    EXPECT_NEAR(m.rmse, rmse, 1e-7);
    EXPECT_NEAR(m.maxAbs, 0.2, 1e-7);
    EXPECT_NEAR(m.psnrDb, -20.0 * std::log10(rmse), 1e-5);
    EXPECT_NEAR(m.alphaRmse, std::sqrt(0.04 / 2.0), 1e-7);
    EXPECT_NEAR(m.alphaMaxAbs, 0.2, 1e-7);
    EXPECT_FALSE(m.ssim.has_value());  // smaller than the 11 x 11 window
}

TEST(ImageMetrics, IdenticalAndEmptyImages) {
    Image a(16, 12);
    const ImageMetrics empty = compareImages(a, a);
    EXPECT_EQ(empty.coveredPixels, 0u);
    EXPECT_EQ(empty.rmse, 0.0);
    EXPECT_TRUE(std::isinf(empty.psnrDb));
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (vec4& p : a.pixels()) {
        const float al = u(rng);
        p = vec4(al * u(rng), al * u(rng), al * u(rng), al);
    }
    const ImageMetrics same = compareImages(a, a);
    EXPECT_EQ(same.rmse, 0.0);
    EXPECT_EQ(same.maxAbs, 0.0);
    ASSERT_TRUE(same.ssim.has_value());
    EXPECT_NEAR(*same.ssim, 1.0, 1e-12);
    EXPECT_NEAR(*ssimFull(a, a), 1.0, 1e-12);
    EXPECT_THROW(compareImages(a, Image(3, 3)), std::invalid_argument);
}

TEST(ImageMetrics, SsimOfConstantImagesMatchesTheClosedForm) {
    // Constant images x = p, y = q: every window has sigma = 0, so
    // SSIM = (2pq + C1) / (p^2 + q^2 + C1) per channel, averaged over the 4 channels.
    Image a(13, 12);
    Image b(13, 12);
    const vec4 pa(0.2f, 0.4f, 0.1f, 0.6f);
    const vec4 pb(0.3f, 0.4f, 0.0f, 0.5f);
    a.clear(pa);
    b.clear(pb);
    const double c1 = 1e-4;
    double expected = 0.0;
    for (int c = 0; c < 4; ++c) {
        const double p = pa[c];
        const double q = pb[c];
        expected += (2.0 * p * q + c1) / (p * p + q * q + c1);
    }
    expected /= 4.0;
    const ImageMetrics m = compareImages(a, b);
    ASSERT_TRUE(m.ssim.has_value());
    EXPECT_NEAR(*m.ssim, expected, 1e-6);
    EXPECT_NEAR(*m.ssimFull, expected, 1e-6);
}

TEST(ImageMetrics, SsimOfAKnownPair) {
    // x: a horizontal ramp x_i = i / 10 in every channel (11 x 11, one valid window); y = 1 - x.
    // Worked by hand with the separable Gaussian g (sigma 1.5): mean of both = 0.5 (symmetric
    // window), var = sum g_i (i - 5)^2 / 100 = S / 100, cov = -S / 100 where S = sum_i g_i (i-5)^2.
    // SSIM = (2 * 0.25 + C1)(-2 S/100 + C2) / ((0.5 + C1)(2 S/100 + C2)).
    Image x(11, 11);
    Image y(11, 11);
    for (int j = 0; j < 11; ++j) {
        for (int i = 0; i < 11; ++i) {
            const float v = static_cast<float>(i) / 10.0f;
            x.at(i, j) = vec4(v);
            y.at(i, j) = vec4(1.0f - v);
        }
    }
    double gsum = 0.0;
    double s = 0.0;
    for (int k = -5; k <= 5; ++k) {
        const double g = std::exp(-k * k / (2.0 * 1.5 * 1.5));
        gsum += g;
        s += g * k * k;
    }
    s /= gsum;
    const double var = s / 100.0;
    const double c1 = 1e-4;
    const double c2 = 9e-4;
    const double expected = (0.5 + c1) * (-2.0 * var + c2) / ((0.5 + c1) * (2.0 * var + c2));
    const auto got = ssimFull(x, y);
    ASSERT_TRUE(got.has_value());
    EXPECT_NEAR(*got, expected, 1e-4);
    EXPECT_LT(*got, 0.0);  // anti-correlated
    // A small perturbation keeps SSIM close to 1 but below it.
    Image z = x;
    z.at(5, 5) += vec4(0.05f);
    const auto near = ssimFull(x, z);
    EXPECT_LT(*near, 1.0);
    EXPECT_GT(*near, 0.9);
}

TEST(ImageMetrics, NonFiniteCountsAsFullError) {
    Image a(2, 1);
    Image b(2, 1);
    a.at(0, 0) = vec4(0.5f, 0.5f, 0.5f, 1.0f);
    b.at(0, 0) = vec4(std::nanf(""), 0.5f, 0.5f, 1.0f);
    const ImageMetrics m = compareImages(a, b);
    EXPECT_EQ(m.coveredPixels, 1u);
    EXPECT_NEAR(m.maxAbs, 1.0, 1e-12);
    EXPECT_TRUE(std::isfinite(m.rmse));
}

TEST(ImageMetrics, DifferenceImages) {
    Image a(2, 1);
    Image b(2, 1);
    a.at(0, 0) = vec4(0.5f, 0.5f, 0.5f, 1.0f);
    b.at(0, 0) = vec4(0.25f, 0.5f, 0.5f, 1.0f);
    b.at(1, 0) = vec4(0.2f, 0.2f, 0.2f, 0.2f);
    const Image d = signedDifference(a, b);
    EXPECT_EQ(d.at(0, 0), vec4(0.25f, 0.0f, 0.0f, 0.0f));
    EXPECT_EQ(d.at(1, 0), vec4(-0.2f));
    const Image v = differenceVisual(a, b, 4.0f);
    EXPECT_NEAR(v.at(0, 0).x, 0.25f, 1e-6f);  // mean 0.0625 * 4 -> red
    EXPECT_EQ(v.at(0, 0).z, 0.0f);
    EXPECT_NEAR(v.at(1, 0).z, 0.8f, 1e-6f);  // mean -0.2 * 4 -> blue
    EXPECT_EQ(v.at(1, 0).w, 1.0f);
}

}  // namespace
}  // namespace focal
