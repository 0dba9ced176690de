// `set KEY VALUE` of workbench scripts: a named field of AppState from text (docs/GUI.md).
// Keys: window (preset name or "W L"), window.width, window.level, camera.view (standard view),
// camera.projection, camera.yaw / camera.pitch (deg), camera.zoom (wheel steps), ui.presentation.
#pragma once

#include <string>
#include <vector>

#include "app/core/app_state.h"

namespace focal::app {

// Empty on success, otherwise what was wrong (naming the key and the accepted values).
std::string applySetting(AppState& state, const std::string& key, const std::string& value);
std::vector<std::string> settingKeys();

}  // namespace focal::app
