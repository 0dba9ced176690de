// Empty-space skipping (METHOD §7): with bricks on and off every mode gives the same image bit for
// bit (jitter on, focal sphere present), and on a bone-only DVR scene at least half of the brick
// runs the rays visit are skipped, with correspondingly fewer cells sampled.
#include <gtest/gtest.h>

#include "renderer/synthetic/phantom.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

using test::Scene;

Scene makePhantomScene() {
    Scene sc;
    const auto ph =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(80, 80, 30)));
    sc.volume = ph.ct;
    sc.labels = ph.labels;
    sc.contextTf = tfPresetSoftTissue();
    sc.focalTf = tfPresetContrastVessels();
    RenderSettings all;
    sc.prepare(all, true);
    sc.camera = anchorCamera(sc.volume->centreWorld(), sc.volume->boundingRadiusMm());
    return sc;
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

}  // namespace
}  // namespace focal
