// The workbench's render service on the GL backend (docs/GL.md, METHOD §8): backends say what drew
// and agree within parity; GPU features (a tau change reruns only the mask pass); the self-test's
// fall-back; a lost context made anew; adaptive quality's full-quality GL level.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/core/adaptive_quality.h"
#include "app/core/render_service.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/synthetic/phantom.h"
#include "tests/app/full_frame.h"
#include "tests/renderer/gl_test_context.h"

namespace focal::app {
namespace {

RenderRequest request(RenderBackend backend) {
    RenderRequest r;
    r.volume =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(48, 48, 16))).ct;
    r.camera = anchorCamera(r.volume->centreWorld(), r.volume->boundingRadiusMm());
    r.width = 64;
    r.height = 64;
    r.scene.settings.sampling.stepAuto = false;
    r.scene.settings.sampling.stepMm = 1.0f;
    r.scene.focal = FocalShape(Pose{r.volume->centreWorld(), {1, 0, 0, 0}, dvec3(30.0)}, Sphere{});
    r.backend = backend;
    return r;
}

// The boundary context with its silhouette term (gradient and mask), sigma 1 mm.
RenderRequest boundaryRequest(RenderBackend backend) {
    RenderRequest r = request(backend);
    r.scene.settings.context.mode = ContextMode::Boundary;
    r.scene.settings.context.boundary.ks = 1.0f;
    r.scene.features.sigmaMm = 1.0;
    return r;
}

// What `focal render` on the CPU makes of the request: features built from nothing, one frame.
std::vector<std::uint8_t> cpuRender(const RenderRequest& r) {
    const FeatureRequest need = requiredFeatures(r.scene.settings);
    const FeatureVolumesPtr features = FeatureVolumes::build(r.volume, r.scene.features, need);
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
    return img.toRgba8(r.background);
}

// The parity tolerances of tests/renderer/gl_parity_test.cpp, on RGBA8: mean <= 0.5, max <= 4.
void expectParity(const std::vector<std::uint8_t>& gl, const std::vector<std::uint8_t>& cpu) {
    ASSERT_EQ(gl.size(), cpu.size());
    double sum = 0.0;
    int worst = 0;
    for (std::size_t i = 0; i < gl.size(); ++i) {
        const int d = std::abs(int(gl[i]) - int(cpu[i]));
        sum += d;
        worst = std::max(worst, d);
    }
    EXPECT_LE(sum / static_cast<double>(gl.size()), 0.5);
    EXPECT_LE(worst, 4);
}

TEST(RenderServiceGl, BackendsSayWhatDrewAndAgree) {
    FOCAL_REQUIRE_GL();
    RenderService svc;
    RenderRequest r = request(RenderBackend::Cpu);
    const RenderedFrame cpu = test::waitForFullFrame(svc, r);
    EXPECT_EQ(cpu.backend, "cpu");

    r.backend = RenderBackend::Gl;
    const RenderedFrame gl = test::waitForFullFrame(svc, r);
    EXPECT_EQ(gl.backend, "gl");
    ASSERT_EQ(gl.rgba.size(), cpu.rgba.size());
    double sum = 0.0;
    int worst = 0;
    for (std::size_t i = 0; i < gl.rgba.size(); ++i) {
        const int d = std::abs(int(gl.rgba[i]) - int(cpu.rgba[i]));
        sum += d;
        worst = std::max(worst, d);
    }
    EXPECT_LE(sum / static_cast<double>(gl.rgba.size()), 0.5);
    EXPECT_LE(worst, 4);

    r.backend = RenderBackend::Auto;
    const RenderedFrame automatic = test::waitForFullFrame(svc, r);
    if (ctx->info().software) {
        EXPECT_EQ(automatic.backend.rfind("cpu (", 0), 0u) << automatic.backend;
        EXPECT_NE(automatic.backend.find("software"), std::string::npos) << automatic.backend;
        EXPECT_EQ(automatic.rgba, cpu.rgba);
    } else {
        EXPECT_EQ(automatic.backend, "gl");
    }
}

