// Empty-space skipping (METHOD §7): with bricks on and off every mode gives the same image bit for
// bit (jitter on, focal sphere present), and on a bone-only DVR scene at least half of the brick
// runs the rays visit are skipped, with correspondingly fewer cells sampled; plus the stress
// regressions: a step TF's LUT below its jump, iso bricks holding NaN or Inf voxels, voxel ranges
// whose lerp overflows and LUT grids wider than float.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "renderer/sampling/chunk_sampler.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

using test::Scene;

Scene makePhantomScene() {
    return test::makePhantomScene(ivec3(80, 80, 30));
}

// The chunked SIMD sampling (simd/chunk_sampler) changes no bit of any mode's picture, with and
// without skipping, shading, a ghosted front and soft or hard masks.
TEST(Skipping, SimdChunksEqualTheScalarPathBitForBit) {
    if (!kernel::chunkSimdAvailable()) {
        GTEST_SKIP() << "SKIPPED: this CPU has no AVX-512; only the scalar path runs here";
    }
    const Scene sc = makePhantomScene();
    const FocalShape sphere(
        Pose{sc.volume->centreWorld() + dvec3(-25.0, 0.0, 10.0), {1, 0, 0, 0}, dvec3(50.0)},
        Sphere{});
    for (ContextMode mode :
         {ContextMode::Boundary, ContextMode::Dmip, ContextMode::Iso, ContextMode::Dvr}) {
        for (int variant = 0; variant < 4; ++variant) {
            RenderSettings s;
            s.context.mode = mode;
            s.context.shading = variant == 1;
            s.focal.shading = variant == 2;
            s.context.boundary.softMask = variant == 3;
            s.context.front = variant == 2 ? FrontTreatment::Ghost : FrontTreatment::Auto;
            s.skip.bricks = variant != 3;
            s.sampling.stepMm = 0.6f;
            RenderInputs in = sc.inputs();
            in.focalShape = &sphere;
            CpuRenderer r;
            CpuRenderer scalarRenderer(CpuRendererOptions{.simd = false});
            Image simd(48, 48), scalar(48, 48);
            FrameStats a, b;
            r.render(in, s, simd, a);
            scalarRenderer.render(in, s, scalar, b);
            EXPECT_TRUE(test::bitIdentical(simd, scalar))
                << toString(mode) << " variant " << variant;
            EXPECT_EQ(a.counters.cellsSampled, b.counters.cellsSampled);
        }
    }
}

TEST(Skipping, OnEqualsOffBitForBitInEveryMode) {
    const Scene sc = makePhantomScene();
    const FocalShape sphere(
        Pose{sc.volume->centreWorld() + dvec3(-25.0, 0.0, 10.0), {1, 0, 0, 0}, dvec3(50.0)},
        Sphere{});
    for (ContextMode mode : {ContextMode::Boundary, ContextMode::Dmip, ContextMode::Iso,
                             ContextMode::Dvr, ContextMode::Off}) {
        for (FocalMode fm : {FocalMode::Dvr, FocalMode::Mip, FocalMode::Iso}) {
            RenderSettings s;
            s.context.mode = mode;
            s.context.iso.valueHu = 150.0f;
            s.context.iso.opacity = 0.7f;
            s.focal.mode = fm;
            s.focal.iso.valueHu = 250.0f;
            s.sampling.stepMm = 1.0f;
            RenderInputs in = sc.inputs();
            in.focalShape = &sphere;
            CpuRenderer r;
            Image on(48, 48), off(48, 48);
            FrameStats son, soff;
            r.render(in, s, on, son);
            s.skip.bricks = false;
            r.render(in, s, off, soff);
            EXPECT_TRUE(test::bitIdentical(on, off)) << toString(mode) << "/" << toString(fm);
            EXPECT_EQ(soff.counters.cellsSkipped, 0u);
            EXPECT_LE(son.counters.cellsSampled, soff.counters.cellsSampled);
        }
    }
}

