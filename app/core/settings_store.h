// Settings remembered between workbench runs (docs/GUI.md): window size, recent files, panel
// state, last W/L preset, last session folder, in $XDG_CONFIG_HOME/focal/settings.json (else
// ~/.config/focal/settings.json). A missing file gives the defaults; a corrupt one a warning too.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/preset_io.h"

namespace focal::app {

// Empty when neither XDG_CONFIG_HOME nor HOME is set (then nothing is remembered).
std::filesystem::path userSettingsPath();

// Never throws: unreadable or malformed files give the defaults and a warning in `warnings`.
io::UserSettings loadUserSettings(const std::filesystem::path& path,
                                  std::vector<std::string>& warnings);
// Writes via a temporary file and rename (a crash never leaves half a file). "" or the error.
std::string saveUserSettings(const std::filesystem::path& path, const io::UserSettings& settings);

}  // namespace focal::app
