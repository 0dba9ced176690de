// ChangeSet (METHOD §7): every kind of setting change is classified as nothing / focal-only
// (with the old and new drawn shape) / everything; RenderService answers a focal-only change with
// one incremental full-quality frame equal to a full render, and keeps coarse levels otherwise.
#include "app/core/change_set.h"

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

#include "renderer/core/image.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/synthetic/phantom.h"

namespace focal::app {
namespace {

VolumePtr smallPhantom() {
    static const VolumePtr v =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(48, 48, 16))).ct;
    return v;
}

RenderRequest baseRequest() {
    RenderRequest r;
    r.volume = smallPhantom();
    r.camera = anchorCamera(r.volume->centreWorld(), r.volume->boundingRadiusMm());
    r.width = 128;
    r.height = 128;
    r.scene.focal = FocalShape(Pose{r.volume->centreWorld(), {1, 0, 0, 0}, dvec3(50.0)}, Sphere{});
    return r;
}

using Edit = std::function<void(RenderRequest&)>;

TEST(ChangeSet, EverythingForCameraSizeVolumeContextSamplingFeaturesLightingDebug) {
    const std::vector<std::pair<std::string, Edit>> edits = {
        {"volume",
         [](RenderRequest& r) {
             r.volume = synthetic::makeAbdominalPhantom(
                            synthetic::phantomOptionsForDims(ivec3(48, 48, 16)))
                            .ct;  // equal voxels, another volume
         }},
        {"image size", [](RenderRequest& r) { r.width = 64; }},
        {"image size", [](RenderRequest& r) { r.height = 96; }},
        {"camera", [](RenderRequest& r) { r.camera = orbit(r.camera, 0.01, 0.0); }},
        {"camera", [](RenderRequest& r) { r.camera.fovYDeg += 1.0; }},
        {"camera", [](RenderRequest& r) { r.camera.projection = Projection::Orthographic; }},
        {"features", [](RenderRequest& r) { r.scene.features.sigmaMm = 1.0; }},
        {"sampling", [](RenderRequest& r) { r.scene.settings.sampling.stepMm = 0.25f; }},
        {"sampling", [](RenderRequest& r) { r.scene.settings.sampling.seed = 3; }},
        {"sampling", [](RenderRequest& r) { r.scene.settings.sampling.jitter = false; }},
        {"context", [](RenderRequest& r) { r.scene.settings.context.mode = ContextMode::Dmip; }},
        {"context", [](RenderRequest& r) { r.scene.settings.context.boundary.ks = 0.5f; }},
        {"context",
         [](RenderRequest& r) { r.scene.settings.context.front = FrontTreatment::Ghost; }},
        {"context", [](RenderRequest& r) { r.scene.settings.context.dmip.colourHi.y = 0.5f; }},
        {"skip", [](RenderRequest& r) { r.scene.settings.skip.brickSize = 16; }},
        {"lighting", [](RenderRequest& r) { r.scene.settings.lighting.ambient = 0.5f; }},
        {"debug view", [](RenderRequest& r) { r.scene.settings.debug = DebugView::Depth; }},
        {"context tf", [](RenderRequest& r) { r.scene.contextTf.points[0].alpha += 0.01f; }},
        {"context tf", [](RenderRequest& r) { r.scene.contextTf.hRefMm = 2.0f; }},
    };
    const RenderRequest a = baseRequest();
    for (const auto& [reason, edit] : edits) {
        RenderRequest b = a;
        edit(b);
        const ChangeSet c = diffRequests(a, b);
        EXPECT_EQ(c.kind, ChangeKind::Everything) << reason;
        EXPECT_EQ(c.reason, reason);
        // Also when a focal edit comes with it.
        b.scene.focalTf.points[0].alpha += 0.1f;
        EXPECT_EQ(diffRequests(a, b).kind, ChangeKind::Everything) << reason;
    }
}

