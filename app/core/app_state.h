// AppState: what the workbench shows and the panels edit; EditableState is the undoable part.
// Installing a volume or moving the 3D cursor keeps slices, window and camera consistent (paper
// §6). METHOD §0 frames: the cursor is a world point in mm (LPS); slices are index planes.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/core/measurement.h"
#include "app/core/orbit_controller.h"
#include "app/core/render_service.h"
#include "app/core/slice_view_math.h"
#include "app/core/tf_edit.h"
#include "renderer/core/volume.h"
#include "renderer/sampling/slice_sampler.h"

namespace focal::app {

// Everything undo/redo covers (snapshots; edits are reported by the panels, not compared).
struct EditableState {
    WindowLevel window;
    dvec3 cursorWorldMm{0.0};
    RenderScene scene;  // render settings, features, TFs, focal shape
};

// The optional label volume of the current CT: label objects of the TFs match
// its voxels (METHOD §3). It always has the CT's grid: io::loadLabelVolume refuses any other.
struct LoadedLabels {
    VolumePtr volume;                 // int16; null: no label volume
    std::string name;                 // the file name the user chose, or "phantom labels"
    std::string path;                 // "" for built-in labels
    std::vector<LabelCount> present;  // the label values in it, ascending, with voxel counts
};

// A label file the current volume should get, asked for by loading a session that records one
// (app/core/session applySessionLabels). The workbench loads it in the background as the Data
// panel's "Load labels" does, then compares its content hash with the recorded one.
struct LabelFileRequest {
    std::string path;                // absolute, or as the session named it (resolved)
    std::uint64_t expectedHash = 0;  // the session's content_hash; 0: not checked
    std::string sessionPath;         // the session file, for messages
};

struct LoadedVolume {
    VolumePtr volume;
    Histogram histogram;
    std::string name;  // the file or folder name the user chose; never a patient identifier
    std::string path;
    LoadedLabels labels;  // built-in ones (the phantom's) come with the volume; else none
};

struct SliceViewState {
    int slice = 0;
    double zoom = 1.0;
    dvec2 panPx{0.0};
};

struct UiFlags {
    bool presentation = false;  // panels hidden, the 3D view fills the window
    bool showHelp = false;
    bool showStats = true;
    int viewportWidthPx = 0;  // the 3D view's last image size ("frame focal region" fits it)
    int viewportHeightPx = 0;
    bool showDemo = false;
    // High DPI (ui_scale.h): style, fonts and fixed sizes are multiplied by uiScale (ImGui
    // units, "points"); the panels read it here.
    float uiScale = 1.0f;
    bool overlays = true;  // box, focal outline, cursor, triad and text over the 3D view
    RenderBackend renderBackend = RenderBackend::Auto;  // View panel: who draws the 3D view
    // View panel: adaptive quality while dragging (adaptive_quality.h) and the frame rate it holds.
    bool adaptiveQuality = true;
    int targetFps = 30;        // 5-240 frames/s
    int focalHandleDrag = -1;  // 3D view: the resize handle being dragged (focalHandlePoints)
    // Screen rectangles (x, y, w, h in points) of named widgets drawn this frame, written to a
    // screenshot's layout file so that real-input tests know where to click.
    std::vector<std::pair<std::string, std::array<double, 4>>> widgetRects;
};

struct AppState {
    LoadedVolume data;
    EditableState edit;
    std::array<SliceViewState, 3> slices{};
    OrbitController orbit;
    UiFlags ui;
    std::vector<std::string> recentFiles;  // most recent first, at most kMaxRecent
    std::string lastError;                 // the most recent failed load, shown in the Data panel
    std::vector<std::string> messages;     // status lines, newest last
    std::uint64_t sceneVersion = 0;        // bumped on every edit of edit.scene (re-render)
    std::optional<LabelFileRequest> labelRequest;  // consumed by the workbench's label loader
    // The Measurements panel's rulers (world mm of the current volume; a new volume clears them)
    // and the ruler being placed.
    std::vector<Measurement> measurements;
    RulerPlacement ruler;

    static constexpr std::size_t kMaxRecent = 8;
    bool hasVolume() const { return data.volume != nullptr; }
    SliceViewState& sliceState(SliceView v) { return slices[static_cast<std::size_t>(v)]; }
    const SliceViewState& sliceState(SliceView v) const {
        return slices[static_cast<std::size_t>(v)];
    }
};

// Makes `loaded` the current volume: window from the header or histogram, the cursor and every
// slice through the centre, the camera framing the volume. Records the path in recentFiles. The
// labels of the previous volume go (they belong to its grid); loaded.labels become current.
void installVolume(AppState& state, LoadedVolume loaded);
// Makes `labels` the current volume's label volume (the caller checked its grid, as
// io::loadLabelVolume does) and re-renders. clearLabels removes it; label objects stay in the TFs
// and match nothing until labels are loaded again.
void installLabels(AppState& state, LoadedLabels labels);
void clearLabels(AppState& state);
// Centres the focal shape on the 3D cursor (paper §6: "place the focal region there").
void placeFocalAtCursor(AppState& state);
// Moves the focal shape parallel to the screen so that its centre's projection moves by
// (dxPx, dyPx) in a viewport of height viewportHeightPx.
void moveFocalOnScreen(AppState& state, double dxPx, double dyPx, double viewportHeightPx);
// The six resize handles of the focal shape: centre +- half extent along each local axis (world
// mm), in the order +x, -x, +y, -y, +z, -z. A sphere uses its radius on all three axes.
std::array<dvec3, 6> focalHandlePoints(const FocalShape& shape);
// Dragging handle `handle` by (dxPx, dyPx) on a widthPx x heightPx view of `camera`: the extent
// along the handle's axis grows by the drag's component along the axis' screen direction, in mm
// at the handle (both sides move: the centre stays). A sphere grows uniformly. Size >= 0.5 mm.
void resizeFocalWithHandle(AppState& state, int handle, double dxPx, double dyPx,
                           const Camera& camera, int widthPx, int heightPx);
// Moves the 3D cursor and the other views' slices to it (the slice navigator's cross cursor).
void setCursor(AppState& state, const dvec3& worldMm);
void addMessage(AppState& state, std::string message);

}  // namespace focal::app
