// The Renderer interface (CPU now, GL later), the pixel region of a request and what the active
// modes need from feature extraction (METHOD §7: nothing is computed that no mode reads).
// A region is a half-open pixel rectangle; pixels outside it are left untouched.
#pragma once

#include <algorithm>

#include "renderer/core/frame_stats.h"
#include "renderer/core/image.h"
#include "renderer/core/render_settings.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/render_inputs.h"

namespace focal {

// Pixels [x0, x1) x [y0, y1). The default (x1 < 0) means the whole image.
struct PixelRegion {
    int x0 = 0;
    int y0 = 0;
    int x1 = -1;
    int y1 = -1;
    static PixelRegion whole() { return {}; }
    PixelRegion clipped(int width, int height) const {
        if (x1 < 0 || y1 < 0) {
            return {0, 0, width, height};
        }
        return {std::clamp(x0, 0, width), std::clamp(y0, 0, height), std::clamp(x1, 0, width),
                std::clamp(y1, 0, height)};
    }
};

class Renderer {
public:
    virtual ~Renderer() = default;
    // Renders the region of `image` (its size is the frame size) and fills `stats`. Called by the
    // GUI's render service, the CLI, the bench and the tests; never throws for any input data
    // (a missing volume or camera gives a transparent image).
    virtual void render(const RenderInputs& inputs, const RenderSettings& settings,
                        const PixelRegion& region, Image& image, FrameStats& stats) = 0;
};

// The feature parts the settings read: the mask for boundary/dmip (and the mask debug view), the
// gradient for the silhouette (ks > 0) and for shaded dvr / boundary. Iso normals use central
// differences of f when no gradient volume is built.
FeatureRequest requiredFeatures(const RenderSettings& settings);

}  // namespace focal
