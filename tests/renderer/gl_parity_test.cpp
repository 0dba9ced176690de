// The GL backend against the CPU renderer (METHOD §8 "Backends"): every context mode the shader
// draws x front treatment x focal shape x focal mode on the phantom at 128^2, both reading the same
// CPU-built features: mean |difference| over covered pixels <= 0.5/255 and max <= 4/255 per channel
// outside the shape's rim, rim pixels over 4/255 counted and <= 0.5 % of the covered pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "renderer/core/camera.h"
#include "renderer/focal/focal_shape.h"
#include "renderer/gl/gl_renderer.h"
#include "tests/renderer/gl_test_context.h"
#include "tests/renderer/render_scene.h"

namespace focal::test {
namespace {

struct Parity {
    double covered = 0;
    double meanAbs = 0;         // over covered pixels and channels, in 1/255
    double maxAbs = 0;          // outside the rim, in 1/255
    std::uint64_t rimOver = 0;  // rim pixels with a channel over 4/255
};

// Pixels whose centre ray meets the shape differently from a 4-neighbour's: the shape's rim,
// where float and double ray set-ups may disagree on a hit.
std::vector<std::uint8_t> shapeRim(const FocalShape* shape, const Camera& camera, int w, int h) {
    std::vector<std::uint8_t> hit(static_cast<std::size_t>((w + 2) * (h + 2)), 0);
    std::vector<std::uint8_t> rim(static_cast<std::size_t>(w * h), 0);
    if (shape == nullptr) {
        return rim;
    }
    const CameraFrame cam = cameraFrame(camera, w, h);
    for (int y = -1; y <= h; ++y) {
        for (int x = -1; x <= w; ++x) {
            hit[static_cast<std::size_t>((y + 1) * (w + 2) + x + 1)] =
                shape->intersect(cam.rayD(x, y)).has_value() ? 1 : 0;
        }
    }
    auto at = [&](int x, int y) {
        return hit[static_cast<std::size_t>((y + 1) * (w + 2) + x + 1)];
    };
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const auto c = at(x, y);
            const bool edge =
                at(x - 1, y) != c || at(x + 1, y) != c || at(x, y - 1) != c || at(x, y + 1) != c;
            rim[static_cast<std::size_t>(y * w + x)] = edge ? 1 : 0;
        }
    }
    return rim;
}

Parity compare(const Image& cpu, const Image& gpu, const std::vector<std::uint8_t>& rim) {
    Parity p;
    double sum = 0;
    for (int y = 0; y < cpu.height(); ++y) {
        for (int x = 0; x < cpu.width(); ++x) {
            const vec4 a = cpu.at(x, y);
            const vec4 b = gpu.at(x, y);
            if (!(a.w > 1.0f / 255.0f) && !(b.w > 1.0f / 255.0f)) {
                continue;
            }
            p.covered += 1;
            double worst = 0;
            for (int c = 0; c < 4; ++c) {
                const double d = std::fabs(static_cast<double>(a[c]) - b[c]) * 255.0;
                sum += d;
                worst = std::max(worst, std::isfinite(d) ? d : 1e9);
            }
            if (std::getenv("FOCAL_GL_DEBUG") != nullptr && worst > 4.0) {
                std::printf("px %d,%d cpu %g %g %g %g gpu %g %g %g %g rim %d\n", x, y, a.x, a.y,
                            a.z, a.w, b.x, b.y, b.z, b.w,
                            rim[static_cast<std::size_t>(y * cpu.width() + x)]);
            }
            if (rim[static_cast<std::size_t>(y * cpu.width() + x)] != 0 && worst > 4.0) {
                ++p.rimOver;
            } else {
                p.maxAbs = std::max(p.maxAbs, worst);
            }
        }
    }
    p.meanAbs = p.covered > 0 ? sum / (4.0 * p.covered) : 0.0;
    return p;
}

