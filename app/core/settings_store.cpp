// User settings file (see the header): XDG base directory rule, lenient reading (io/preset_io),
// atomic writing. METHOD: none (workbench plumbing).
// Choices: an empty XDG_CONFIG_HOME counts as unset, as the XDG spec says.
#include "app/core/settings_store.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

#include "io/io_error.h"

namespace focal::app {

std::filesystem::path userSettingsPath() {
    const char* xdg = std::getenv("XDG_CONFIG_HOME");
    if (xdg != nullptr && xdg[0] != '\0') {
        return std::filesystem::path(xdg) / "focal" / "settings.json";
    }
    const char* home = std::getenv("HOME");
    if (home != nullptr && home[0] != '\0') {
        return std::filesystem::path(home) / ".config" / "focal" / "settings.json";
    }
    return {};
}

io::UserSettings loadUserSettings(const std::filesystem::path& path,
                                  std::vector<std::string>& warnings) {
    if (path.empty()) {
        return {};
    }
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        return {};  // first run
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        warnings.push_back(path.string() + ": cannot read the settings file (using defaults)");
        return {};
    }
    std::ostringstream text;
    text << in.rdbuf();
    try {
        return io::parseUserSettings(text.str(), path.string(), warnings);
    } catch (const std::exception& e) {
        warnings.push_back(std::string(e.what()) + " (settings file ignored, using defaults)");
        return {};
    }
}

std::string saveUserSettings(const std::filesystem::path& path, const io::UserSettings& settings) {
    if (path.empty()) {
        return "no settings folder (neither XDG_CONFIG_HOME nor HOME is set)";
    }
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) {
        return path.parent_path().string() + ": cannot create the folder: " + ec.message();
    }
    std::filesystem::path tmp = path;
    tmp += ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << io::userSettingsToJson(settings);
        if (!out) {
            return tmp.string() + ": cannot write the settings file";
        }
    }
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        return path.string() + ": cannot replace the settings file: " + ec.message();
    }
    return "";
}

}  // namespace focal::app
