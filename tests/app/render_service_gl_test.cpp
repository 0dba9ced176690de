// The workbench's render service on the GL backend (docs/GL.md): `gl` frames say so and agree with
// the CPU's within the parity tolerance of METHOD §8; `auto` on a software rasteriser draws on the
// CPU, bit for bit, and says why; `cpu` never touches GL.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "app/core/render_service.h"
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

}  // namespace
}  // namespace focal::app
