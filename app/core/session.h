// Sessions (issue 6 items 4, 5, 7): the workbench state <-> io::Preset, so a screenshot's sidecar
// JSON reproduces the 3D view with `focal render`, and presets/sessions load into the workbench.
// METHOD §0: sidecars use world positions and the explicit camera (bit-exact); no patient data.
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
// size and background, and the session facts (program, volume hash, dims, spacing). Never the
// volume's path or name.
io::Preset sessionPreset(const AppState& state, int widthPx, int heightPx, const vec3& background);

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
