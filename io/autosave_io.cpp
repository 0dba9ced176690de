// Autosave file reader/writer (see the header). METHOD: none (docs/RELIABILITY.md).
// Choices: doubles are written with nlohmann's round-trip precision so the view comes back bit
// for bit; the session block is the sidecar's JSON, read by parsePreset.
#include "io/autosave_io.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "io/io_error.h"

namespace focal::io {

namespace {

using json = nlohmann::ordered_json;

json d3(const dvec3& v) {
    return json::array({v.x, v.y, v.z});
}

double number(const json& o, const char* key, const std::string& file, const std::string& path) {
    const auto it = o.find(key);
    if (it == o.end() || !it->is_number() || !std::isfinite(it->get<double>())) {
        throw IoError(file, path + "." + key + ": expected a finite number");
    }
    return it->get<double>();
}

dvec3 vector3(const json& o, const char* key, const std::string& file, const std::string& path) {
    const auto it = o.find(key);
    if (it == o.end() || !it->is_array() || it->size() != 3) {
        throw IoError(file, path + "." + key + ": expected an array of 3 numbers");
    }
    dvec3 v(0.0);
    for (std::size_t i = 0; i < 3; ++i) {
        const json& e = (*it)[i];
        if (!e.is_number() || !std::isfinite(e.get<double>())) {
            throw IoError(file, path + "." + key + ": expected an array of 3 finite numbers");
        }
        v[static_cast<int>(i)] = e.get<double>();
    }
    return v;
}

}  // namespace

std::string autosaveToJson(const AutosaveRecord& r) {
    json j;
    j["focal_autosave"] = kAutosaveVersion;
    j["pid"] = r.pid;
    j["volume_path"] = r.volumePath;
    const AutosaveView& v = r.view;
    j["view"] = {{"orbit_target_mm", d3(v.orbitTargetMm)}, {"orbit_distance_mm", v.orbitDistanceMm},
                 {"orbit_yaw_rad", v.orbitYawRad},         {"orbit_pitch_rad", v.orbitPitchRad},
                 {"orthographic", v.orthographic},         {"fov_y_rad", v.fovYRad},
                 {"window_width_hu", v.windowWidthHu},     {"window_level_hu", v.windowLevelHu},
                 {"cursor_world_mm", d3(v.cursorWorldMm)}};
    j["session"] = json::parse(presetToJson(r.session));
    return j.dump(2) + "\n";
}

AutosaveRecord parseAutosave(const std::string& text, const std::string& file) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        throw IoError(file, std::string("malformed JSON: ") + e.what());
    }
    if (!j.is_object() || !j.contains("focal_autosave")) {
        throw IoError(file, "not a focal autosave file (no \"focal_autosave\" key)");
    }
    const json& version = j["focal_autosave"];
    if (!version.is_number_integer() || version.get<long long>() < 1 ||
        version.get<long long>() > kAutosaveVersion) {
        throw IoError(file, "focal_autosave: expected 1 to " + std::to_string(kAutosaveVersion) +
                                ", got " + version.dump());
    }
    AutosaveRecord r;
    if (!j.contains("pid") || !j["pid"].is_number_integer()) {
        throw IoError(file, "pid: expected an integer");
    }
    r.pid = j["pid"].get<std::int64_t>();
    if (!j.contains("volume_path") || !j["volume_path"].is_string()) {
        throw IoError(file, "volume_path: expected a string");
    }
    r.volumePath = j["volume_path"].get<std::string>();
    if (!j.contains("view") || !j["view"].is_object()) {
        throw IoError(file, "view: expected an object");
    }
    const json& v = j["view"];
    r.view.orbitTargetMm = vector3(v, "orbit_target_mm", file, "view");
    r.view.orbitDistanceMm = number(v, "orbit_distance_mm", file, "view");
    r.view.orbitYawRad = number(v, "orbit_yaw_rad", file, "view");
    r.view.orbitPitchRad = number(v, "orbit_pitch_rad", file, "view");
    if (!v.contains("orthographic") || !v["orthographic"].is_boolean()) {
        throw IoError(file, "view.orthographic: expected true or false");
    }
    r.view.orthographic = v["orthographic"].get<bool>();
    r.view.fovYRad = number(v, "fov_y_rad", file, "view");
    r.view.windowWidthHu = number(v, "window_width_hu", file, "view");
    r.view.windowLevelHu = number(v, "window_level_hu", file, "view");
    r.view.cursorWorldMm = vector3(v, "cursor_world_mm", file, "view");
    if (!(r.view.orbitDistanceMm > 0.0) || !(r.view.windowWidthHu > 0.0)) {
        throw IoError(file, "view: expected orbit_distance_mm > 0 and window_width_hu > 0");
    }
    if (!j.contains("session")) {
        throw IoError(file, "session: missing");
    }
    // The session's own messages name its fields from its top: prefixed so they say "session.".
    try {
        r.session = parsePreset(j["session"].dump(), file).preset;
    } catch (const IoError& e) {
        throw IoError(file, "session." + e.problem());
    }
    return r;
}

}  // namespace focal::io
