// Recast only what changed (METHOD §7): scripted shape / focal TF / mode / outline
// edits, recastFocal() equals a full render bit for bit (colour, depth) in every context mode and
// off, casting <= |old u new footprint| + perimeter rays; a masked render touches nothing else.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>
#include <functional>
#include <string>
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

bool sameDepth(const Image& a, const Image& b) {
    return a.depth().size() == b.depth().size() &&
           (a.depth().empty() ||
            std::memcmp(a.depth().data(), b.depth().data(), a.depth().size() * sizeof(float)) == 0);
}

// What one frame draws in the focal region.
struct FocalState {
    FocalShape shape;
    FocalSettings focal;
    TransferFunction tf;
};

// Independent count: pixels of the image whose ray meets either shape, and the perimeter of
// that union (union pixels with a 4-neighbour outside it or outside the image).
struct UnionSize {
    std::uint64_t pixels = 0;
    std::uint64_t perimeter = 0;
};
UnionSize bruteUnion(const Camera& camera, const FocalShape* a, const FocalShape* b) {
    const CameraFrame cf = cameraFrame(camera, kSize, kSize);
    std::vector<std::uint8_t> in(static_cast<std::size_t>(kSize * kSize), 0);
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const DRay ray = cf.rayD(x, y);
            const bool hit = (a != nullptr && a->intersect(ray).has_value()) ||
                             (b != nullptr && b->intersect(ray).has_value());
            in[static_cast<std::size_t>(y * kSize + x)] = hit ? 1 : 0;
        }
    }
    auto at = [&](int x, int y) {
        return x >= 0 && y >= 0 && x < kSize && y < kSize &&
               in[static_cast<std::size_t>(y * kSize + x)] != 0;
    };
    UnionSize u;
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            if (at(x, y)) {
                ++u.pixels;
                if (!at(x - 1, y) || !at(x + 1, y) || !at(x, y - 1) || !at(x, y + 1)) {
                    ++u.perimeter;
                }
            }
        }
    }
    return u;
}

// The scripted edits: each step changes only focal things (shape pose / size / kind, focal TF,
// focal mode, outline, focal on/off).
std::vector<std::pair<std::string, std::function<void(FocalState&)>>> script(const Scene& sc) {
    const dvec3 c = sc.volume->centreWorld();
    auto movePose = [](FocalState& st, dvec3 d) {
        Pose p = st.shape.pose();
        p.centreMm += d;
        st.shape.setPose(p);
    };
    return {
        {"move x", [=](FocalState& st) { movePose(st, dvec3(6.0, 0.0, 0.0)); }},
        {"move z", [=](FocalState& st) { movePose(st, dvec3(0.0, 0.0, -9.0)); }},
        {"grow",
         [](FocalState& st) {
             Pose p = st.shape.pose();
             p.sizeMm *= 1.4;
             st.shape.setPose(p);
         }},
        {"ellipsoid",
         [](FocalState& st) {
             Pose p = st.shape.pose();
             p.sizeMm = dvec3(70.0, 40.0, 50.0);
             p.rotation = rotationFromEulerDeg(dvec3(10.0, 30.0, 45.0));
             st.shape = FocalShape(p, Ellipsoid{});
         }},
        {"focal tf alpha",
         [](FocalState& st) {
             for (TfPoint& q : st.tf.points) {
                 q.alpha *= 0.5f;
             }
         }},
        {"box",
         [c](FocalState& st) {
             st.shape = FocalShape(
                 Pose{c + dvec3(10.0, 0.0, 0.0), rotationFromEulerDeg(dvec3(0.0, 20.0, 30.0)),
                      dvec3(45.0, 35.0, 55.0)},
                 Box{});
         }},
        {"outline on",
         [](FocalState& st) {
             st.focal.outlineWidthPx = 2.5f;
             st.focal.outlineColour = vec3(0.1f, 1.0f, 0.3f);
         }},
        {"shrink",
         [](FocalState& st) {
             Pose p = st.shape.pose();
             p.sizeMm *= 0.6;
             st.shape.setPose(p);
         }},
        {"cylinder", [](FocalState& st) { st.shape = FocalShape(st.shape.pose(), Cylinder{}); }},
        {"focal mip", [](FocalState& st) { st.focal.mode = FocalMode::Mip; }},
        {"wedge prism",
         [](FocalState& st) {
             st.shape = FocalShape(st.shape.pose(), Wedge{150.0, WedgeProfile::Prism});
         }},
        {"focal iso",
         [](FocalState& st) {
             st.focal.mode = FocalMode::Iso;
             st.focal.iso.valueHu = 160.0f;
         }},
        {"label object",
         [](FocalState& st) {
             st.focal.mode = FocalMode::Dvr;
             TfObject vessel;
             vessel.name = "vessel";
             vessel.kind = TfObjectKind::Label;
             vessel.label = static_cast<int>(synthetic::PhantomLabel::Vessel);
             vessel.colour = vec3(1.0f, 0.1f, 0.1f);
             vessel.opacity = 0.5f;
             st.tf.objects.push_back(vessel);
         }},
        {"sphere off the edge",
         [c](FocalState& st) {
             st.shape =
                 FocalShape(Pose{c + dvec3(110.0, 0.0, 60.0), {1, 0, 0, 0}, dvec3(90.0)}, Sphere{});
         }},
        {"focal off", [](FocalState& st) { st.focal.enabled = false; }},
        {"focal on, moved back",
         [c](FocalState& st) {
             st.focal.enabled = true;
             st.shape =
                 FocalShape(Pose{c + dvec3(-5.0, 0.0, 5.0), {1, 0, 0, 0}, dvec3(50.0)}, Sphere{});
         }},
        {"thin outline", [](FocalState& st) { st.focal.outlineWidthPx = 1.0f; }},
    };
}