TEST(ChangeSet, FocalOnlyForShapeFocalTfAndFocalSettings) {
    const std::vector<std::pair<std::string, Edit>> edits = {
        {"move",
         [](RenderRequest& r) {
             Pose p = r.scene.focal.pose();
             p.centreMm.x += 3.0;
             r.scene.focal.setPose(p);
         }},
        {"resize",
         [](RenderRequest& r) {
             Pose p = r.scene.focal.pose();
             p.sizeMm *= 2.0;
             r.scene.focal.setPose(p);
         }},
        {"rotate",
         [](RenderRequest& r) {
             Pose p = r.scene.focal.pose();
             p.rotation = rotationFromEulerDeg(dvec3(0.0, 0.0, 30.0));
             r.scene.focal.setPose(p);
         }},
        {"kind", [](RenderRequest& r) { r.scene.focal.setParams(Box{}); }},
        {"focal tf point", [](RenderRequest& r) { r.scene.focalTf.points[1].colour.x = 0.2f; }},
        {"focal tf object",
         [](RenderRequest& r) {
             TfObject o;
             o.loHu = 100.0f;
             o.hiHu = 200.0f;
             r.scene.focalTf.objects.push_back(o);
         }},
        {"focal mode", [](RenderRequest& r) { r.scene.settings.focal.mode = FocalMode::Mip; }},
        {"focal shading", [](RenderRequest& r) { r.scene.settings.focal.shading = false; }},
        {"focal iso", [](RenderRequest& r) { r.scene.settings.focal.iso.valueHu = 10.0f; }},
        {"outline", [](RenderRequest& r) { r.scene.settings.focal.outlineWidthPx = 2.0f; }},
    };
    const RenderRequest a = baseRequest();
    for (const auto& [name, edit] : edits) {
        RenderRequest b = a;
        edit(b);
        const ChangeSet c = diffRequests(a, b);
        EXPECT_EQ(c.kind, ChangeKind::FocalOnly) << name;
        ASSERT_TRUE(c.oldShape.has_value()) << name;
        ASSERT_TRUE(c.newShape.has_value()) << name;
        EXPECT_TRUE(*c.oldShape == a.scene.focal) << name;
        EXPECT_TRUE(*c.newShape == b.scene.focal) << name;
        EXPECT_EQ(c.reason, "");
    }

    // Turning the focal region off: the old shape's pixels, nothing new.
    RenderRequest off = a;
    off.scene.settings.focal.enabled = false;
    ChangeSet c = diffRequests(a, off);
    EXPECT_EQ(c.kind, ChangeKind::FocalOnly);
    EXPECT_TRUE(c.oldShape.has_value());
    EXPECT_FALSE(c.newShape.has_value());
    c = diffRequests(off, a);
    EXPECT_EQ(c.kind, ChangeKind::FocalOnly);
    EXPECT_FALSE(c.oldShape.has_value());
    EXPECT_TRUE(c.newShape.has_value());
    // An empty (zero-size) shape draws nothing.
    RenderRequest empty = a;
    Pose p = empty.scene.focal.pose();
    p.sizeMm = dvec3(0.0);
    empty.scene.focal.setPose(p);
    c = diffRequests(a, empty);
    EXPECT_EQ(c.kind, ChangeKind::FocalOnly);
    EXPECT_FALSE(c.newShape.has_value());
}

TEST(ChangeSet, NothingForIdenticalRequestsBackgroundNamesAndHiddenFocalEdits) {
    const RenderRequest a = baseRequest();
    EXPECT_EQ(diffRequests(a, a).kind, ChangeKind::Nothing);
    RenderRequest b = a;
    b.background = vec3(0.2f, 0.3f, 0.4f);
    EXPECT_EQ(diffRequests(a, b).kind, ChangeKind::Nothing);
    b.scene.contextTf.name = "renamed";
    b.scene.focalTf.name = "renamed too";
    EXPECT_EQ(diffRequests(a, b).kind, ChangeKind::Nothing);
    // With the focal region off before and after, focal edits reach no pixel.
    RenderRequest off = a;
    off.scene.settings.focal.enabled = false;
    RenderRequest off2 = off;
    off2.scene.focalTf.points[0].alpha += 0.2f;
    Pose p = off2.scene.focal.pose();
    p.centreMm.z += 10.0;
    off2.scene.focal.setPose(p);
    const ChangeSet c = diffRequests(off, off2);
    EXPECT_EQ(c.kind, ChangeKind::Nothing);
    EXPECT_FALSE(c.oldShape.has_value());
    EXPECT_EQ(toString(ChangeKind::FocalOnly), "focal");
}

