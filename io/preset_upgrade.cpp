// Schema upgrade steps and their runner (see the header). METHOD: none (presets/README.md).
// Choices: a step sees only documents of its own version, so each stays a small, local rewrite;
// a version newer than this build is refused rather than read in part.
#include "io/preset_upgrade.h"

#include "io/io_error.h"

namespace focal::io::detail {

// Oldest first: step i upgrades version i+1 to i+2. None while version 1 is the current schema;
// raising kPresetVersion adds its step here (`constexpr SchemaStep kSteps[] = {&v1ToV2};`), and
// PresetUpgrade.EveryVersionHasItsStep fails until it does.
std::span<const SchemaStep> presetUpgradeSteps() {
    return {};
}

void upgradeSchema(nlohmann::ordered_json& document, const std::string& sourceName,
                   std::span<const SchemaStep> steps) {
    const long long newest = static_cast<long long>(steps.size()) + 1;
    const auto it = document.find("version");
    if (it == document.end()) {
        throw IoError(sourceName, "version: missing (expected an integer from 1 to " +
                                      std::to_string(newest) + ")");
    }
    if (!it->is_number_integer() || it->get<long long>() < 1) {
        throw IoError(sourceName, "version: expected an integer from 1 to " +
                                      std::to_string(newest) + ", got " + it->dump());
    }
    const long long version = it->get<long long>();
    if (version > newest) {
        throw IoError(sourceName, "version: " + std::to_string(version) +
                                      " is newer than this build reads (up to " +
                                      std::to_string(newest) + "); open it with a newer focal");
    }
    for (long long v = version; v < newest; ++v) {
        steps[static_cast<std::size_t>(v - 1)](document);
    }
    document["version"] = newest;
}

}  // namespace focal::io::detail