// cache: the recasts (and the first full frame) keep a ContextBlockCache, as the workbench does;
// the full frames they are compared with render without one.
// contextTf: another context TF (null: the scene's). Returns the cells the full frames terminated.
std::uint64_t runScript(ContextMode mode, bool cache = false,
                        FrontTreatment front = FrontTreatment::Auto,
                        const TransferFunction* contextTf = nullptr,
                        float terminationEps = 1.0f / 255.0f) {
    const Scene& sc = phantomScene();
    CpuRenderer r;
    RenderSettings base;
    base.context.mode = mode;
    base.context.front = front;
    base.sampling.earlyTerminationEps = terminationEps;
    ContextBlockCache blockCache;
    FocalState st{
        FocalShape(
            Pose{sc.volume->centreWorld() + dvec3(-10.0, 0.0, 8.0), {1, 0, 0, 0}, dvec3(55.0)},
            Sphere{}),
        base.focal, sc.focalTf};
    auto settingsOf = [&](const FocalState& f) {
        RenderSettings s = base;
        s.focal = f.focal;
        return s;
    };
    auto inputsOf = [&](const FocalState& f) {
        RenderInputs in = sc.inputs();
        in.focalShape = &f.shape;
        in.focalTf = &f.tf;
        if (contextTf != nullptr) {
            in.contextTf = contextTf;
        }
        return in;
    };
    auto cachedInputsOf = [&](const FocalState& f) {
        RenderInputs in = inputsOf(f);
        in.contextCache = cache ? &blockCache : nullptr;
        return in;
    };
    Image incremental(kSize, kSize, true);
    FrameStats stats;
    r.render(cachedInputsOf(st), settingsOf(st), incremental, stats);
    std::uint64_t blocksCached = 0;
    std::uint64_t focalBlocksCached = 0;
    std::uint64_t piecesCached = 0;
    std::uint64_t terminated = 0;
    int steps = 0;
    std::uint64_t fullRays = 0;
    std::uint64_t recastRays = 0;
    for (const auto& [name, edit] : script(sc)) {
        const FocalState before = st;
        edit(st);
        const RenderSettings s = settingsOf(st);
        const RenderInputs in = inputsOf(st);
        const RenderInputs cachedIn = cachedInputsOf(st);
        const FocalShape* previous = CpuRenderer::activeShape(inputsOf(before), settingsOf(before));
        FrameStats inc;
        {
            // The recast on one thread, the full frame on many: determinism across both.
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            r.recastFocal(cachedIn, s, previous, incremental, inc);
        }
        blocksCached += inc.counters.contextBlocksCached;
        focalBlocksCached += inc.counters.focalBlocksCached;
        piecesCached += inc.counters.cutPiecesCached;
        Image full(kSize, kSize, true);
        FrameStats fs;
        r.render(in, s, full, fs);
        const std::string what = std::string(toString(mode)) + " step " + name;
        EXPECT_TRUE(test::bitIdentical(incremental, full)) << what;
        EXPECT_TRUE(sameDepth(incremental, full)) << what;
        const UnionSize u = bruteUnion(sc.camera, previous, CpuRenderer::activeShape(in, s));
        EXPECT_LE(inc.counters.raysCast, u.pixels + u.perimeter) << what;
        EXPECT_LE(inc.pixels, u.pixels + u.perimeter) << what;
        fullRays += fs.counters.raysCast;
        terminated += fs.counters.cellsTerminated;
        recastRays += inc.counters.raysCast;
        ++steps;
    }
    EXPECT_GE(steps, 10);
    EXPECT_TRUE(test::invariantHolds(incremental));
    if (mode != ContextMode::Off) {
        // The whole point: far fewer rays than full frames.
        EXPECT_LT(recastRays * 2, fullRays) << toString(mode);
    }
    EXPECT_GT(recastRays, 0u);
    if (!cache) {
        EXPECT_EQ(blocksCached, 0u);
        EXPECT_EQ(focalBlocksCached, 0u);
        EXPECT_EQ(piecesCached, 0u);
    } else if (terminationEps < 1.0f) {
        // The recasts merged context blocks from the cache instead of re-integrating them (with
        // eps = 1 every block is one where the ray might stop: all are integrated) ...
        if (mode == ContextMode::Boundary || mode == ContextMode::Dvr ||
            mode == ContextMode::Dmip) {
            EXPECT_GT(blocksCached, 0u) << toString(mode);
        } else {
            EXPECT_EQ(blocksCached, 0u) << toString(mode);  // iso and off keep none
        }
        // ... and focal blocks wholly inside both the old and the new focal interval (which an
        // opaque context in front hides), whatever the context mode.
        // The pieces of the blocks the focal interval's ends cut: a focal dvr region's in
        // every mode, and the context's where it composites (boundary, dvr).
        if (contextTf == nullptr) {
            EXPECT_GT(focalBlocksCached, 0u) << toString(mode);
            EXPECT_GT(piecesCached, 0u) << toString(mode);
        }
        EXPECT_TRUE(blockCache.valid());
        EXPECT_GT(blockCache.blockCount(), 0u);
    }
    return terminated;
}

