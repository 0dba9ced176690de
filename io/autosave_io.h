// The workbench's autosave file: the session (the sidecar's JSON) plus what only this local file
// holds: the volume's path, to reopen it, and the exact orbit view, window and cursor.
// METHOD: none (docs/RELIABILITY.md). Exported sidecars never hold these paths.
#pragma once

#include <cstdint>
#include <string>

#include "io/preset_io.h"

namespace focal::io {

inline constexpr int kAutosaveVersion = 1;

// The workbench's view as it was, bit for bit: a preset's camera comes back only as the nearest
// orbit pose, and window and cursor are not preset fields.
struct AutosaveView {
    dvec3 orbitTargetMm{0.0};
    double orbitDistanceMm = 500.0;
    double orbitYawRad = 0.0;
    double orbitPitchRad = 0.0;
    bool orthographic = false;
    double fovYRad = 0.5235987755982988;
    double windowWidthHu = 400.0;
    double windowLevelHu = 40.0;
    dvec3 cursorWorldMm{0.0};
};

struct AutosaveRecord {
    Preset session;          // sessionPreset(): settings, shape, TFs, camera, volume hash, labels
    std::string volumePath;  // the volume to reopen ("phantom:..." for the built-in one)
    AutosaveView view;
    std::int64_t pid = 0;  // the process that wrote it (its lock file is session-<pid>.lock)
};

// {"focal_autosave": 1, "pid": ..., "volume_path": ..., "view": {...}, "session": {...}}.
std::string autosaveToJson(const AutosaveRecord& record);
// IoError(sourceName, ...) for malformed JSON, a file that is not a focal autosave (no
// "focal_autosave"), a newer autosave version, or a bad field (the session's errors say
// "session.").
AutosaveRecord parseAutosave(const std::string& jsonText, const std::string& sourceName);

}  // namespace focal::io