FocalShape shapeOf(ShapeKind kind, const Volume& v) {
    Pose pose;
    pose.centreMm = v.centreWorld() + dvec3(4.0, -3.0, 2.0);
    const double r = v.boundingRadiusMm();
    pose.sizeMm = dvec3(0.55 * r, 0.45 * r, 0.6 * r);
    pose.rotation = rotationFromEulerDeg(dvec3(20.0, -35.0, 50.0));
    Wedge wedge;
    wedge.openingDeg = 120.0;
    wedge.profile = WedgeProfile::Sector;
    return FocalShape(pose, shapeParamsFor(kind, wedge));
}

class GlParity : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        scene = std::make_unique<Scene>(makePhantomScene(ivec3(64, 64, 32)));
    }
    static void TearDownTestSuite() { scene.reset(); }
    static std::unique_ptr<Scene> scene;
};
std::unique_ptr<Scene> GlParity::scene;

Parity renderBoth(gl::GlRenderer& gpu, const RenderInputs& in, const RenderSettings& s,
                  int size = 128) {
    Image a(size, size), b(size, size);
    FrameStats st;
    CpuRenderer cpu;
    cpu.render(in, s, a, st);
    gpu.render(in, s, PixelRegion::whole(), b, st);
    EXPECT_EQ(gpu.lastBackend(), "gl");
    return compare(a, b, shapeRim(CpuRenderer::activeShape(in, s), *in.camera, size, size));
}

void expectWithinTolerance(const Parity& p, const std::string& what) {
    EXPECT_GT(p.covered, 0.0) << what;
    EXPECT_LE(p.meanAbs, 0.5) << what;
    EXPECT_LE(p.maxAbs, 4.0) << what;
    EXPECT_LE(static_cast<double>(p.rimOver), 0.005 * p.covered) << what;
}

// One test per context mode, so that ctest runs them in parallel.
class GlParityMatrix : public GlParity, public ::testing::WithParamInterface<ContextMode> {};

TEST_P(GlParityMatrix, EveryFrontShapeAndFocalMode) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    const ContextMode m = GetParam();
    const FrontTreatment fronts[] = {FrontTreatment::Composite, FrontTreatment::Ghost,
                                     FrontTreatment::Cut};
    const ShapeKind shapes[] = {ShapeKind::Sphere, ShapeKind::Ellipsoid, ShapeKind::Box,
                                ShapeKind::Cylinder, ShapeKind::Wedge};
    const FocalMode focalModes[] = {FocalMode::Dvr, FocalMode::Mip, FocalMode::Iso};
    double worstMean = 0, worstMax = 0;
    std::uint64_t rimExcluded = 0;
    int cases = 0;
    for (FrontTreatment f : fronts) {
        if (m == ContextMode::Off && f != FrontTreatment::Composite) {
            continue;  // no context: the front treatment changes nothing
        }
        for (ShapeKind k : shapes) {
            for (FocalMode fm : focalModes) {
                RenderSettings s;
                s.context.mode = m;
                s.context.front = f;
                s.context.shading = m == ContextMode::Dvr;
                s.focal.mode = fm;
                s.sampling.stepMm = 1.0f;
                s.sampling.seed = 7;
                const FocalShape shape = shapeOf(k, *scene->volume);
                RenderInputs in = scene->inputs();
                in.focalShape = &shape;
                const Parity p = renderBoth(gpu, in, s);
                const std::string what =
                    std::string(toString(m)) + " / " + std::string(toString(f)) + " / " +
                    std::string(toString(k)) + " / " + std::string(toString(fm));
                expectWithinTolerance(p, what);
                worstMean = std::max(worstMean, p.meanAbs);
                worstMax = std::max(worstMax, p.maxAbs);
                rimExcluded += p.rimOver;
                ++cases;
            }
        }
    }
    std::printf(
        "gl_parity %s: %d cases, worst mean %.2e/255, worst max %.2e/255, %llu rim "
        "pixels excluded (%s)\n",
        std::string(toString(m)).c_str(), cases, worstMean, worstMax,
        static_cast<unsigned long long>(rimExcluded), ctx->describe().c_str());
}

INSTANTIATE_TEST_SUITE_P(ContextModes, GlParityMatrix,
                         ::testing::Values(ContextMode::Boundary, ContextMode::Dmip,
                                           ContextMode::Iso, ContextMode::Dvr, ContextMode::Off),
                         [](const auto& p) { return std::string(toString(p.param)); });