TEST(IncrementalRecast, EqualsFullRenderBoundary) {
    runScript(ContextMode::Boundary);
}
TEST(IncrementalRecast, EqualsFullRenderDmip) {
    runScript(ContextMode::Dmip);
}
TEST(IncrementalRecast, EqualsFullRenderIso) {
    runScript(ContextMode::Iso);
}
TEST(IncrementalRecast, EqualsFullRenderDvr) {
    runScript(ContextMode::Dvr);
}
TEST(IncrementalRecast, EqualsFullRenderContextOff) {
    runScript(ContextMode::Off);
}
// With the workbench's context block cache: the same bits, far fewer context cells.
TEST(IncrementalRecast, WithContextCacheEqualsFullRenderBoundary) {
    runScript(ContextMode::Boundary, true);
}
TEST(IncrementalRecast, WithContextCacheEqualsFullRenderDvr) {
    runScript(ContextMode::Dvr, true);
}
TEST(IncrementalRecast, WithContextCacheEqualsFullRenderGhostAndCutFronts) {
    runScript(ContextMode::Boundary, true, FrontTreatment::Ghost);
    runScript(ContextMode::Dvr, true, FrontTreatment::Cut);
}
// Rays that terminate inside the context, in front of and behind the focal region: cached blocks
// in which the ray would stop (or reach alpha 1/2, the depth) are integrated, not merged.
TEST(IncrementalRecast, WithContextCacheEqualsFullRenderWhereRaysTerminate) {
    TransferFunction opaque = phantomScene().contextTf;
    for (TfPoint& p : opaque.points) {
        p.alpha = std::min(1.0f, 25.0f * p.alpha);
    }
    EXPECT_GT(runScript(ContextMode::Dvr, true, FrontTreatment::Auto, &opaque), 0u);
    EXPECT_GT(runScript(ContextMode::Boundary, true, FrontTreatment::Ghost, &opaque), 0u);
}
// eps = 1: every ray stops at its first visible cell; merging a block that holds nothing must not
// stop it (found by the stress search as a skipping on / off difference).
TEST(IncrementalRecast, WithContextCacheEqualsFullRenderWhenRaysStopAtTheFirstCell) {
    EXPECT_GT(runScript(ContextMode::Boundary, true, FrontTreatment::Auto, nullptr, 1.0f), 0u);
    EXPECT_GT(runScript(ContextMode::Dvr, true, FrontTreatment::Auto, nullptr, 1.0f), 0u);
    const Scene& sc = phantomScene();
    for (const ContextMode mode : {ContextMode::Boundary, ContextMode::Dvr}) {
        RenderSettings s;
        s.context.mode = mode;
        s.sampling.earlyTerminationEps = 1.0f;
        CpuRenderer r;
        Image on(kSize, kSize);
        Image off(kSize, kSize);
        FrameStats st;
        r.render(sc.inputs(), s, on, st);
        s.skip.bricks = false;
        r.render(sc.inputs(), s, off, st);
        EXPECT_TRUE(test::bitIdentical(on, off)) << toString(mode);
        EXPECT_GT(test::imageAlphaSum(on), 10.0) << toString(mode);
    }
}
// dmip keeps each block's maximum and its cell (a ghosted front too: gamma scales the layer).
TEST(IncrementalRecast, WithContextCacheEqualsFullRenderDmip) {
    runScript(ContextMode::Dmip, true);
    runScript(ContextMode::Dmip, true, FrontTreatment::Ghost);
}
// Context modes that keep no blocks of their own: the cache keeps the focal dvr blocks alone.
TEST(IncrementalRecast, WithContextCacheEqualsFullRenderIso) {
    runScript(ContextMode::Iso, true);
}
TEST(IncrementalRecast, WithContextCacheEqualsFullRenderContextOff) {
    runScript(ContextMode::Off, true);
}