// Waits for the full-quality frame of `serial`; collects the downscale levels seen on the way.
std::optional<RenderedFrame> waitFull(RenderService& svc, std::uint64_t serial,
                                      std::vector<int>* levels) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
        if (std::optional<RenderedFrame> f = svc.takeFrame()) {
            if (f->serial == serial) {
                if (levels != nullptr) {
                    levels->push_back(f->downscale);
                }
                if (f->downscale == 1) {
                    return f;
                }
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return std::nullopt;
}

std::vector<std::uint8_t> directRender(const RenderRequest& r, FrameStats* stats) {
    const FeatureRequest need = requiredFeatures(r.scene.settings);
    FeatureVolumesPtr features;
    if (need.gradient || need.mask) {
        features = FeatureVolumes::build(r.volume, r.scene.features, need);
    }
    const BrickGrid bricks =
        BrickGrid::build(*r.volume, features.get(), r.scene.settings.skip.brickSize);
    RenderInputs in;
    in.volume = r.volume.get();
    in.camera = &r.camera;
    in.features = features.get();
    in.bricks = &bricks;
    in.contextTf = &r.scene.contextTf;
    in.focalTf = &r.scene.focalTf;
    in.focalShape = &r.scene.focal;
    Image img(r.width, r.height);
    FrameStats st;
    CpuRenderer().render(in, r.scene.settings, img, st);
    if (stats != nullptr) {
        *stats = st;
    }
    return img.toRgba8(r.background);
}

TEST(ChangeSet, RenderServiceRecastsOnlyTheFocalPixels) {
    RenderService svc;
    RenderRequest a = baseRequest();
    a.scene.settings.focal.outlineWidthPx = 1.0f;
    std::optional<RenderedFrame> f = waitFull(svc, svc.request(a), nullptr);
    ASSERT_TRUE(f.has_value());
    EXPECT_FALSE(f->incremental);
    EXPECT_EQ(f->rgba, directRender(a, nullptr));

    // Focal-only edits: one incremental full-quality frame each, equal to a full render.
    RenderRequest b = a;
    for (int step = 0; step < 3; ++step) {
        Pose p = b.scene.focal.pose();
        p.centreMm += dvec3(4.0, 0.0, -3.0);
        b.scene.focal.setPose(p);
        b.scene.focalTf.points.back().alpha *= 0.8f;
        std::vector<int> levels;
        f = waitFull(svc, svc.request(b), &levels);
        ASSERT_TRUE(f.has_value());
        EXPECT_TRUE(f->incremental);
        // At most the coarse preview (1/4, the changed pixels only) before the exact frame.
        ASSERT_FALSE(levels.empty());
        EXPECT_EQ(levels.back(), 1);
        for (std::size_t i = 0; i + 1 < levels.size(); ++i) {
            EXPECT_EQ(levels[i], 4);
        }
        FrameStats full;
        EXPECT_EQ(f->rgba, directRender(b, &full)) << "step " << step;
        EXPECT_LT(f->stats.counters.raysCast * 4, full.counters.raysCast);
        EXPECT_GT(f->stats.counters.raysCast, 0u);
    }

    // A new background alone: the same pixels re-composited, no ray cast.
    RenderRequest bg = b;
    bg.background = vec3(0.3f, 0.1f, 0.2f);
    f = waitFull(svc, svc.request(bg), nullptr);
    ASSERT_TRUE(f.has_value());
    EXPECT_TRUE(f->incremental);
    EXPECT_EQ(f->stats.counters.raysCast, 0u);
    EXPECT_EQ(f->rgba, directRender(bg, nullptr));

    // A camera change renders everything again, through the coarse levels.
    RenderRequest c = bg;
    c.camera = orbit(c.camera, 0.2, 0.0);
    f = waitFull(svc, svc.request(c), nullptr);
    ASSERT_TRUE(f.has_value());
    EXPECT_FALSE(f->incremental);
    EXPECT_EQ(f->rgba, directRender(c, nullptr));
    EXPECT_EQ(svc.lastError(), "");
}

TEST(ChangeSet, FocalPreviewChangesOnlyTheChangedPixelsFromTheCoarseImage) {
    Image full(64, 48), coarse(16, 12);
    for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 64; ++x) {
            full.at(x, y) = vec4(0.1f, 0.2f, 0.3f, 1.0f);
        }
    }
    for (int y = 0; y < 12; ++y) {
        for (int x = 0; x < 16; ++x) {
            coarse.at(x, y) =
                vec4(static_cast<float>(x) / 16.0f, static_cast<float>(y) / 12.0f, 0.0f, 0.5f);
        }
    }
    PixelMask changed(PixelRect{-4, -4, 40, 30});  // reaches past the image edge
    for (const auto& [x, y] :
         {std::pair{-2, -2}, std::pair{0, 0}, std::pair{13, 7}, std::pair{39, 29}}) {
        changed.set(x, y);
    }
    const Image out = focalPreview(full, coarse, changed);
    for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 64; ++x) {
            const vec4 want = changed.test(x, y) ? coarse.at(x / 4, y / 4) : full.at(x, y);
            ASSERT_EQ(out.at(x, y), want) << x << "," << y;
        }
    }
    EXPECT_EQ(out.at(13, 7), coarse.at(3, 1));
}

}  // namespace
}  // namespace focal::app