TEST_F(GlParity, SoftMaskOrthographicNoJitterAndLabels) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    RenderSettings s;
    s.context.boundary.softMask = true;
    s.context.shading = true;
    s.sampling.jitter = false;
    s.sampling.stepMm = 0.7f;
    s.focal.outlineWidthPx = 2.5f;
    TransferFunction focal = scene->focalTf;
    TfObject liver;
    liver.kind = TfObjectKind::Label;
    liver.label = 1;
    liver.colour = vec3(0.9f, 0.3f, 0.2f);
    liver.opacity = 0.4f;
    focal.objects.push_back(liver);
    TfObject band;
    band.loHu = 100.0f;
    band.hiHu = 250.0f;
    band.softEdgeHu = 30.0f;
    band.colour = vec3(0.2f, 0.9f, 0.3f);
    band.opacity = 0.6f;
    focal.objects.push_back(band);
    const FocalShape shape = shapeOf(ShapeKind::Box, *scene->volume);
    RenderInputs in = scene->inputs();
    in.focalTf = &focal;
    in.focalShape = &shape;
    Camera ortho = orthoCamera(dvec3(0.3, 1.0, -0.4), 2.2 * scene->volume->boundingRadiusMm());
    ortho.targetMm = scene->volume->centreWorld();
    ortho.eyeMm += ortho.targetMm;
    in.camera = &ortho;
    expectWithinTolerance(renderBoth(gpu, in, s), "soft mask, orthographic, labels, outline");
}

TEST_F(GlParity, EditsGiveTheImageOfAFreshRenderer) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer used(*ctx);
    RenderSettings s;
    FocalShape shape = shapeOf(ShapeKind::Sphere, *scene->volume);
    RenderInputs in = scene->inputs();
    in.focalShape = &shape;
    Image img(96, 96);
    FrameStats st;
    used.render(in, s, PixelRegion::whole(), img, st);
    // A TF edit, a focal move and new features (a tau change): the same renderer again.
    TransferFunction edited = scene->focalTf;
    for (TfPoint& p : edited.points) {
        p.alpha = std::min(1.0f, p.alpha * 1.7f);
    }
    Pose moved = shape.pose();
    moved.centreMm += dvec3(-6.0, 5.0, 1.0);
    shape.setPose(moved);
    FeatureSettings fs;
    fs.tauMode = TauMode::Percentile;
    fs.tau = 80.0;
    FeatureRequest req;
    req.mask = true;
    req.gradient = true;
    const FeatureVolumesPtr features = FeatureVolumes::build(scene->volume, fs, req);
    in.focalTf = &edited;
    in.features = features.get();
    in.bricks = nullptr;
    used.render(in, s, PixelRegion::whole(), img, st);
    gl::GlRenderer fresh(*ctx);
    Image ref(96, 96);
    fresh.render(in, s, PixelRegion::whole(), ref, st);
    EXPECT_TRUE(bitIdentical(img, ref));
}

TEST_F(GlParity, RegionLeavesOtherPixelsAndMatchesTheWholeFrame) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    RenderSettings s;
    RenderInputs in = scene->inputs();
    Image whole(80, 60), part(80, 60);
    FrameStats st;
    gpu.render(in, s, PixelRegion::whole(), whole, st);
    part.clear(vec4(0.25f));
    gpu.render(in, s, PixelRegion{10, 7, 50, 41}, part, st);
    for (int y = 0; y < 60; ++y) {
        for (int x = 0; x < 80; ++x) {
            const bool inside = x >= 10 && x < 50 && y >= 7 && y < 41;
            const vec4 expect = inside ? whole.at(x, y) : vec4(0.25f);
            ASSERT_EQ(part.at(x, y), expect) << x << "," << y;
        }
    }
}

TEST_F(GlParity, SkippingOnEqualsOffBitForBit) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    const FocalShape shape = shapeOf(ShapeKind::Cylinder, *scene->volume);
    for (ContextMode m : {ContextMode::Boundary, ContextMode::Dvr, ContextMode::Dmip}) {
        RenderSettings on;
        on.context.mode = m;
        on.sampling.stepMm = 0.8f;
        RenderSettings off = on;
        off.skip.bricks = false;
        RenderInputs in = scene->inputs();
        in.focalShape = &shape;
        Image a(64, 64), b(64, 64);
        FrameStats st;
        gpu.render(in, on, PixelRegion::whole(), a, st);
        gpu.render(in, off, PixelRegion::whole(), b, st);
        EXPECT_TRUE(bitIdentical(a, b)) << toString(m);
    }
}