TEST(IncrementalRecast, MaskedRenderWritesOnlyMaskPixels) {
    const Scene& sc = phantomScene();
    CpuRenderer r;
    const FocalShape sphere(Pose{sc.volume->centreWorld(), {1, 0, 0, 0}, dvec3(50.0)}, Sphere{});
    RenderInputs in = sc.inputs();
    in.focalShape = &sphere;
    RenderSettings s;
    s.focal.outlineWidthPx = 1.5f;
    Image full(kSize, kSize);
    FrameStats fs;
    r.render(in, s, full, fs);
    const PixelMask mask = focalFootprint(&sphere, sc.camera, kSize, kSize);
    const vec4 sentinel(0.25f, 0.5f, 0.75f, 1.0f);
    Image img(kSize, kSize);
    img.clear(sentinel);
    FrameStats ms;
    r.render(in, s, mask, img, ms);
    std::uint64_t set = 0;
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const vec4 p = img.at(x, y);
            if (mask.test(x, y)) {
                ++set;
                EXPECT_EQ(std::memcmp(&p, &full.at(x, y), sizeof p), 0) << x << "," << y;
            } else {
                EXPECT_EQ(std::memcmp(&p, &sentinel, sizeof p), 0) << x << "," << y;
            }
        }
    }
    EXPECT_GT(set, 500u);
    EXPECT_EQ(ms.pixels, set);
    EXPECT_LE(ms.counters.raysCast, set);
    EXPECT_EQ(mask.countInImage(kSize, kSize), set);

    // An empty mask casts nothing and changes nothing.
    Image untouched = img;
    r.render(in, s, PixelMask{}, img, ms);
    EXPECT_TRUE(test::bitIdentical(untouched, img));
    EXPECT_EQ(ms.counters.raysCast, 0u);
}

