// The GL backend against the CPU renderer (METHOD §8 "Backends"): every context mode the shader
// draws x front treatment x focal shape x focal mode on the phantom at 128^2, both reading the same
// CPU-built features: mean |difference| over covered pixels <= 0.5/255 and max <= 4/255 per channel
// outside the shape's rim, rim pixels over 4/255 counted and <= 0.5 % of the covered pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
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

// The skip rule as GlRenderer documents it, on the host: boundary and dvr see a brick with a
// finite range the TF does not map to zero (boundary: and a mask voxel), dmip one with a mask voxel
// and a range above the window's L; the focal dvr mode by its own TF.
std::vector<std::uint8_t> hostSkipTables(const BrickGrid& g, const RenderSettings& s,
                                         const TransferFunction& ctxTf,
                                         const TransferFunction& focTf) {
    const TfLut ctx(ctxTf), foc(focTf);
    std::vector<std::uint8_t> c(static_cast<std::size_t>(g.brickCount()));
    std::vector<std::uint8_t> f(c.size());
    for (int id = 0; id < g.brickCount(); ++id) {
        const BrickInfo& b = g.brick(id);
        const bool finite = b.minValue <= b.maxValue;
        const bool visible =
            s.context.mode == ContextMode::Dmip
                ? b.anyMask && (!b.allFinite || b.maxValue > s.context.dmip.windowLoHu)
                : finite && !ctx.transparentOver(b.minValue, b.maxValue) &&
                      (s.context.mode != ContextMode::Boundary || !g.hasMask() || b.anyMask);
        c[static_cast<std::size_t>(id)] = visible ? 1 : 0;
        f[static_cast<std::size_t>(id)] =
            finite && !foc.transparentOver(b.minValue, b.maxValue) ? 1 : 0;
    }
    const std::vector<std::uint8_t> dc = brickSkipDistances(g, c);
    const std::vector<std::uint8_t> df = brickSkipDistances(g, f);
    std::vector<std::uint8_t> out(2 * c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
        out[2 * i] = dc[i];
        out[2 * i + 1] = df[i];
    }
    return out;
}

TEST_F(GlParity, GpuSkipTablesEqualTheHostRuleAndDistances) {
    FOCAL_REQUIRE_GL();
    gl::GlSkipTables tables(*ctx);
    const BrickGrid& g = scene->bricks;
    ASSERT_FALSE(g.empty());
    // A narrow focal TF, so that many bricks are invisible to it and distances reach beyond 1.
    TransferFunction narrow = scene->focalTf;
    narrow.points = {
        {1000.0f, vec3(1.0f), 0.0f}, {1100.0f, vec3(1.0f), 0.5f}, {1200.0f, vec3(1.0f), 0.0f}};
    narrow.objects.clear();
    int distinctDistances = 0;
    for (ContextMode m : {ContextMode::Boundary, ContextMode::Dvr, ContextMode::Dmip}) {
        RenderSettings s;
        s.context.mode = m;
        s.focal.mode = FocalMode::Dvr;
        tables.update(gl::skipTablesKey(g, s, scene->contextTf, narrow, true));
        const std::vector<std::uint8_t> gpu = tables.readBack();
        const std::vector<std::uint8_t> host = hostSkipTables(g, s, scene->contextTf, narrow);
        ASSERT_EQ(gpu.size(), host.size()) << toString(m);
        EXPECT_TRUE(gpu == host) << toString(m);
        std::vector<bool> seen(256, false);
        for (std::uint8_t d : host) {
            seen[d] = true;
        }
        distinctDistances = std::max(distinctDistances,
                                     static_cast<int>(std::count(seen.begin(), seen.end(), true)));
    }
    EXPECT_GE(distinctDistances, 3) << "the scene must exercise distances beyond 0 and 1";
}

