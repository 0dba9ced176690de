// Preset lookup by name (see the header). The executable's own path comes from /proc/self/exe,
// not argv[0] or the working folder, so `focal` finds its presets from any cwd and after the
// prefix is moved. METHOD: none (docs/DEVELOPING.md, "Install and package").
#include "app/core/preset_lookup.h"

#include <algorithm>
#include <stdexcept>
#include <system_error>

#include "app/core/session.h"

// Set by app/CMakeLists.txt from GNUInstallDirs and the source and build folders.
#ifndef FOCAL_PRESETS_FROM_BINDIR
#define FOCAL_PRESETS_FROM_BINDIR "../share/focal/presets"
#endif
#ifndef FOCAL_BUILD_DIR
#define FOCAL_BUILD_DIR ""
#endif
#ifndef FOCAL_SOURCE_PRESET_DIR
#define FOCAL_SOURCE_PRESET_DIR ""
#endif

namespace focal::app {
namespace fs = std::filesystem;

namespace {

// Both made absolute and normal, so "build/app/../app/focal" is inside "build".
bool isInside(const fs::path& file, const fs::path& dir) {
    if (dir.empty()) {
        return false;
    }
    std::error_code ec;
    const fs::path f = fs::weakly_canonical(file, ec);
    const fs::path d = fs::weakly_canonical(dir, ec);
    if (ec || d.empty()) {
        return false;
    }
    auto fi = f.begin();
    for (auto di = d.begin(); di != d.end(); ++di, ++fi) {
        if (di->empty()) {  // a trailing '/' of the folder
            continue;
        }
        if (fi == f.end() || *fi != *di) {
            return false;
        }
    }
    return true;
}

std::string joined(const std::vector<std::string>& items) {
    std::string out;
    for (const std::string& s : items) {
        out += (out.empty() ? "" : ", ") + s;
    }
    return out;
}

}  // namespace

PresetLayout builtInPresetLayout() {
    return PresetLayout{FOCAL_PRESETS_FROM_BINDIR, FOCAL_BUILD_DIR, FOCAL_SOURCE_PRESET_DIR};
}

std::vector<fs::path> presetSearchDirs(const fs::path& executable, const PresetLayout& layout) {
    std::vector<fs::path> dirs;
    const fs::path installed = layout.presetsFromExecutableDir.is_absolute()
                                   ? layout.presetsFromExecutableDir
                                   : executable.parent_path() / layout.presetsFromExecutableDir;
    dirs.push_back(installed.lexically_normal());
    if (!layout.sourcePresetDir.empty() && isInside(executable, layout.buildDir)) {
        dirs.push_back(layout.sourcePresetDir.lexically_normal());
    }
    return dirs;
}

std::vector<fs::path> presetSearchDirs() {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec) {  // no /proc: only an absolute install location can be known
        const PresetLayout layout = builtInPresetLayout();
        return layout.presetsFromExecutableDir.is_absolute()
                   ? std::vector<fs::path>{layout.presetsFromExecutableDir}
                   : std::vector<fs::path>{};
    }
    return presetSearchDirs(self, builtInPresetLayout());
}

bool isPresetName(const std::string& argument) {
    const std::string ext = ".json";
    const bool endsJson = argument.size() >= ext.size() &&
                          argument.compare(argument.size() - ext.size(), ext.size(), ext) == 0;
    return !argument.empty() && argument.find('/') == std::string::npos && !endsJson;
}

std::vector<std::string> presetNames(const std::vector<fs::path>& dirs) {
    std::vector<std::string> names;
    for (const fs::path& dir : dirs) {
        for (const fs::path& file : listPresetFiles(dir)) {
            names.push_back(file.stem().string());
        }
    }
    std::sort(names.begin(), names.end());
    names.erase(std::unique(names.begin(), names.end()), names.end());
    return names;
}

fs::path resolvePreset(const std::string& argument, const std::vector<fs::path>& dirs) {
    if (!isPresetName(argument)) {
        return argument;
    }
    std::vector<std::string> searched;
    for (const fs::path& dir : dirs) {
        std::error_code ec;
        const fs::path file = dir / (argument + ".json");
        if (fs::is_regular_file(file, ec)) {
            return file;
        }
        searched.push_back(dir.string() + (fs::is_directory(dir, ec) ? "" : " (missing)"));
    }
    const std::vector<std::string> names = presetNames(dirs);
    throw std::invalid_argument(
        "preset '" + argument + "': no such preset name; searched " +
        (searched.empty() ? std::string("no folder") : joined(searched)) +
        "; available: " + (names.empty() ? std::string("none") : joined(names)) +
        " (a path to a preset file must contain '/' or end in .json)");
}

fs::path resolvePreset(const std::string& argument) {
    return resolvePreset(argument, presetSearchDirs());
}

}  // namespace focal::app