// A cache is used only by frames of its key (camera, size, context, sampling, volume, features,
// context TF), and a frame that does not fit maxBlocks keeps none; the pictures never change.
TEST(IncrementalRecast, ContextCacheOnlyServesItsOwnKey) {
    const Scene& sc = phantomScene();
    CpuRenderer r;
    const FocalShape sphere(Pose{sc.volume->centreWorld(), {1, 0, 0, 0}, dvec3(50.0)}, Sphere{});
    PixelMask mask = focalFootprint(&sphere, sc.camera, kSize, kSize);
    RenderSettings s;
    ContextBlockCache cache;
    RenderInputs in = sc.inputs();
    in.focalShape = &sphere;
    in.contextCache = &cache;
    Image img(kSize, kSize);
    FrameStats st;
    r.render(in, s, img, st);
    ASSERT_TRUE(cache.valid());
    EXPECT_EQ(cache.key().contextTfHash, transferFunctionHash(*in.contextTf));
    auto maskedBlocks = [&](const RenderInputs& i, const RenderSettings& rs) {
        Image masked(kSize, kSize);
        FrameStats ms;
        r.render(i, rs, mask, masked, ms);
        RenderInputs plain = i;
        plain.contextCache = nullptr;
        Image full(kSize, kSize);
        FrameStats fs;
        r.render(plain, rs, full, fs);
        for (int y = 0; y < kSize; ++y) {
            for (int x = 0; x < kSize; ++x) {
                if (mask.test(x, y)) {
                    EXPECT_EQ(std::memcmp(&masked.at(x, y), &full.at(x, y), sizeof(vec4)), 0);
                }
            }
        }
        return ms.counters;
    };
    auto contextBlocks = [&](const RenderInputs& i, const RenderSettings& rs) {
        return maskedBlocks(i, rs).contextBlocksCached;
    };
    EXPECT_GT(contextBlocks(in, s), 0u);
    RenderSettings kn = s;
    kn.context.boundary.kn = 0.6f;
    EXPECT_EQ(contextBlocks(in, kn), 0u);
    RenderSettings step = s;
    step.sampling.stepMm = 0.7f;
    EXPECT_EQ(contextBlocks(in, step), 0u);
    TransferFunction tf = *in.contextTf;
    tf.points.back().alpha *= 0.5f;
    RenderInputs otherTf = in;
    otherTf.contextTf = &tf;
    EXPECT_EQ(contextBlocks(otherTf, s), 0u);
    Camera moved = sc.camera;
    moved.eyeMm.x += 1.0;
    RenderInputs otherCamera = in;
    otherCamera.camera = &moved;
    EXPECT_EQ(contextBlocks(otherCamera, s), 0u);
    EXPECT_GT(contextBlocks(in, s), 0u);  // still there for its own key

    ContextBlockCache tiny(10);  // far fewer blocks than the frame has
    in.contextCache = &tiny;
    r.render(in, s, img, st);
    EXPECT_FALSE(tiny.valid());
    EXPECT_EQ(tiny.blockCount(), 0u);
    EXPECT_EQ(contextBlocks(in, s), 0u);

    // Focal blocks: kept for their focal TF only; the context ones survive a focal TF edit. (A
    // sphere whose chords hold whole blocks: the 50 mm one's hold next to none.)
    const FocalShape big(Pose{sc.volume->centreWorld(), {1, 0, 0, 0}, dvec3(110.0)}, Sphere{});
    mask = focalFootprint(&big, sc.camera, kSize, kSize);
    in.focalShape = &big;
    in.contextCache = &cache;
    r.render(in, s, img, st);
    const FrameCounters same = maskedBlocks(in, s);
    EXPECT_GT(same.focalBlocksCached, 0u);
    EXPECT_GT(same.contextBlocksCached, 0u);
    TransferFunction fainter = *in.focalTf;
    for (TfPoint& p : fainter.points) {
        p.alpha *= 0.5f;
    }
    RenderInputs otherFocal = in;
    otherFocal.focalTf = &fainter;
    const FrameCounters edited = maskedBlocks(otherFocal, s);
    EXPECT_EQ(edited.focalBlocksCached, 0u);
    EXPECT_GT(edited.contextBlocksCached, 0u);
    EXPECT_GT(maskedBlocks(otherFocal, s).focalBlocksCached, 0u);  // stored for the new TF
    EXPECT_EQ(maskedBlocks(in, s).focalBlocksCached, 0u);          // the old ones were dropped
    RenderSettings mip = s;
    mip.focal.mode = FocalMode::Mip;
    EXPECT_EQ(maskedBlocks(in, mip).focalBlocksCached, 0u);  // mip keeps no blocks
}