TEST_F(GlParity, SkipTablesAreRebuiltOnlyWhenWhatTheyReadChanges) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    RenderSettings s;
    s.context.mode = ContextMode::Dvr;
    s.sampling.stepMm = 0.8f;
    const FocalShape shape = shapeOf(ShapeKind::Sphere, *scene->volume);
    RenderInputs in = scene->inputs();
    in.focalShape = &shape;
    Image img(32, 32);
    FrameStats st;
    gpu.render(in, s, PixelRegion::whole(), img, st);
    const int first = gpu.skipTables().builds();
    EXPECT_EQ(first, 1);
    Camera moved = scene->camera;
    moved.eyeMm += dvec3(5.0, 0.0, 0.0);
    in.camera = &moved;
    FocalShape shifted = shape;
    Pose pose = shifted.pose();
    pose.centreMm += dvec3(3.0, 0.0, 0.0);
    shifted.setPose(pose);
    in.focalShape = &shifted;
    gpu.render(in, s, PixelRegion::whole(), img, st);
    EXPECT_EQ(gpu.skipTables().builds(), first) << "a camera or focal move rebuilt the tables";
    TransferFunction edited = scene->contextTf;
    edited.points.front().alpha = 0.5f;  // opaque from the lowest value: every brick visible
    in.contextTf = &edited;
    gpu.render(in, s, PixelRegion::whole(), img, st);
    EXPECT_EQ(gpu.skipTables().builds(), first + 1) << "a TF edit did not rebuild the tables";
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

TEST_F(GlParity, DmipOfGradientMagnitudeIsDrawnOnTheGpu) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    FeatureSettings fs;
    fs.contourSource = ContourSource::GradientMagnitude;
    const FeatureVolumesPtr features =
        FeatureVolumes::build(scene->volume, fs, FeatureRequest{true, true});
    ASSERT_TRUE(features->hasMagnitude());
    const BrickGrid bricks = BrickGrid::build(*scene->volume, features.get());
    RenderSettings s;
    s.context.mode = ContextMode::Dmip;
    s.context.dmip.windowLoHu = 20.0f;  // |g| in HU/mm
    s.context.dmip.windowHiHu = 300.0f;
    RenderInputs in = scene->inputs();
    in.features = features.get();
    in.bricks = &bricks;
    expectWithinTolerance(renderBoth(gpu, in, s, 40), "dmip of |g|");
    // Skipping judges dmip-of-|g| bricks by the mask only, so it still changes no pixel.
    RenderSettings off = s;
    off.skip.bricks = false;
    Image a(48, 48), b(48, 48);
    FrameStats st;
    gpu.render(in, s, PixelRegion::whole(), a, st);
    gpu.render(in, off, PixelRegion::whole(), b, st);
    EXPECT_TRUE(bitIdentical(a, b));
}

