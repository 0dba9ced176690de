// Focal outline (docs/FOCAL.md): the drawn pixels are exactly the inner rim of the footprint found
// by an independent per-pixel brute-force ray-vs-shape test (disc of max(1, w) px, 4-neighbours
// at w = 1, pixels past the image edge included), width 0 draws nothing, 1 vs 8 threads identical.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>
#include <random>
#include <vector>

#include "renderer/focal/focal_footprint.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

using test::Scene;

constexpr int kSize = 128;

const Scene& phantomScene() {
    static const Scene scene = test::makePhantomScene(ivec3(64, 64, 32));
    return scene;
}

bool sameBits(const vec4& a, const vec4& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// Brute force, independent of focal_footprint.cpp: every pixel of the image grown by the reach
// is tested with the renderer's ray; a rim pixel is in the image and the footprint and has a
// pixel of the disc outside the footprint.
std::vector<std::uint8_t> bruteRim(const FocalShape& shape, const Camera& camera, float widthPx) {
    const double r = std::max(1.0, static_cast<double>(widthPx));
    const int reach = static_cast<int>(std::ceil(r));
    const int n = kSize + 2 * reach;
    const CameraFrame cf = cameraFrame(camera, kSize, kSize);
    std::vector<std::uint8_t> in(static_cast<std::size_t>(n * n), 0);
    for (int y = -reach; y < kSize + reach; ++y) {
        for (int x = -reach; x < kSize + reach; ++x) {
            in[static_cast<std::size_t>((y + reach) * n + x + reach)] =
                shape.intersect(cf.rayD(x, y)).has_value() ? 1 : 0;
        }
    }
    auto at = [&](int x, int y) {
        return in[static_cast<std::size_t>((y + reach) * n + x + reach)];
    };
    std::vector<std::uint8_t> rim(static_cast<std::size_t>(kSize * kSize), 0);
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            if (at(x, y) == 0) {
                continue;
            }
            bool edge = false;
            for (int dy = -reach; dy <= reach; ++dy) {
                for (int dx = -reach; dx <= reach; ++dx) {
                    if ((dx != 0 || dy != 0) && dx * dx + dy * dy <= r * r &&
                        at(x + dx, y + dy) == 0) {
                        edge = true;
                    }
                }
            }
            rim[static_cast<std::size_t>(y * kSize + x)] = edge ? 1 : 0;
        }
    }
    return rim;
}

struct Case {
    const char* name;
    FocalShape shape;
};

std::vector<Case> cases(const Scene& sc) {
    const dvec3 c = sc.volume->centreWorld();
    const glm::dquat tilt = rotationFromEulerDeg(dvec3(20.0, 35.0, -10.0));
    return {
        {"sphere",
         FocalShape(Pose{c + dvec3(-15.0, 0.0, 10.0), {1, 0, 0, 0}, dvec3(60.0)}, Sphere{})},
        {"rotated box", FocalShape(Pose{c, tilt, dvec3(50.0, 30.0, 40.0)}, Box{})},
        {"wedge", FocalShape(Pose{c, tilt, dvec3(60.0, 60.0, 40.0)}, Wedge{120.0})},
        // Cut by the image edge: the rim must not run along the border.
        {"sphere off the edge",
         FocalShape(Pose{c + dvec3(120.0, 0.0, 50.0), {1, 0, 0, 0}, dvec3(120.0)}, Sphere{})},
    };
}

TEST(FocalOutline, DrawnPixelsAreExactlyTheBruteForceRim) {
    const Scene& sc = phantomScene();
    CpuRenderer r;
    const vec4 magenta(1.0f, 0.0f, 1.0f, 1.0f);
    for (ContextMode mode : {ContextMode::Boundary, ContextMode::Off}) {
        for (const Case& k : cases(sc)) {
            RenderInputs in = sc.inputs();
            in.focalShape = &k.shape;
            RenderSettings plain;
            plain.context.mode = mode;
            Image base(kSize, kSize);
            FrameStats st;
            r.render(in, plain, base, st);
            // Every width on the cheap context-off frames; two over the boundary context.
            const std::vector<float> widths = mode == ContextMode::Off
                                                  ? std::vector<float>{1.0f, 1.5f, 2.5f, 4.0f}
                                                  : std::vector<float>{1.0f, 2.5f};
            for (float width : widths) {
                RenderSettings s = plain;
                s.focal.outlineWidthPx = width;
                s.focal.outlineColour = vec3(1.0f, 0.0f, 1.0f);
                Image img(kSize, kSize);
                r.render(in, s, img, st);
                const std::vector<std::uint8_t> rim = bruteRim(k.shape, sc.camera, width);
                int rimCount = 0;
                int edgeFootprint = 0;
                int mismatches = 0;
                const CameraFrame cf = cameraFrame(sc.camera, kSize, kSize);
                for (int y = 0; y < kSize; ++y) {
                    for (int x = 0; x < kSize; ++x) {
                        const bool onRim = rim[static_cast<std::size_t>(y * kSize + x)] != 0;
                        rimCount += onRim ? 1 : 0;
                        const bool ok = onRim ? sameBits(img.at(x, y), magenta)
                                              : sameBits(img.at(x, y), base.at(x, y));
                        mismatches += ok ? 0 : 1;
                        if ((x == kSize - 1 || y == 0) && !onRim &&
                            k.shape.intersect(cf.rayD(x, y)).has_value()) {
                            ++edgeFootprint;
                        }
                    }
                }
                EXPECT_EQ(mismatches, 0) << toString(mode) << " " << k.name << " w=" << width;
                EXPECT_GT(rimCount, 40) << k.name;
                if (std::string(k.name) == "sphere off the edge") {
                    EXPECT_GT(edgeFootprint, 4) << "no rim along the image border";
                }
                EXPECT_TRUE(test::invariantHolds(img));
            }
        }
    }
}