// A small move leaves most pieces of the blocks that f_in and f_out cut on the same side of the
// border: those are merged, not sampled again, and the picture is still a full render's.
// img (colour and depth) is bit for bit the full render of `in` without a block cache.
void expectFullRender(CpuRenderer& r, const RenderInputs& in, const RenderSettings& s,
                      const Image& img, const std::string& what) {
    RenderInputs plain = in;
    plain.contextCache = nullptr;
    Image full(kSize, kSize, true);
    FrameStats fs;
    r.render(plain, s, full, fs);
    EXPECT_TRUE(test::bitIdentical(img, full)) << what;
    EXPECT_TRUE(sameDepth(img, full)) << what;
}

TEST(IncrementalRecast, SmallMoveMergesTheCutBlocksPieces) {
    const Scene& sc = phantomScene();
    for (const ContextMode mode : {ContextMode::Boundary, ContextMode::Dvr, ContextMode::Off}) {
        CpuRenderer r;
        RenderSettings s;
        s.context.mode = mode;
        s.sampling.stepAuto = true;  // the workbench's step: 64-cell blocks span ~7 voxels
        ContextBlockCache cache;
        FocalShape shape(Pose{sc.volume->centreWorld(), {1, 0, 0, 0}, dvec3(60.0)}, Sphere{});
        RenderInputs in = sc.inputs();
        in.contextCache = &cache;
        in.focalShape = &shape;
        Image img(kSize, kSize, true);
        FrameStats st;
        r.render(in, s, img, st);
        std::uint64_t pieces = 0;
        std::uint64_t rays = 0;
        for (int i = 0; i < 4; ++i) {
            const FocalShape previous = shape;
            Pose p = shape.pose();
            p.centreMm += dvec3(0.4, -0.3, 0.2);
            shape.setPose(p);
            r.recastFocal(in, s, &previous, img, st);
            pieces += st.counters.cutPiecesCached;
            rays += st.counters.raysCast;
            expectFullRender(r, in, s, img,
                             std::string(toString(mode)) + " move " + std::to_string(i));
        }
        // Each recast ray has two cut blocks of 8 pieces; a 0.5 mm move changes one or two of a
        // block's pieces on most rays. Merged per ray (measured): boundary 11.6 (its empty
        // pieces too), dvr 4.3 (rays stop in the context in front), off 1.9 (only the pieces
        // inside the focal chord).
        const std::uint64_t perRay =
            mode == ContextMode::Boundary ? 8 : (mode == ContextMode::Dvr ? 3 : 1);
        EXPECT_GT(rays, 1000u) << toString(mode);
        EXPECT_GE(pieces, perRay * rays) << toString(mode);
    }
}

