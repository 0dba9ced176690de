// CpuRenderer: a fixed grid of 16 x 16 pixel tiles over tbb::parallel_for, the same code path for
// every pixel, so 1 and 8 threads give the same bits (METHOD §8); the reference mode (double,
// h = s_min/16, TF from control points, no jitter / termination / skipping) as ground truth (§4).
#pragma once

#include <vector>

#include "renderer/compositing.h"
#include "renderer/renderer.h"

namespace focal {

class CpuRenderer final : public Renderer {
public:
    static constexpr int kTileSize = 16;

    void render(const RenderInputs& inputs, const RenderSettings& settings,
                const PixelRegion& region, Image& image, FrameStats& stats) override;
    // Whole image.
    void render(const RenderInputs& inputs, const RenderSettings& settings, Image& image,
                FrameStats& stats) {
        render(inputs, settings, PixelRegion::whole(), image, stats);
    }

    // One world ray through exactly the per-pixel code of render() (for tests and probes): the
    // lattice jitter is given; doublePrecision runs the double path with the exact TF at the
    // settings' step (reference settings still force h = s_min/16, no jitter/termination/skip).
    struct RayResult {
        RgbaT<double> colour;
        double firstHitT = 0.0;  // +inf when nothing reached alpha 0.5
        FrameCounters counters;
        int segments = 0;
    };
    RayResult traceRay(const RenderInputs& inputs, const RenderSettings& settings,
                       const DRay& worldRay, double jitter, bool doublePrecision) const;
};

}  // namespace focal
