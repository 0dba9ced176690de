// Sessions (docs/GUI.md): the workbench state <-> io::Preset, its label volume record
// included, so a sidecar reproduces the 3D view with `focal render`; presets and sessions load into
// the workbench with their labels. METHOD §0: sidecars use world positions, explicit camera.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "app/core/app_state.h"
#include "io/preset_io.h"

namespace focal::app {

// "focal 0.1.0" (the CMake project version).
std::string programVersion();

// The preset that renders the 3D view exactly as the workbench does: every render and feature
// setting, both TFs, the focal shape, the orbit camera as an explicit world camera, the image
// size and background, and the session facts (program, volume hash, dims, spacing, and the label
// volume: sessionLabels). Never the volume's path or name.
io::Preset sessionPreset(const AppState& state, int widthPx, int heightPx, const vec3& background);

// The sidecar's session.render record (docs/GL.md): the renderer asked for and what drew the frame,
// `drawnBy` (RenderedFrame::backend) followed by its GL renderer string in brackets when GL drew.
io::SessionInfo::Render sessionRender(RenderBackend asked, const std::string& drawnBy,
                                      const std::string& glRenderer);

// The label volume the 3D view renders with, as session.label_volume records it: none; "phantom"
// for the built-in phantom's own labels (rebuilt from the volume, so no file); or the label file's
// absolute path and content hash. The label file's path is the one path a sidecar holds: without
// it `focal render` cannot find the labels again.
io::SessionLabels sessionLabels(const AppState& state);

// Gives the current volume the label volume `preset` records (nothing when it records none), as
// the Data panel's label loading does: "none" clears the labels; "phantom" installs the built-in
// phantom's labels; a file sets state.labelRequest (the workbench loads it in the background and
// checks the recorded hash). When the record cannot be honoured (no volume, phantom labels for
// another volume, a missing file), volume and labels stay, state.lastError says why (naming the
// session, the field and the file) and that message is returned; else "".
std::string applySessionLabels(AppState& state, const io::Preset& preset,
                               const std::filesystem::path& presetPath);

// Loads a preset or session into the workbench: scene settings, TFs, features, focal shape
// (resolved on the current volume) and the camera (as the nearest orbit pose; see
// orbitPoseFromCamera). Returns warnings (e.g. a session saved on another volume).
std::vector<std::string> applyPreset(AppState& state, const io::Preset& preset,
                                     double viewportAspect);

// "shot.png" -> "shot.session.json" (the sidecar beside a screenshot).
std::filesystem::path sidecarPath(const std::filesystem::path& png);

// The *.json files of a folder, sorted by name (the Presets panel lists presets/ at run time).
std::vector<std::filesystem::path> listPresetFiles(const std::filesystem::path& dir);

// Turntable export: the camera yaw of frame i of n (one full turn, frame 0 = the current yaw).
double turntableYawRad(double startYawRad, int frame, int frames);

}  // namespace focal::app