// Each block keeps a context and a focal value: a sphere moved away and back finds, on the way
// back, the focal values of the blocks it covers again and the context values of the blocks it
// uncovers again, so the second recast samples a fraction of the first one's cells (one value a
// block, the second overwrote what the first needs), with the bits of a full render each time.
TEST(IncrementalRecast, MovingAwayAndBackMergesBothRegionsValues) {
    const Scene& sc = phantomScene();
    for (const ContextMode mode : {ContextMode::Boundary, ContextMode::Dvr}) {
        CpuRenderer r;
        RenderSettings s;
        s.context.mode = mode;
        // A step whose blocks (64 cells) are a fifth of the sphere's chord: whole blocks inside
        // the focal interval, as on the CT volumes.
        const double extentMm = static_cast<double>(sc.volume->dims().x) * sc.volume->spacingMm().x;
        const double diameterMm = 0.3 * extentMm;
        s.sampling.stepAuto = false;
        s.sampling.stepMm = static_cast<float>(diameterMm / (5.0 * 64.0));
        ContextBlockCache cache;
        const dvec3 shift(0.2 * extentMm, 0.0, 0.0);
        const FocalShape here(
            Pose{sc.volume->centreWorld() - shift, {1, 0, 0, 0}, dvec3(diameterMm)}, Sphere{});
        const FocalShape there(
            Pose{sc.volume->centreWorld() + shift, {1, 0, 0, 0}, dvec3(diameterMm)}, Sphere{});
        RenderInputs in = sc.inputs();
        // The context's TF in the focal region too: its cells are sampled, not skipped.
        in.focalTf = in.contextTf;
        in.focalLut = in.contextLut;
        in.contextCache = &cache;
        in.focalShape = &here;
        Image img(kSize, kSize, true);
        FrameStats st;
        r.render(in, s, img, st);
        std::uint64_t cells[2] = {};
        const FocalShape* path[2][2] = {{&here, &there}, {&there, &here}};
        for (int leg = 0; leg < 2; ++leg) {
            in.focalShape = path[leg][1];
            r.recastFocal(in, s, path[leg][0], img, st);
            cells[leg] = st.counters.cellsSampled;
            expectFullRender(r, in, s, img,
                             std::string(toString(mode)) + " leg " + std::to_string(leg));
        }
        // Measured (phantom, 128^2): the way back samples 0.14 (boundary) and 0.28 (dvr) of the
        // first leg's cells; with one value a block it sampled 0.61 and 0.68.
        EXPECT_GT(cells[0], 100000u) << toString(mode);
        EXPECT_LT(cells[1] * 20, cells[0] * 9) << toString(mode);
    }
}

// Focal values are kept only for the pixels whose rays met a focal `dvr` region: a frame with a
// small sphere adds at most its footprint's pixels' blocks to the frame without one, and a
// frame with a focal `mip` region (which keeps no blocks) adds none.
TEST(IncrementalRecast, FocalValuesAreKeptOnlyWhereTheLensHasBeen) {
    const Scene& sc = phantomScene();
    RenderSettings s;
    s.sampling.stepAuto = true;
    const FocalShape sphere(Pose{sc.volume->centreWorld(), {1, 0, 0, 0}, dvec3(30.0)}, Sphere{});
    auto valuesKept = [&](const FocalShape* shape, FocalMode mode) {
        RenderSettings rs = s;
        rs.focal.mode = mode;
        ContextBlockCache cache;
        RenderInputs in = sc.inputs();
        in.contextCache = &cache;
        in.focalShape = shape;
        CpuRenderer r;
        Image img(kSize, kSize);
        FrameStats st;
        r.render(in, rs, img, st);
        return cache.blockCount();
    };
    const std::uint64_t none = valuesKept(nullptr, FocalMode::Dvr);
    const std::uint64_t dvr = valuesKept(&sphere, FocalMode::Dvr);
    const std::uint64_t mip = valuesKept(&sphere, FocalMode::Mip);
    const std::uint64_t footprint = focalFootprint(&sphere, sc.camera, kSize, kSize).count();
    ASSERT_GT(footprint, 100u);
    ASSERT_GT(none, 0u);
    // The footprint's rays add one focal value for each of their blocks: at most the box's
    // diagonal over a block's length, plus the two partial end blocks.
    const double diagonalMm = glm::length(dvec3(sc.volume->dims()) * sc.volume->spacingMm());
    const double blockMm =
        64.0 * defaultStepVoxels(ContextMode::Boundary) * sc.volume->minSpacingMm();
    const auto perPixel = static_cast<std::uint64_t>(diagonalMm / blockMm) + 2;
    EXPECT_GT(dvr, none);
    EXPECT_LE(dvr - none, footprint * perPixel);
    EXPECT_LT((dvr - none) * 4, none);  // a 30 mm sphere: a small part of the view
    EXPECT_EQ(mip, none);
}

