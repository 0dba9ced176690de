// One slice view of the slice navigator (paper §6, docs/GUI.md): the slice image with window/
// level, orientation labels at the edges, the cross cursor that sets the 3D cursor, scrolling.
// Drawn into the current ImGui window's remaining content region. Mouse: see docs/GUI.md.
#pragma once

#include <cstdint>
#include <vector>

#include "app/core/app_state.h"
#include "app/gui/gl_texture.h"

namespace focal::app {

// The GPU copy of one view's slice image and what it was made from (rebuilt when that changes).
struct SliceTexture {
    GlTexture texture{false};
    VolumePtr volume;
    int slice = -1;
    WindowLevel window{-1.0, 0.0};
    std::uint64_t sceneVersion = ~std::uint64_t(0);
    std::vector<std::uint8_t> rgba;
};

// Where a view was drawn this frame (for scripts and the screenshot layout file).
struct ViewReport {
    bool drawn = false;
    ScreenRect panel;
    ScreenRect image;
    dvec2 cursorPx{0.0};
    ScreenRect focalBounds{0, 0, 0, 0};  // 3D view: the focal shape's screen bound
    bool dragging = false;  // 3D view: a mouse gesture (orbit, pan, zoom, focal drag) this frame
};

// Returns true when the user moved the 3D cursor or changed the window in this view.
bool drawSliceView(AppState& state, SliceView view, SliceTexture& texture, ViewReport& report);

}  // namespace focal::app