// The renderer remembers the last brick tables it built (they cost a focal move 5 %): every frame
// still skips exactly what its own grid, mode and TFs allow. A sequence that returns to earlier
// inputs, changes one TF at a time, and swaps in another grid of the same size, each frame equal
// to skipping off bit for bit and with the visible-brick count its inputs give afresh.
TEST(Skipping, RememberedBrickTablesFollowGridModeAndTransferFunctions) {
    const Scene a = makePhantomScene();
    Scene b = a;  // the same size, other voxels: everything 300 HU brighter
    std::vector<std::int16_t> brighter = a.volume->int16Voxels();
    for (std::int16_t& v : brighter) {
        v = static_cast<std::int16_t>(std::min(3000, v + 300));
    }
    b.volume = Volume::fromInt16(a.volume->geometry(), std::move(brighter));
    b.prepare(RenderSettings{}, true);
    ASSERT_EQ(a.bricks.brickCounts(), b.bricks.brickCounts());
    ASSERT_FALSE(a.bricks == b.bricks);
    // Two focal TFs: one that sees bone alone, and the scene's (contrast vessels and bone), which
    // sees bricks the other may skip.
    TransferFunction boneFocal;
    boneFocal.points = {TfPoint{999.0f, vec3(1.0f), 0.0f}, TfPoint{1000.0f, vec3(1.0f), 0.5f},
                        TfPoint{3000.0f, vec3(1.0f), 0.5f}};
    const FocalShape sphere(Pose{a.volume->centreWorld(), {1, 0, 0, 0}, dvec3(60.0)}, Sphere{});
    struct Frame {
        const Scene* scene;
        ContextMode mode;
        float isoHu;
        bool wide;
    };
    const std::vector<Frame> frames = {
        {&a, ContextMode::Boundary, 0.0f, false}, {&a, ContextMode::Boundary, 0.0f, true},
        {&a, ContextMode::Boundary, 0.0f, false}, {&b, ContextMode::Boundary, 0.0f, false},
        {&a, ContextMode::Dvr, 0.0f, false},      {&a, ContextMode::Iso, 150.0f, false},
        {&a, ContextMode::Iso, 400.0f, false},    {&a, ContextMode::Iso, 150.0f, false},
        {&b, ContextMode::Dvr, 0.0f, false},      {&a, ContextMode::Dvr, 0.0f, true},
        {&a, ContextMode::Dvr, 0.0f, false},      {&b, ContextMode::Boundary, 0.0f, true},
        {&a, ContextMode::Boundary, 0.0f, true},  {&a, ContextMode::Boundary, 0.0f, false},
    };
    // The visible count of a frame's inputs when first seen: computed, not remembered (no other
    // test has these grids).
    std::vector<std::pair<std::size_t, std::uint64_t>> firstSeen;
    auto keyOf = [&](const Frame& f) {
        return static_cast<std::size_t>(f.scene == &b) * 1000 +
               static_cast<std::size_t>(f.mode) * 100 + static_cast<std::size_t>(f.isoHu / 10) +
               (f.wide ? 50 : 0);
    };
    CpuRenderer r;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const Frame& f = frames[i];
        RenderSettings s;
        s.context.mode = f.mode;
        s.context.iso.valueHu = f.isoHu;
        s.sampling.stepMm = 1.0f;
        RenderInputs in = f.scene->inputs();
        in.focalShape = &sphere;
        if (!f.wide) {
            in.focalTf = &boneFocal;
        }
        Image on(48, 48), off(48, 48);
        FrameStats son, soff;
        r.render(in, s, on, son);
        s.skip.bricks = false;
        r.render(in, s, off, soff);
        EXPECT_TRUE(test::bitIdentical(on, off)) << "frame " << i;
        EXPECT_GT(son.counters.cellsSkipped, 0u) << "frame " << i;
        EXPECT_GT(test::imageAlphaSum(on), 1.0) << "frame " << i;
        bool seen = false;
        for (const auto& [key, visible] : firstSeen) {
            if (key == keyOf(f)) {
                EXPECT_EQ(son.bricksVisible, visible) << "frame " << i;
                seen = true;
            }
        }
        if (!seen) {
            firstSeen.emplace_back(keyOf(f), son.bricksVisible);
        }
    }
    EXPECT_EQ(firstSeen.size(), 9u);
}

TEST(Skipping, SkipsAtLeastHalfTheBricksOnABoneScene) {
    Scene sc = makePhantomScene();
    sc.contextTf = tfPresetBone();
    RenderSettings s;
    s.context.mode = ContextMode::Dvr;
    s.sampling.stepMm = 1.0f;
    FrameStats on, off;
    const Image a = sc.render(s, 48, 48, &on);
    s.skip.bricks = false;
    const Image b = sc.render(s, 48, 48, &off);
    EXPECT_TRUE(test::bitIdentical(a, b));
    ASSERT_GT(on.counters.bricksVisited, 0u);
    EXPECT_GE(2 * on.counters.bricksSkipped, on.counters.bricksVisited);
    EXPECT_LT(on.counters.cellsSampled, off.counters.cellsSampled / 2);
    EXPECT_GT(test::imageAlphaSum(a), 5.0);  // the bone is there
    EXPECT_GT(on.bricksTotal, 0u);
    EXPECT_LT(on.bricksVisible, on.bricksTotal / 2);
}