TEST_F(GlParity, DepthChannelIsTheCpuFirstHit) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    const FocalShape shape = shapeOf(ShapeKind::Sphere, *scene->volume);
    for (ContextMode m : {ContextMode::Dvr, ContextMode::Iso}) {
        RenderSettings s;
        s.context.mode = m;
        RenderInputs in = scene->inputs();
        in.focalShape = &shape;
        Image a(40, 40, true), b(40, 40, true);
        FrameStats st;
        CpuRenderer cpu;
        cpu.render(in, s, a, st);
        gpu.render(in, s, PixelRegion::whole(), b, st);
        ASSERT_EQ(gpu.lastBackend(), "gl");
        int hits = 0, disagree = 0;
        for (int y = 0; y < 40; ++y) {
            for (int x = 0; x < 40; ++x) {
                const float da = a.depthAt(x, y), db = b.depthAt(x, y);
                if (std::isinf(da) != std::isinf(db)) {
                    ++disagree;  // a ray whose transmittance crosses 0.5 at one cell's rounding
                } else if (!std::isinf(da)) {
                    ++hits;
                    EXPECT_NEAR(da, db, 1e-3f) << toString(m) << " at " << x << "," << y;
                }
            }
        }
        EXPECT_GT(hits, 100) << toString(m);
        EXPECT_LE(disagree, 8) << toString(m);  // 0.5 % of the pixels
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

TEST_F(GlParity, Float32VolumeIsExactAndTheOtherFormatsStayWithinTolerance) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    RenderSettings s;
    s.context.mode = ContextMode::Boundary;
    s.context.shading = true;
    const FocalShape shape = shapeOf(ShapeKind::Sphere, *scene->volume);
    RenderInputs in = scene->inputs();
    in.focalShape = &shape;
    Image exact(24, 24);
    FrameStats st;
    gpu.render(in, s, PixelRegion::whole(), exact, st);
    ASSERT_EQ(gpu.lastBackend(), "gl");
    gl::GlRendererOptions o;
    o.volume = gl::GlVolumeFormat::Float32;
    gpu.setOptions(o);
    Image img(24, 24);
    gpu.render(in, s, PixelRegion::whole(), img, st);
    EXPECT_TRUE(bitIdentical(exact, img)) << "R32F holds every int16 exactly";
    for (int variant = 0; variant < 3; ++variant) {
        gl::GlRendererOptions v;
        v.volume = variant == 0 ? gl::GlVolumeFormat::Snorm16 : gl::GlVolumeFormat::Int16;
        v.gradient = variant == 1 ? gl::GlGradientFormat::Snorm16 : gl::GlGradientFormat::Int16;
        v.hardwareFilter = variant == 2;
        gpu.setOptions(v);
        const Parity p = renderBoth(gpu, in, s, 24);
        expectWithinTolerance(p, "variant " + std::to_string(variant));
    }
    EXPECT_THROW(gl::parseGlVolumeFormat("r16"), std::invalid_argument);
    EXPECT_EQ(gl::parseGlGradientFormat("snorm16"), gl::GlGradientFormat::Snorm16);
}

TEST_F(GlParity, VolumeOverTheMemoryBudgetFallsBackWithTheNumbers) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    RenderSettings s;
    s.context.mode = ContextMode::Dvr;
    const RenderInputs in = scene->inputs();
    const std::uint64_t need = gl::GlRenderer::textureBytes(in);
    ASSERT_GT(need, 1u << 20);
    gpu.setMemoryBudgetBytes(need - 1);
    Image a(48, 48), b(48, 48);
    FrameStats st;
    CpuRenderer cpu;
    cpu.render(in, s, a, st);
    gpu.render(in, s, PixelRegion::whole(), b, st);
    EXPECT_NE(gpu.lastBackend().find("of GPU textures, over the budget of"), std::string::npos)
        << gpu.lastBackend();
    EXPECT_NE(gpu.lastBackend().find("64x64x32 needs"), std::string::npos) << gpu.lastBackend();
    EXPECT_TRUE(bitIdentical(a, b));
    gpu.setMemoryBudgetBytes(need);
    gpu.render(in, s, PixelRegion::whole(), b, st);
    EXPECT_EQ(gpu.lastBackend(), "gl");
}

TEST_F(GlParity, LostContextFallsBackForGoodAndSaysSo) {
    FOCAL_REQUIRE_GL();
    gl::GlRenderer gpu(*ctx);
    RenderSettings s;
    s.context.mode = ContextMode::Dvr;
    const RenderInputs in = scene->inputs();
    Image a(48, 48), b(48, 48);
    FrameStats st;
    CpuRenderer cpu;
    cpu.render(in, s, a, st);
    ::setenv("FOCAL_GL_FAIL", "lost", 1);
    gpu.render(in, s, PixelRegion::whole(), b, st);
    ::unsetenv("FOCAL_GL_FAIL");
    EXPECT_TRUE(gpu.contextLost());
    EXPECT_NE(gpu.lastBackend().find("cpu (fall-back: the GL context was lost"), std::string::npos)
        << gpu.lastBackend();
    EXPECT_TRUE(bitIdentical(a, b));
    // The loss stays: the next frame is the fall-back's too.
    gpu.render(in, s, PixelRegion::whole(), b, st);
    EXPECT_TRUE(gpu.contextLost());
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
