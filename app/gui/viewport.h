// The 3D viewport (docs/GUI.md): drawn in the background draw list of its screen rect, so mouse
// gestures reach the camera only when ImGui does not want the mouse (!io.WantCaptureMouse).
// Shows the renderer's image when there is one, and always the volume box, 3D cursor and triad.
#pragma once

#include "app/core/app_state.h"
#include "app/gui/gl_texture.h"
#include "app/gui/slice_view.h"
#include "renderer/core/frame_stats.h"

namespace focal::app {

// The rendered picture to show (null when no renderer image exists yet).
struct ViewportImage {
    const GlTexture* texture = nullptr;
    const char* status = "";            // e.g. "coarse 1/4" or "full"
    const FrameStats* stats = nullptr;  // of the image shown
    // Where first-hit picks (rulers, the HU probe) take the scene's features from: the render
    // service's cache while it is idle and the CPU drew the shown frame, so the lookup finds what
    // that frame used. Null: picks only for settings that need no features.
    FeatureCache* features = nullptr;
};

// Handles orbit / pan / zoom and draws the overlays. Returns true when the camera changed.
bool drawViewport3D(AppState& state, const ScreenRect& rect, const ViewportImage& image,
                    ViewReport& report);

}  // namespace focal::app
