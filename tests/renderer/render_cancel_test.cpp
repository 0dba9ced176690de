// RenderInputs::cancelled: asked once before each tile, it abandons a frame there; the tiles
// reached carry the bits of a whole frame, the others the cleared pixels; a focal recast stops the
// same way. METHOD §8 (one per-pixel code path). One TBB thread, so the count of tiles is exact.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <cstring>
#include <functional>

#include "renderer/cpu/cpu_renderer.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

constexpr int kW = 64;  // 4 x 3 tiles of 16 x 16
constexpr int kH = 48;

// The phantom seen so that it covers the whole image, through a TF that lights every sample.
test::Scene coveringScene(RenderSettings& s) {
    test::Scene sc = test::makePhantomScene(ivec3(48, 48, 16));
    s.context.mode = ContextMode::Dvr;
    s.focal.enabled = false;
    sc.contextTf = test::constantTf(vec3(0.8f, 0.6f, 0.4f), 0.05f);
    sc.prepare(s);
    sc.camera = test::orthoCamera(dvec3(0.0, 1.0, 0.0), 40.0);
    sc.camera.targetMm = sc.volume->centreWorld();
    sc.camera.eyeMm = sc.camera.targetMm - dvec3(0.0, 200.0, 0.0);
    return sc;
}

bool tileEquals(const Image& a, const Image& b, int tx, int ty) {
    for (int y = ty * 16; y < ty * 16 + 16; ++y) {
        for (int x = tx * 16; x < tx * 16 + 16; ++x) {
            if (std::memcmp(&a.at(x, y), &b.at(x, y), sizeof(vec4)) != 0) {
                return false;
            }
        }
    }
    return true;
}

bool tileCleared(const Image& a, int tx, int ty) {
    for (int y = ty * 16; y < ty * 16 + 16; ++y) {
        for (int x = tx * 16; x < tx * 16 + 16; ++x) {
            if (a.at(x, y) != vec4(0.0f)) {
                return false;
            }
        }
    }
    return true;
}

TEST(RenderCancel, AFrameStopsAtTheNextTileAndLeavesTheTilesItDidNotReach) {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    RenderSettings s;
    const test::Scene sc = coveringScene(s);
    const Image whole = sc.render(s, kW, kH);
    std::atomic<int> asked{0};
    const std::function<bool()> afterFive = [&] { return ++asked > 5; };
    RenderInputs in = sc.inputs();
    in.cancelled = &afterFive;
    Image img(kW, kH);
    for (vec4& p : img.pixels()) {
        p = vec4(0.5f);  // render() clears what it is to trace first
    }
    FrameStats st;
    CpuRenderer().render(in, s, img, st);
    EXPECT_EQ(asked.load(), 12);  // once a tile, reached or not
    int traced = 0;
    int cleared = 0;
    for (int ty = 0; ty < 3; ++ty) {
        for (int tx = 0; tx < 4; ++tx) {
            ASSERT_FALSE(tileCleared(whole, tx, ty)) << "the scene must light every tile";
            traced += tileEquals(img, whole, tx, ty) ? 1 : 0;
            cleared += tileCleared(img, tx, ty) ? 1 : 0;
        }
    }
    EXPECT_EQ(traced, 5);
    EXPECT_EQ(cleared, 7);
    EXPECT_EQ(st.counters.raysCast, 5u * 16u * 16u);
}

TEST(RenderCancel, AFocalRecastStopsAtTheNextTileToo) {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    RenderSettings s;
    test::Scene sc = coveringScene(s);
    s.focal.enabled = true;
    FocalShape shape;
    Pose centred;
    centred.centreMm = sc.volume->centreWorld();
    centred.sizeMm = dvec3(16.0);
    shape.setPose(centred);
    RenderInputs in = sc.inputs();
    in.focalShape = &shape;
    Image before(kW, kH);
    FrameStats st;
    CpuRenderer renderer;
    renderer.render(in, s, before, st);
    const FocalShape old = shape;
    Pose p = shape.pose();
    p.centreMm.x += 6.0;
    shape.setPose(p);

    const std::function<bool()> always = [] { return true; };
    RenderInputs stopped = in;
    stopped.cancelled = &always;
    Image abandoned = before;
    renderer.recastFocal(stopped, s, &old, abandoned, st);
    EXPECT_EQ(st.counters.raysCast, 0u);

    const std::function<bool()> never = [] { return false; };
    RenderInputs kept = in;
    kept.cancelled = &never;
    Image recast = before;
    renderer.recastFocal(kept, s, &old, recast, st);
    EXPECT_GT(st.counters.raysCast, 0u);
    Image full(kW, kH);
    renderer.render(in, s, full, st);
    EXPECT_TRUE(test::bitIdentical(recast, full));
}

}  // namespace
}  // namespace focal