// focalChangeMask reuses the renderer's last footprints: whatever the order of shapes and
// cameras, it is the union of the two footprints computed afresh.
TEST(IncrementalRecast, ChangeMaskFromRememberedFootprintsEqualsFreshOnes) {
    const Scene& sc = phantomScene();
    const dvec3 c = sc.volume->centreWorld();
    const std::vector<FocalShape> shapes = {
        FocalShape(Pose{c, {1, 0, 0, 0}, dvec3(50.0)}, Sphere{}),
        FocalShape(Pose{c + dvec3(8.0, 0.0, 0.0), {1, 0, 0, 0}, dvec3(50.0)}, Sphere{}),
        FocalShape(Pose{c, rotationFromEulerDeg(dvec3(0.0, 30.0, 10.0)), dvec3(40.0, 20.0, 30.0)},
                   Box{}),
    };
    Camera moved = sc.camera;
    moved.eyeMm.y += 15.0;
    const Camera* cameras[] = {&sc.camera, &moved};
    CpuRenderer r;
    const RenderSettings s;
    // {0, 1}, {0, 2}: the older remembered footprint is found, then a new one computed.
    const int order[][3] = {{0, 1, 0}, {0, 2, 0}, {1, 2, 0}, {2, 0, 1}, {0, 0, 0},
                            {2, 2, 1}, {1, 0, 1}, {0, 2, 0}, {2, 1, 1}, {1, 1, 0},
                            {0, 1, 1}, {2, 0, 0}, {1, 2, 1}};
    for (const auto& [from, to, cam] : order) {
        RenderInputs in = sc.inputs();
        in.camera = cameras[cam];
        in.focalShape = &shapes[static_cast<std::size_t>(to)];
        const FocalShape* previous = &shapes[static_cast<std::size_t>(from)];
        const PixelMask got = r.focalChangeMask(in, s, previous, kSize, kSize);
        const PixelMask want =
            PixelMask::unite(focalFootprint(previous, *in.camera, kSize, kSize),
                             focalFootprint(in.focalShape, *in.camera, kSize, kSize));
        EXPECT_EQ(got.count(), want.count()) << from << " -> " << to << " camera " << cam;
        for (int y = -2; y < kSize + 2; ++y) {
            for (int x = -2; x < kSize + 2; ++x) {
                ASSERT_EQ(got.test(x, y), want.test(x, y))
                    << from << " -> " << to << " camera " << cam << " at " << x << "," << y;
            }
        }
        EXPECT_GT(want.count(), 100u);
    }
}

// The footprint is the renderer's per-pixel test: equal to brute force, including past the image
// edge within the margin.
TEST(IncrementalRecast, FootprintEqualsBruteForceIntersection) {
    const Scene& sc = phantomScene();
    const dvec3 c = sc.volume->centreWorld();
    const glm::dquat tilt = rotationFromEulerDeg(dvec3(25.0, -15.0, 40.0));
    const std::vector<FocalShape> shapes = {
        FocalShape(Pose{c + dvec3(100.0, 0.0, 0.0), {1, 0, 0, 0}, dvec3(80.0)}, Sphere{}),
        FocalShape(Pose{c, tilt, dvec3(60.0, 30.0, 40.0)}, Box{}),
        FocalShape(Pose{c, tilt, dvec3(60.0, 30.0, 40.0)}, Cylinder{}),
        FocalShape(Pose{c, tilt, dvec3(60.0, 60.0, 40.0)}, Wedge{90.0, WedgeProfile::Sector}),
    };
    const CameraFrame cf = cameraFrame(sc.camera, kSize, kSize);
    const int margin = 3;
    for (const FocalShape& shape : shapes) {
        const PixelMask m = focalFootprint(&shape, sc.camera, kSize, kSize, margin);
        std::uint64_t hits = 0;
        for (int y = -margin; y < kSize + margin; ++y) {
            for (int x = -margin; x < kSize + margin; ++x) {
                const bool hit = shape.intersect(cf.rayD(x, y)).has_value();
                const bool inImage = x >= 0 && y >= 0 && x < kSize && y < kSize;
                if (inImage || m.domain().contains(x, y)) {
                    EXPECT_EQ(m.test(x, y), hit) << toString(shape.kind()) << " " << x << "," << y;
                }
                hits += hit && inImage ? 1u : 0u;
            }
        }
        EXPECT_EQ(m.countInImage(kSize, kSize), hits);
        EXPECT_GT(hits, 100u);
    }
    EXPECT_EQ(focalFootprint(nullptr, sc.camera, kSize, kSize).count(), 0u);
}

}  // namespace
}  // namespace focal
