// What the active modes read from feature extraction (METHOD §7: nothing is computed that no
// mode reads). Shared by every backend, so the CPU and GL renderers ask for the same features.
#include "renderer/renderer.h"

namespace focal {

FeatureRequest requiredFeatures(const RenderSettings& s) {
    FeatureRequest r;
    const ContextMode m = s.context.mode;
    r.mask = m == ContextMode::Boundary || m == ContextMode::Dmip || s.debug == DebugView::Mask;
    r.gradient =
        (m == ContextMode::Boundary && (s.context.boundary.ks > 0.0f || s.context.shading)) ||
        (m == ContextMode::Dvr && s.context.shading);
    return r;
}

}  // namespace focal
