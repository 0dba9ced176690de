// Where presets are found by name: beside the installed executable (<prefix>/share/focal/presets,
// from /proc/self/exe, so a moved prefix still works), then the source tree's presets/ when the
// executable runs from its build tree. METHOD: none (docs/DEVELOPING.md, "Install and package").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace focal::app {

// How an executable and its presets sit relative to each other (all fixed at configure time).
struct PresetLayout {
    // From the executable's folder to the installed presets, e.g. "../share/focal/presets".
    std::filesystem::path presetsFromExecutableDir;
    // The build tree; an executable inside it reads sourcePresetDir too.
    std::filesystem::path buildDir;
    std::filesystem::path sourcePresetDir;
};

// The layout this program was configured with.
PresetLayout builtInPresetLayout();

// The folders a preset name is looked up in, in order: the installed presets beside `executable`,
// then sourcePresetDir when `executable` lies inside buildDir. Folders that do not exist are kept
// (the not-found message lists every place searched).
std::vector<std::filesystem::path> presetSearchDirs(const std::filesystem::path& executable,
                                                    const PresetLayout& layout);

// presetSearchDirs of this process (its /proc/self/exe) and builtInPresetLayout.
std::vector<std::filesystem::path> presetSearchDirs();

// True when a --preset argument is a name ("liver-dvr"): no '/' and no ".json" ending. Anything
// else is a path, read as given.
bool isPresetName(const std::string& argument);

// The preset names (file stems of *.json) in `dirs`, sorted, each once.
std::vector<std::string> presetNames(const std::vector<std::filesystem::path>& dirs);

// A --preset argument as a file: a path is returned unchanged; a name is the first
// dirs[i]/NAME.json that exists. An unknown name throws std::invalid_argument listing the folders
// searched and the names available.
std::filesystem::path resolvePreset(const std::string& argument,
                                    const std::vector<std::filesystem::path>& dirs);

// resolvePreset against this process's presetSearchDirs().
std::filesystem::path resolvePreset(const std::string& argument);

}  // namespace focal::app