TEST(FocalOutline, WidthZeroDrawsNothingAndSubPixelWidthsBlend) {
    const Scene& sc = phantomScene();
    CpuRenderer r;
    const Case k = cases(sc)[0];
    RenderInputs in = sc.inputs();
    in.focalShape = &k.shape;
    RenderSettings plain;
    Image base(kSize, kSize);
    FrameStats st;
    r.render(in, plain, base, st);

    RenderSettings zero = plain;
    zero.focal.outlineWidthPx = 0.0f;
    zero.focal.outlineColour = vec3(0.0f, 1.0f, 0.0f);
    Image none(kSize, kSize);
    r.render(in, zero, none, st);
    EXPECT_TRUE(test::bitIdentical(none, base));

    // 0.5 px: the 4-neighbour rim at half opacity, composited over the pixel.
    RenderSettings half = zero;
    half.focal.outlineWidthPx = 0.5f;
    Image img(kSize, kSize);
    r.render(in, half, img, st);
    const std::vector<std::uint8_t> rim = bruteRim(k.shape, sc.camera, 1.0f);
    int rimCount = 0;
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const vec4 p = base.at(x, y);
            const vec4 q = img.at(x, y);
            if (rim[static_cast<std::size_t>(y * kSize + x)] == 0) {
                EXPECT_TRUE(sameBits(p, q)) << x << "," << y;
                continue;
            }
            ++rimCount;
            EXPECT_NEAR(q.x, 0.5f * p.x, 1e-6f);
            EXPECT_NEAR(q.y, 0.5f + 0.5f * p.y, 1e-6f);
            EXPECT_NEAR(q.z, 0.5f * p.z, 1e-6f);
            EXPECT_NEAR(q.w, 0.5f + 0.5f * p.w, 1e-6f);
        }
    }
    EXPECT_GT(rimCount, 40);
    EXPECT_TRUE(test::invariantHolds(img));
}

TEST(FocalOutline, OneAndEightThreadsGiveIdenticalBits) {
    const Scene& sc = phantomScene();
    CpuRenderer r;
    for (const Case& k : cases(sc)) {
        RenderInputs in = sc.inputs();
        in.focalShape = &k.shape;
        RenderSettings s;
        s.focal.outlineWidthPx = 2.0f;
        Image a(kSize, kSize), b(kSize, kSize);
        FrameStats sa, sb;
        {
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            r.render(in, s, a, sa);
        }
        {
            tbb::global_control eight(tbb::global_control::max_allowed_parallelism, 8);
            r.render(in, s, b, sb);
        }
        EXPECT_TRUE(test::bitIdentical(a, b)) << k.name;
        EXPECT_EQ(sa.counters.cellsSampled, sb.counters.cellsSampled);
    }
}

// outlineRim on synthetic masks (random blobs, mask touching its domain edge) vs the disc test.
TEST(FocalOutline, RimOfRandomMasksMatchesTheDiscDefinition) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> coin(0, 9);
    for (float width : {0.5f, 1.0f, 1.7f, 3.0f}) {
        const int w = 40;
        const int h = 30;
        PixelMask m(PixelRect{-3, -3, w + 3, h + 3});
        for (int y = -3; y < h + 3; ++y) {
            for (int x = -3; x < w + 3; ++x) {
                const int dx = x - 20;
                const int dy = y - 14;
                const bool blob = dx * dx + 2 * dy * dy < 600;  // reaches past the domain
                m.set(x, y, blob && coin(rng) != 0);            // holes make many short runs
            }
        }
        const PixelMask rim = outlineRim(m, w, h, width);
        const double r = std::max(1.0, static_cast<double>(width));
        const int reach = static_cast<int>(std::ceil(r));
        int count = 0;
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                bool edge = false;
                if (m.test(x, y)) {
                    for (int dy = -reach; dy <= reach; ++dy) {
                        for (int dx = -reach; dx <= reach; ++dx) {
                            edge = edge || ((dx != 0 || dy != 0) && dx * dx + dy * dy <= r * r &&
                                            !m.test(x + dx, y + dy));
                        }
                    }
                }
                EXPECT_EQ(rim.test(x, y), edge) << x << "," << y << " w=" << width;
                count += edge ? 1 : 0;
            }
        }
        EXPECT_GT(count, 50);
    }
    EXPECT_TRUE(outlineRim(PixelMask(PixelRect{0, 0, 8, 8}), 8, 8, 0.0f).bounds().empty());
}

}  // namespace
}  // namespace focal
