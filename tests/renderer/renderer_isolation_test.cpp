// Renderers share no state (METHOD §7, §8): CpuRenderers of other options (SIMD on, off), TFs,
// modes and grids, frames interleaved, each give what a fresh one gives (bit for bit, same brick
// counts), with their own brick tables or one caller-owned cache; a grid rebuilt in place is new.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "renderer/brick_tables.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

using test::Scene;

struct Frame {
    Image image{40, 40};
    FrameStats stats;
};

Frame renderWith(CpuRenderer& r, const RenderInputs& in, const RenderSettings& s) {
    Frame f;
    r.render(in, s, f.image, f.stats);
    return f;
}

// What a renderer that has rendered nothing before gives, with no cache passed in.
Frame fresh(const CpuRendererOptions& options, RenderInputs in, const RenderSettings& s) {
    in.brickTables = nullptr;
    CpuRenderer r(options);
    return renderWith(r, in, s);
}

void expectSameFrame(const Frame& a, const Frame& b, const std::string& what) {
    EXPECT_TRUE(test::bitIdentical(a.image, b.image)) << what;
    EXPECT_EQ(a.stats.bricksVisible, b.stats.bricksVisible) << what;
    EXPECT_EQ(a.stats.counters.cellsSkipped, b.stats.counters.cellsSkipped) << what;
    EXPECT_EQ(a.stats.counters.cellsSampled, b.stats.counters.cellsSampled) << what;
}

// The phantom with every voxel `hu` brighter: the same size and brick counts, other bricks (900:
// its air, -1000 HU, becomes visible to the soft-tissue TF).
Scene brighterCopy(const Scene& a, int hu) {
    Scene b = a;
    std::vector<std::int16_t> voxels = a.volume->int16Voxels();
    for (std::int16_t& v : voxels) {
        v = static_cast<std::int16_t>(std::min(3000, v + hu));
    }
    b.volume = Volume::fromInt16(a.volume->geometry(), std::move(voxels));
    b.prepare(RenderSettings{}, true);
    return b;
}

// One user of a renderer: its options, scene, TFs and the modes its frames cycle through.
struct Viewer {
    const char* name;
    CpuRendererOptions options;
    const Scene* scene;
    TransferFunction contextTf;
    TransferFunction focalTf;
    std::vector<ContextMode> modes;
    float isoHu;
};

TEST(RendererIsolation, InterleavedRenderersEachEqualAFreshOne) {
    const Scene a = test::makePhantomScene(ivec3(64, 64, 24));
    const Scene b = brighterCopy(a, 900);
    ASSERT_EQ(a.bricks.brickCounts(), b.bricks.brickCounts());
    TransferFunction bone;
    bone.points = {TfPoint{399.0f, vec3(1.0f), 0.0f}, TfPoint{400.0f, vec3(1.0f, 0.9f, 0.8f), 0.4f},
                   TfPoint{3000.0f, vec3(1.0f), 0.4f}};
    const std::vector<Viewer> viewers = {
        {"simd",
         CpuRendererOptions{.simd = true},
         &a,
         a.contextTf,
         a.focalTf,
         {ContextMode::Boundary, ContextMode::Dvr},
         150.0f},
        {"scalar, other TFs",
         CpuRendererOptions{.simd = false},
         &a,
         bone,
         test::rampTf(100.0f, 300.0f, vec3(0.8f, 0.2f, 0.2f), 0.3f),
         {ContextMode::Dvr, ContextMode::Iso},
         250.0f},
        // the first viewer's TFs and modes on another grid of the same size: only the grid tells
        // their tables apart
        {"scalar, other grid",
         CpuRendererOptions{.simd = false},
         &b,
         a.contextTf,
         a.focalTf,
         {ContextMode::Boundary, ContextMode::Dvr},
         150.0f},
    };
    for (const bool shared : {false, true}) {
        BrickTableCache sharedTables;
        std::vector<CpuRenderer> renderers;
        renderers.reserve(viewers.size());
        for (const Viewer& v : viewers) {
            renderers.emplace_back(v.options);
        }
        std::vector<std::uint64_t> visible(viewers.size(), 0);
        for (int step = 0; step < 6; ++step) {
            for (std::size_t i = 0; i < viewers.size(); ++i) {
                const Viewer& v = viewers[i];
                const FocalShape sphere(
                    Pose{v.scene->volume->centreWorld() + dvec3(-20.0 + 8.0 * step, 0.0, 5.0),
                         {1, 0, 0, 0},
                         dvec3(50.0)},
                    Sphere{});
                RenderInputs in = v.scene->inputs();
                in.contextTf = &v.contextTf;
                in.focalTf = &v.focalTf;
                in.focalShape = &sphere;
                in.brickTables = shared ? &sharedTables : nullptr;
                RenderSettings s;
                s.context.mode = v.modes[static_cast<std::size_t>(step) % v.modes.size()];
                s.context.iso.valueHu = v.isoHu + static_cast<float>(step % 2) * 50.0f;
                s.sampling.stepMm = 0.8f;
                const Frame got = renderWith(renderers[i], in, s);
                expectSameFrame(got, fresh(v.options, in, s),
                                std::string(v.name) + ", step " + std::to_string(step) +
                                    (shared ? ", shared cache" : ", own cache"));
                if (step == 0) {
                    visible[i] = got.stats.bricksVisible;
                }
            }
        }
        // The viewers' first frames see different bricks, so borrowed tables would show.
        EXPECT_NE(visible[0], visible[1]);
        EXPECT_NE(visible[0], visible[2]);
        EXPECT_NE(visible[1], visible[2]);
    }
}

// The workbench rebuilds its grid into the same object when the volume or features change: the
// renderer must take it for a new grid, though its address is the old one's.
TEST(RendererIsolation, AGridRebuiltInPlaceIsANewGrid) {
    Scene sc = test::makePhantomScene(ivec3(64, 64, 24));
    RenderSettings s;
    s.context.mode = ContextMode::Dvr;
    s.sampling.stepMm = 0.8f;
    CpuRenderer r;
    const Frame before = renderWith(r, sc.inputs(), s);
    expectSameFrame(before, fresh({}, sc.inputs(), s), "before");
    const BrickGrid* address = &sc.bricks;
    const Scene brighter = brighterCopy(sc, 900);
    sc.volume = brighter.volume;
    sc.features = brighter.features;
    sc.bricks = BrickGrid::build(*sc.volume, sc.features.get(), s.skip.brickSize);
    ASSERT_EQ(&sc.bricks, address);
    const Frame after = renderWith(r, sc.inputs(), s);
    const Frame expected = fresh({}, sc.inputs(), s);
    expectSameFrame(after, expected, "after");
    EXPECT_NE(before.stats.bricksVisible, expected.stats.bricksVisible);
}

}  // namespace
}  // namespace focal
