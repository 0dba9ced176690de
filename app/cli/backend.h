// Choosing the renderer a headless command draws with (`--backend auto|cpu|gl`, docs/GL.md): GL on
// a hardware OpenGL 4.3 implementation, the CPU renderer otherwise or when GL fails, with one
// message saying what was missing and which fall-back was taken.
#pragma once

#include <memory>
#include <string>

#include "renderer/renderer.h"

namespace focal::cli {

struct ChosenRenderer {
    std::shared_ptr<void> glContext;  // keeps the GL context alive (null on the CPU)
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

}  // namespace focal::cli