TEST(RenderServiceGl, GpuFeaturesATauChangeRerunsOnlyTheMaskPass) {
    FOCAL_REQUIRE_GL();
    RenderService svc;
    RenderRequest r = boundaryRequest(RenderBackend::Gl);
    const RenderedFrame first = test::waitForFullFrame(svc, r);
    ASSERT_EQ(first.backend, "gl");
    EXPECT_TRUE(first.gpuFeatures);
    EXPECT_EQ(svc.gpuGradientBuilds(), 1);
    expectParity(first.rgba, cpuRender(r));

    r.scene.features.tau = 15.0;  // the tau slider
    const RenderedFrame tau = test::waitForFullFrame(svc, r);
    EXPECT_TRUE(tau.gpuFeatures);
    EXPECT_EQ(svc.gpuGradientBuilds(), 1);
    expectParity(tau.rgba, cpuRender(r));
    EXPECT_NE(tau.rgba, first.rgba);  // the new mask is what was drawn

    r.scene.features.hysteresis = true;
    r.scene.features.tauLow = 5.0;
    const RenderedFrame hyst = test::waitForFullFrame(svc, r);
    EXPECT_EQ(svc.gpuGradientBuilds(), 1);
    expectParity(hyst.rgba, cpuRender(r));

    // The CPU's feature cache was never asked for a gradient or a mask.
    const FeatureCache::Stats st = svc.featureCache()->stats();
    EXPECT_EQ(st.gradientBuilds, 0);
    EXPECT_EQ(st.maskBuilds, 0);
    EXPECT_EQ(st.magnitudeBuilds, 0);
}

TEST(RenderServiceGl, AFailedSelfTestDrawsOnTheCpuForTheRestOfTheSession) {
    FOCAL_REQUIRE_GL();
    ::setenv("FOCAL_GL_FAIL", "selftest", 1);
    RenderService svc;
    RenderRequest r = request(RenderBackend::Gl);
    const RenderedFrame failed = test::waitForFullFrame(svc, r);
    ::unsetenv("FOCAL_GL_FAIL");
    EXPECT_EQ(failed.backend.rfind("cpu (GL self-test failed: max difference ", 0), 0u)
        << failed.backend;
    EXPECT_NE(failed.backend.find("/255 at pixel ("), std::string::npos) << failed.backend;
    EXPECT_EQ(failed.rgba, cpuRender(r));
    // The hook is gone, but the session keeps the CPU.
    r.camera.eyeMm.x += 5.0;
    const RenderedFrame later = test::waitForFullFrame(svc, r);
    EXPECT_EQ(later.backend, failed.backend);
    EXPECT_EQ(later.rgba, cpuRender(r));
}

TEST(RenderServiceGl, TheSelfTestPassesWithoutTheHook) {
    FOCAL_REQUIRE_GL();
    RenderService svc;
    const RenderedFrame frame = test::waitForFullFrame(svc, request(RenderBackend::Gl));
    EXPECT_EQ(frame.backend, "gl");
    EXPECT_FALSE(frame.glRenderer.empty());
}

TEST(RenderServiceGl, ALostContextIsReplacedOnTheNextRequest) {
    FOCAL_REQUIRE_GL();
    RenderService svc;
    RenderRequest r = request(RenderBackend::Gl);
    ASSERT_EQ(test::waitForFullFrame(svc, r).backend, "gl");
    ::setenv("FOCAL_GL_FAIL", "lost", 1);
    r.camera.eyeMm.x += 5.0;
    const RenderedFrame lost = test::waitForFullFrame(svc, r);
    ::unsetenv("FOCAL_GL_FAIL");
    EXPECT_NE(lost.backend.find("the GL context was lost"), std::string::npos) << lost.backend;
    EXPECT_EQ(lost.rgba, cpuRender(r));
    r.camera.eyeMm.x += 5.0;
    const RenderedFrame renewed = test::waitForFullFrame(svc, r);
    EXPECT_EQ(renewed.backend, "gl");
    expectParity(renewed.rgba, cpuRender(r));
}

TEST(RenderServiceGl, AnInteractionOnGlRendersFullQualityWhenItFits) {
    FOCAL_REQUIRE_GL();
    RenderService svc;
    RenderRequest r = request(RenderBackend::Gl);
    r.targetFrameMs = 1e9;
    test::waitForFullFrame(svc, r);  // measures GL's time per ray
    r.camera.eyeMm.x += 5.0;
    r.interacting = true;
    const std::uint64_t serial = svc.request(r);
    std::optional<RenderedFrame> frame;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline && (svc.busy() || !frame)) {
        if (std::optional<RenderedFrame> f = svc.takeFrame(); f && f->serial == serial) {
            frame = std::move(f);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE(frame.has_value());
    EXPECT_EQ(frame->backend, "gl");
    EXPECT_EQ(frame->downscale, 1);
    EXPECT_TRUE(frame->interacting);
}

}  // namespace
}  // namespace focal::app