// The stress regressions' scene: `volume` (8^3 voxels of 1 mm) seen by an oblique orthographic
// camera, `tf` for both regions, context dvr at h = 0.5 mm without a focal region.
void setUpDvrScene(Scene& sc, VolumePtr volume, const TransferFunction& tf, RenderSettings& s) {
    sc.volume = std::move(volume);
    sc.contextTf = tf;
    sc.focalTf = tf;
    sc.camera = test::orthoCamera(dvec3(0.3, 1.0, 0.2), 16.0);
    s.context.mode = ContextMode::Dvr;
    s.focal.enabled = false;
    s.sampling.stepMm = 0.5f;
    sc.prepare(s);
}

// Root cause of stress random/1/1707 (and 744, 3369, 5709, 6056, 7886, 8026): a step TF (two
// points at one value, alpha 0 then > 0) makes the LUT step far below a float ulp; rounding the
// grid start to nearest put it ON the jump, so the front entry (returned for every value below)
// was the opaque side. Bricks below the jump are skipped (exact alpha 0) while the unskipped ray
// composited them. The LUT must be zero wherever the TF is, and skipping on = off.
TEST(Skipping, StepTfBelowItsJumpIsTransparentWithAndWithoutBricks) {
    TransferFunction tf;
    tf.points = {TfPoint{-5.097202f, vec3(0.7f, 0.5f, 0.5f), 0.0f},
                 TfPoint{-5.097202f, vec3(0.2f, 0.4f, 0.4f), 0.363f}};
    const TfLut lut(tf);
    EXPECT_EQ(tf.evaluate(-8.0).w, 0.0);
    EXPECT_EQ(lut.lookup(-8.0f).w, 0.0f);
    EXPECT_EQ(lut.lookup(-5.0f).w, 0.363f);  // the opaque side stays opaque
    EXPECT_TRUE(lut.transparentOver(-8.0f, -8.0f));

    Scene sc;
    RenderSettings s;
    setUpDvrScene(sc,
                  Volume::fromInt16(synthetic::centredGeometry(ivec3(8), dvec3(1.0)),
                                    std::vector<std::int16_t>(512, std::int16_t{-8})),
                  tf, s);
    FrameStats on, off;
    const Image a = sc.render(s, 4, 4, &on);
    s.skip.bricks = false;
    const Image b = sc.render(s, 4, 4, &off);
    EXPECT_GT(on.counters.bricksSkipped, 0u);
    EXPECT_TRUE(test::bitIdentical(a, b));
    EXPECT_EQ(test::imageAlphaSum(b), 0.0);  // exact alpha is 0 at -8 everywhere
}

// Stress random/1/2323 and 6554: the brick range ignores NaN voxels (and an Inf voxel gives NaN
// samples through 0 * Inf in the lerp), but a NaN sample is "below" v for iso. A brick whose
// finite range lies above v was skipped as wholly above, so skipping on found a crossing that the
// unskipped ray, seeing NaN samples, never had.
TEST(Skipping, IsoDoesNotSkipANonFiniteBrickAsAbove) {
    Scene sc;
    const ivec3 dims(8, 8, 8);
    std::vector<float> v(512, std::numeric_limits<float>::quiet_NaN());
    v[3 + 8 * (4 + 8 * 4)] = 1.0f;  // the brick's only finite value: its range is [1, 1]
    sc.volume = Volume::fromFloat(synthetic::centredGeometry(dims, dvec3(1.0)), std::move(v));
    sc.contextTf = test::constantTf(vec3(1.0f), 0.5f);
    sc.focalTf = sc.contextTf;
    sc.camera = test::orthoCamera(dvec3(0.3, 1.0, 0.2), 16.0);
    RenderSettings s;
    s.context.mode = ContextMode::Iso;
    s.context.iso.valueHu = 0.0f;
    s.focal.enabled = false;
    s.sampling.stepMm = 0.5f;
    sc.prepare(s);
    ASSERT_FALSE(sc.bricks.brick(0).allFinite);
    FrameStats on, off;
    const Image a = sc.render(s, 4, 4, &on);
    s.skip.bricks = false;
    const Image b = sc.render(s, 4, 4, &off);
    EXPECT_GT(on.counters.bricksVisited, 0u);
    EXPECT_TRUE(test::bitIdentical(a, b));
    EXPECT_EQ(test::imageAlphaSum(b), 0.0);  // every sample is NaN: never above v
}

