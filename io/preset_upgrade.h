// Schema upgrades of preset, session and TF files: a parsed document of an earlier `version` is
// rewritten one step at a time (N -> N+1) up to kPresetVersion before it is read, so every file an
// earlier build wrote still loads. io-internal (nlohmann/json); METHOD: none (presets/README.md).
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>

namespace focal::io::detail {

// Rewrites a version-N document (the JSON object) into version N+1, "version" aside.
using SchemaStep = void (*)(nlohmann::ordered_json& document);

// The steps from version 1: presetUpgradeSteps()[i] takes version i+1 to i+2, so their count is
// kPresetVersion - 1. Empty while version 1 is the current schema.
std::span<const SchemaStep> presetUpgradeSteps();

// Runs the steps from the document's version up to the newest the list reaches (steps.size() + 1)
// and writes that version into it. IoError(sourceName, "version: ...") when "version" is missing,
// not an integer, below 1, or newer than this build reads.
void upgradeSchema(nlohmann::ordered_json& document, const std::string& sourceName,
                   std::span<const SchemaStep> steps);

}  // namespace focal::io::detail
