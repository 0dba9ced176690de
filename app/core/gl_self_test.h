// The render service's start-up self-test of the GL backend (docs/GL.md): a 16 x 16 frame of the
// phantom (boundary context, focal dvr sphere) drawn by the candidate renderer and by the CPU, held
// to the parity tolerances of METHOD §8 "Backends" (max 4/255 per channel, mean 0.5/255).
#pragma once

#include <optional>
#include <string>

#include "renderer/core/image.h"
#include "renderer/renderer.h"

namespace focal::app {

inline constexpr double kSelfTestMaxAbs255 = 4.0;   // per channel, any covered pixel
inline constexpr double kSelfTestMeanAbs255 = 0.5;  // over covered pixels and channels
inline constexpr int kSelfTestSizePx = 16;

// How two frames of the same view differ, in 1/255, over the pixels either covers (alpha over
// 1/255, as tests/renderer/gl_parity_test.cpp counts them).
struct FrameDifference {
    int coveredPixels = 0;
    double maxAbs255 = 0.0;
    double meanAbs255 = 0.0;
    int worstX = -1;  // the pixel of maxAbs255; -1 when nothing is covered
    int worstY = -1;
};
// Sizes must agree; a non-finite channel counts as a difference of 1e9/255.
FrameDifference frameDifference(const Image& reference, const Image& candidate);
bool withinSelfTestTolerance(const FrameDifference& d);
// "GL self-test failed: max difference 25.5/255 at pixel (3,7)" (or the mean, when the max passed).
std::string selfTestFailure(const FrameDifference& d);

// Draws the self-test scene with `candidate` and with a CpuRenderer and compares them; nullopt
// when they agree, else selfTestFailure's message. FOCAL_GL_FAIL=selftest in the environment
// perturbs the candidate's image first (8/255 on one covered pixel), so the tests can check the
// fall-back. Exceptions of the candidate propagate.
std::optional<std::string> runSelfTest(Renderer& candidate);

}  // namespace focal::app
