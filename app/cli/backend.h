// Choosing the renderer a headless command draws with (`--backend auto|cpu|gl`, docs/GL.md): GL on
// a hardware OpenGL 4.3 implementation, the CPU renderer otherwise or when GL fails, with one
// message saying what was missing and which fall-back was taken.
#pragma once

#include <memory>
#include <string>

#include "renderer/renderer.h"

namespace focal::cli {

// The METHOD §2 features built on the GPU for a GL frame (useGpuFeatures): what the passes took.
struct GpuFeatureTimes {
    bool used = false;
    double gradientMs = 0.0;  // smoothing, gradient, |g| and the int16 gradient
    double maskMs = 0.0;      // tau, NMS and hysteresis: what a tau change costs
    std::string note;         // why the CPU's features were used, when GL drew without them
};

struct ChosenRenderer {
    std::shared_ptr<void> glContext;   // keeps the GL context alive (null on the CPU)
    std::shared_ptr<void> glFeatures;  // the GPU feature builder of useGpuFeatures, if any
    std::unique_ptr<Renderer> renderer;
    bool gl = false;
    std::string glDescription;  // GL_RENDERER, GL_VENDOR, GL_VERSION when GL was tried and made
    std::string note;           // why the CPU draws when GL was asked for or tried; else empty
    // What drew the last frame: "cpu", "gl" or "cpu (fall-back: ...)".
    std::string lastBackend() const;
};

// The GL backend's texture options as the command line spells them (GlRendererOptions).
struct GlTextureWords {
    std::string volume = "int16";    // --gl-volume-format int16 | snorm16 | float32
    std::string gradient = "int16";  // --gl-gradient-format int16 | snorm16
    bool hardwareFilter = false;     // --gl-hardware-filter
};

// choice: "auto" (GL only on hardware), "gl" (GL, software rasterisers included) or "cpu".
// Throws std::invalid_argument for another word (in `choice` or `textures`).
ChosenRenderer chooseRenderer(const std::string& choice, const GlTextureWords& textures = {});

// When `chosen` draws on GL: builds the features of `settings` on the GPU and makes the renderer
// read them (a frame then needs no CPU gradient or mask upload). Only for modes that read the
// gradient: the shader shades with a bound gradient, which a mode without one must not see (as
// the workbench's render service). A GL failure leaves the CPU's features in use, said in `note`.
GpuFeatureTimes useGpuFeatures(ChosenRenderer& chosen, const Volume& volume,
                               const FeatureSettings& features, const RenderSettings& settings);

}  // namespace focal::cli