TEST_F(GlParity, GpuFeaturesGiveTheCpuFeaturesImage) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    gl::GlFeatureBuilder features(*ctx);
    FeatureSettings fs;
    fs.sigmaMm = 1.0;
    fs.tauMode = TauMode::Percentile;
    fs.tau = 85.0;
    features.build(*scene->volume, fs);
    gpu.setGpuFeatures(&features);
    FeatureRequest req;
    req.mask = true;
    req.gradient = true;
    const FeatureVolumesPtr cpuFeatures = FeatureVolumes::build(scene->volume, fs, req);
    const FocalShape shape = shapeOf(ShapeKind::Ellipsoid, *scene->volume);
    for (ContextMode m : {ContextMode::Boundary, ContextMode::Dmip}) {
        RenderSettings s;
        s.context.mode = m;
        s.context.shading = true;
        RenderInputs in = scene->inputs();
        in.features = cpuFeatures.get();
        in.bricks = nullptr;
        in.focalShape = &shape;
        Image a(96, 96), b(96, 96);
        FrameStats st;
        CpuRenderer cpu;
        cpu.render(in, s, a, st);
        in.features = nullptr;  // the GL frame reads the GPU's features alone
        gpu.render(in, s, PixelRegion::whole(), b, st);
        EXPECT_EQ(gpu.lastBackend(), "gl");
        expectWithinTolerance(compare(a, b, std::vector<std::uint8_t>(96 * 96, 0)),
                              std::string("GPU features, ") + std::string(toString(m)));
        // The same GL frame from the CPU's features: bit for bit (the features are identical).
        gl::GlRenderer plain(*ctx);
        Image c(96, 96);
        in.features = cpuFeatures.get();
        plain.render(in, s, PixelRegion::whole(), c, st);
        EXPECT_TRUE(bitIdentical(b, c)) << toString(m);
    }
}

TEST_F(GlParity, DebugViewsDepthGradientAndMask) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    const FocalShape shape = shapeOf(ShapeKind::Box, *scene->volume);
    for (DebugView view : {DebugView::Depth, DebugView::GradientMagnitude, DebugView::Mask}) {
        for (ContextMode m : {ContextMode::Boundary, ContextMode::Iso, ContextMode::Off}) {
            RenderSettings s;
            s.debug = view;
            s.context.mode = m;
            RenderInputs in = scene->inputs();
            in.focalShape = &shape;
            expectWithinTolerance(renderBoth(gpu, in, s, 96),
                                  std::string(toString(view)) + " / " + std::string(toString(m)));
        }
    }
}

TEST_F(GlParity, UnsupportedSettingsFallBackToTheCpuImage) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    RenderSettings s;
    s.debug = DebugView::SamplesPerPixel;
    RenderInputs in = scene->inputs();
    Image a(48, 48), b(48, 48);
    FrameStats st;
    CpuRenderer cpu;
    cpu.render(in, s, a, st);
    gpu.render(in, s, PixelRegion::whole(), b, st);
    EXPECT_NE(gpu.lastBackend().find("cpu (fall-back: debug view samples"), std::string::npos)
        << gpu.lastBackend();
    EXPECT_TRUE(bitIdentical(a, b));
}

TEST(GlContext, ForcedFailureNamesTheCause) {
    ::setenv("FOCAL_GL_FAIL", "context", 1);
    try {
        gl::GlContext::createHeadless();
        ADD_FAILURE() << "context created despite FOCAL_GL_FAIL=context";
    } catch (const gl::GlError& e) {
        EXPECT_NE(std::string(e.what()).find("FOCAL_GL_FAIL"), std::string::npos) << e.what();
    }
    ::unsetenv("FOCAL_GL_FAIL");
}

}  // namespace
}  // namespace focal::test
