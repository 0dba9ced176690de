// chooseRenderer: the GL backend where it exists and is asked for, the CPU renderer otherwise
// (docs/GL.md "Backends and fall-backs").
#include "app/cli/backend.h"

#include <stdexcept>

#include "renderer/cpu/cpu_renderer.h"
#ifdef FOCAL_HAVE_GL
#include "renderer/gl/gl_features.h"
#include "renderer/gl/gl_renderer.h"
#endif

namespace focal::cli {

std::string ChosenRenderer::lastBackend() const {
#ifdef FOCAL_HAVE_GL
    if (gl) {
        return static_cast<const gl::GlRenderer&>(*renderer).lastBackend();
    }
#endif
    return "cpu";
}

ChosenRenderer chooseRenderer(const std::string& choice, const GlTextureWords& textures) {
    if (choice != "auto" && choice != "gl" && choice != "cpu") {
        throw std::invalid_argument("--backend: expected auto, cpu or gl, got '" + choice + "'");
    }
#ifdef FOCAL_HAVE_GL
    gl::GlRendererOptions glOptions;
    try {
        glOptions.volume = gl::parseGlVolumeFormat(textures.volume);
        glOptions.gradient = gl::parseGlGradientFormat(textures.gradient);
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("--gl-volume-format / --gl-gradient-format: ") +
                                    e.what());
    }
    glOptions.hardwareFilter = textures.hardwareFilter;
#else
    (void)textures;
#endif
    ChosenRenderer out;
    if (choice != "cpu") {
#ifdef FOCAL_HAVE_GL
        try {
            std::shared_ptr<gl::GlContext> context = gl::GlContext::createHeadless();
            out.glDescription = context->describe();
            if (choice == "auto" && context->info().software) {
                out.note = "auto: " + context->info().renderer +
                           " is a software rasteriser, slower than the CPU renderer; "
                           "--backend gl uses it";
            } else {
                auto glRenderer = std::make_unique<gl::GlRenderer>(*context);
                glRenderer->setOptions(glOptions);
                out.renderer = std::move(glRenderer);
                out.glContext = context;
                out.gl = true;
                return out;
            }
        } catch (const gl::GlError& e) {
            out.note = std::string(e.what()) + "; rendering on the CPU";
        }
#else
        out.note = "this build has no GL backend (FOCAL_BUILD_GL=OFF); rendering on the CPU";
#endif
    }
    out.renderer = std::make_unique<CpuRenderer>();
    return out;
}

GpuFeatureTimes useGpuFeatures(ChosenRenderer& chosen, const Volume& volume,
                               const FeatureSettings& features, const RenderSettings& settings) {
    GpuFeatureTimes out;
    if (!chosen.gl) {
        return out;
    }
#ifdef FOCAL_HAVE_GL
    if (!requiredFeatures(settings).gradient) {
        out.note = "the mode reads no gradient: the CPU's features";
        return out;
    }
    const std::string why = gl::GlFeatureBuilder::unsupported(volume, features);
    if (!why.empty()) {
        out.note = why;
        return out;
    }
    auto& renderer = static_cast<gl::GlRenderer&>(*chosen.renderer);
    try {
        auto builder = std::make_shared<gl::GlFeatureBuilder>(
            *static_cast<gl::GlContext*>(chosen.glContext.get()));
        builder->build(volume, features);
        renderer.setGpuFeatures(builder.get());
        chosen.glFeatures = builder;
        out.used = true;
        out.gradientMs = builder->gradientMs();
        out.maskMs = builder->maskMs();
    } catch (const gl::GlError& e) {
        out.note = std::string("GPU features: ") + e.what() + "; the CPU's features";
    }
#else
    (void)volume;
    (void)features;
    (void)settings;
#endif
    return out;
}

}  // namespace focal::cli