// Stress random/20261214/5712: finite voxels so far apart that b - a overflows (here -2.5e38
// next to 2.7e38) make the lerp a + t (b - a) give +Inf or NaN, outside the brick's [min, max].
// A TF step at the largest float is seen only by such samples: the brick was skipped as
// transparent over [min, max] while the unskipped ray composited its +Inf samples.
TEST(Skipping, LerpOverflowSamplesOutsideTheVoxelRangeAreNotSkipped) {
    std::vector<float> v(512);
    for (int i = 0; i < 512; ++i) {
        // Slices alternate: z is the last lerp, so its overflow gives +Inf (not Inf - Inf = NaN).
        v[static_cast<std::size_t>(i)] = ((i / 64) % 2 == 0) ? -2.5e38f : 2.7e38f;
    }
    const float top = std::numeric_limits<float>::max();
    TransferFunction tf;
    tf.points = {TfPoint{top, vec3(0.5f), 0.0f}, TfPoint{top, vec3(0.8f, 0.6f, 0.4f), 0.5f}};
    Scene sc;
    RenderSettings s;
    s.sampling.jitter = true;
    setUpDvrScene(sc,
                  Volume::fromFloat(synthetic::centredGeometry(ivec3(8), dvec3(1.0)), std::move(v)),
                  tf, s);
    // The brick's range is widened to everything and its samples are no longer called finite.
    EXPECT_EQ(sc.bricks.brick(0).minValue, -std::numeric_limits<float>::infinity());
    EXPECT_EQ(sc.bricks.brick(0).maxValue, std::numeric_limits<float>::infinity());
    EXPECT_FALSE(sc.bricks.brick(0).allFinite);
    FrameStats on, off;
    const Image a = sc.render(s, 6, 6, &on);
    s.skip.bricks = false;
    const Image b = sc.render(s, 6, 6, &off);
    EXPECT_TRUE(test::bitIdentical(a, b));
    EXPECT_GT(test::imageAlphaSum(b), 0.0);  // the overflowing samples are +Inf: visible
}

// A range that does not overflow keeps its exact [min, max] (the widening is only for overflow).
TEST(Skipping, BrickRangeThatFitsFloatIsKeptExactly) {
    std::vector<float> v(8, 1.0e38f);
    v[0] = -1.0e38f;
    const auto vol =
        Volume::fromFloat(synthetic::centredGeometry(ivec3(2), dvec3(1.0)), std::move(v));
    const BrickGrid g = BrickGrid::build(*vol, nullptr, 8);
    EXPECT_EQ(g.brick(0).minValue, -1.0e38f);
    EXPECT_EQ(g.brick(0).maxValue, 1.0e38f);
    EXPECT_TRUE(g.brick(0).allFinite);
}

// Stress random/20261214/5085: a TF whose breakpoints span more than the float range (an object
// edge at 4.1e38 in double) made the LUT's value - lo overflow to +Inf for values well inside
// the grid, so lookup() returned the end entry (alpha 0.87) where the exact TF is 0. Such a LUT
// evaluates the exact TF; with it skipping on = off again.
TEST(Skipping, LutWiderThanFloatEvaluatesTheExactTf) {
    TransferFunction tf;
    tf.points = {TfPoint{-3.5512479e37f, vec3(0.99f, 0.99f, 0.58f), 1e-7f},
                 TfPoint{-3.5512479e37f, vec3(0.17f, 0.83f, 0.56f), 0.87202454f}};
    TfObject o;
    o.name = "object";
    o.kind = TfObjectKind::HuInterval;
    o.loHu = -3.1141333e37f;
    o.hiHu = 1.6765328e38f;
    o.softEdgeHu = 2.4327606e38f;
    o.opacity = 0.0f;  // an enabled object of opacity 0: alpha 0 inside it
    tf.objects = {o};
    const TfLut lut(tf);
    EXPECT_TRUE(lut.exactOnly());
    EXPECT_FALSE(TfLut(tfPresetSoftTissue()).exactOnly());
    for (const float x : {-3e38f, -3.2e37f, 0.0f, 1e38f, 1.7e38f, 3e38f}) {
        EXPECT_EQ(lut.lookup(x).w, static_cast<float>(tf.evaluate(x).w)) << x;
    }
    EXPECT_EQ(lut.lookup(1e38f).w, 0.0f);  // inside the object
    EXPECT_EQ(lut.lookup(std::numeric_limits<float>::quiet_NaN()).w, 0.0f);

    std::vector<float> v(512);
    for (int i = 0; i < 512; ++i) {
        v[static_cast<std::size_t>(i)] = (i % 3 == 0) ? 1e38f : -2e37f;  // in the object and not
    }
    Scene sc;
    RenderSettings s;
    setUpDvrScene(sc,
                  Volume::fromFloat(synthetic::centredGeometry(ivec3(8), dvec3(1.0)), std::move(v)),
                  tf, s);
    for (const bool simd : {true, false}) {
        const CpuRendererOptions options{.simd = simd};
        s.skip.bricks = true;
        const Image a = sc.render(s, 6, 6, nullptr, options);
        s.skip.bricks = false;
        const Image b = sc.render(s, 6, 6, nullptr, options);
        EXPECT_TRUE(test::bitIdentical(a, b)) << "simd " << simd;
    }
}

}  // namespace
}  // namespace focal
