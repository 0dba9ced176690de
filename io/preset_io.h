// Presets and sessions: JSON <-> settings, features, TFs, camera, focal shape, image size, session
// facts and label volume record; schema version, unknown keys warned, an IoError per bad field
// (JSON path); the user settings file. METHOD §0, §2, §3, §5-§6: mm; positions per `positions`.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/classify/transfer_function.h"
#include "renderer/core/camera.h"
#include "renderer/core/render_settings.h"
#include "renderer/core/volume.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/focal/focal_shape.h"

namespace focal::io {

inline constexpr int kPresetVersion = 1;

// Output image of a preset (the CLI's --size overrides it).
struct ImageSpec {
    int width = 512;
    int height = 512;
    vec3 background{0.0f};  // linear RGB the premultiplied image is composited over
};

// What camera.eye_mm / target_mm and focal.shape.centre_mm are measured from. Presets use the
// volume centre (portable between volumes); workbench sessions use world mm, so the camera and
// the shape come back bit for bit (x - c + c is not always x in floating point).
enum class PositionFrame : std::uint8_t { VolumeCentre, World };
std::string_view toString(PositionFrame f);  // "volume-centre", "world"
std::optional<PositionFrame> positionFrameFromString(std::string_view s);

// The label volume a session was rendered with (label objects of the TFs match its voxels):
// "session.label_volume" {"source": "none" | "phantom" | "file", "path": ..., "content_hash": ...}.
// A path, unlike the volume's, is recorded: nothing else can find the label file again.
struct SessionLabels {
    enum class Source : std::uint8_t {
        None,     // rendered without labels
        Phantom,  // the built-in phantom's own labels, rebuilt from the phantom volume (no file)
        File,     // a label file: path and content hash
    };
    Source source = Source::None;
    std::string path;               // File: absolute when the workbench writes it
    std::uint64_t contentHash = 0;  // File: Volume::contentHash() of the labels; 0: not checked
};
std::string_view toString(SessionLabels::Source s);  // "none", "phantom", "file"
std::optional<SessionLabels::Source> sessionLabelSourceFromString(std::string_view s);
// The file a File record names: relative paths (hand-written sidecars) are taken from the folder
// of `presetPath`, the sidecar that holds the record.
std::filesystem::path sessionLabelFile(const std::filesystem::path& presetPath,
                                       const SessionLabels& labels);

// A ruler of the workbench's Measurements panel ("session.measurements", docs/GUI.md): two world
// points (LPS mm, whatever the preset's positions frame); its length is |b - a|.
struct SessionMeasurement {
    std::string name;
    dvec3 aMm{0.0};
    dvec3 bMm{0.0};
    bool operator==(const SessionMeasurement&) const = default;
};

// Facts the workbench writes beside a screenshot so the picture can be reproduced and its volume
// recognised. Never the volume's path, file name or any DICOM patient/study field.
struct SessionInfo {
    std::string program;           // "focal 0.1.0"
    std::uint64_t volumeHash = 0;  // Volume::contentHash(), written as 16 hex digits
    std::array<int, 3> volumeDims{0, 0, 0};
    dvec3 volumeSpacingMm{0.0};
    std::optional<SessionLabels> labels;  // nullopt: not recorded (presets, older sidecars)
    std::vector<SessionMeasurement> measurements;  // none in older sidecars
    // "session.render": which renderer was asked for ("auto", "cpu", "gl") and what drew the
    // picture (the frame's backend, e.g. "cpu (...)", or "gl (<GL renderer, vendor, version>)").
    // nullopt: not recorded (older sidecars). `focal render` does not read it back.
    struct Render {
        std::string backend;
        std::string drawnBy;
    };
    std::optional<Render> render;
};

// Everything a preset file describes. Positions are RELATIVE TO THE VOLUME CENTRE (the centre of
// the volume's index box in world mm, Volume::centreWorld()): camera.eyeMm / targetMm and the
// focal shape's pose.centreMm. resolveCamera() / resolveFocalShape() make them world positions.
struct Preset {
    std::string name;
    std::string description;
    RenderSettings settings;
    FeatureSettings features;  // gradient operator, sigma, tau ... (METHOD §2)
    PositionFrame positions = PositionFrame::VolumeCentre;
    std::optional<SessionInfo> session;  // written by the workbench's screenshot export
    TransferFunction contextTf = tfPresetSoftTissue();
    TransferFunction focalTf = tfPresetContrastVessels();
    std::optional<FocalShape> focalShape;  // none: no focal region
    CameraPlacement cameraPlacement = CameraPlacement::Fit;
    Camera camera;  // relative to the volume centre (Explicit), or direction + intrinsics (Fit)
    ImageSpec image;
};

struct PresetLoad {
    Preset preset;
    // "<file>: unknown key context.boundry (ignored), did you mean context.boundary?", ...
    std::vector<std::string> warnings;
};

// Parse a preset. `sourceName` names the file in messages. `overrides` are "json.path=value"
// (value parsed as JSON, else taken as a string), applied before parsing, e.g.
// "context.boundary.ks=1.5", "context.mode=dmip"; an override of an unknown key is an error
// (with the nearest valid key). A file of an earlier schema version is upgraded first
// (io/preset_upgrade.h). Throws IoError(sourceName, "<json.path>: expected ..., got ...") on the
// first bad field, a missing, malformed or newer version, or malformed JSON.
PresetLoad parsePreset(const std::string& jsonText, const std::string& sourceName,
                       const std::vector<std::string>& overrides = {});
PresetLoad loadPreset(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides = {});
// Pretty JSON (2-space indent) with every field written.
std::string presetToJson(const Preset& preset);
void savePreset(const std::filesystem::path& path, const Preset& preset);

// A transfer function file on its own: {"version": 1, "transfer_function": {...}}.
TransferFunction parseTransferFunction(const std::string& jsonText, const std::string& sourceName,
                                       std::vector<std::string>* warnings = nullptr);
std::string transferFunctionToJson(const TransferFunction& tf);

// World-space camera / shape for a volume (aspect = width / height of the output image), honouring
// preset.positions (World: eye, target and centre are used as written).
Camera resolveCamera(const Preset& preset, const Volume& volume, double aspect);
FocalShape resolveFocalShape(const FocalShape& relative, const Volume& volume);
std::optional<FocalShape> resolveFocalShape(const Preset& preset, const Volume& volume);
// Empty when the preset has no session facts or they match `volume`; otherwise what differs
// ("session.volume_hash: the preset was saved on volume 0123..., this is 4567...").
std::string checkSessionVolume(const Preset& preset, const Volume& volume);
std::string hashToHex(std::uint64_t hash);

// The workbench's settings remembered between runs ($XDG_CONFIG_HOME/focal/settings.json).
// Reading never throws on a bad field: the field keeps its default and a warning names it.
struct UserSettings {
    int windowWidth = 1280;
    int windowHeight = 800;
    std::vector<std::string> recentFiles;    // most recent first
    std::map<std::string, bool> panelsOpen;  // collapsing header name -> open
    std::string windowPreset;                // last W/L preset name ("" = the volume's default)
    std::string lastSessionDir;              // folder of the last saved/loaded session
};
// Malformed JSON or a non-object top level: IoError (the caller warns and uses the defaults).
UserSettings parseUserSettings(const std::string& jsonText, const std::string& sourceName,
                               std::vector<std::string>& warnings);
std::string userSettingsToJson(const UserSettings& settings);

// Names accepted for "tf": "<name>" strings (built-in TF presets).
std::vector<std::string> builtinTransferFunctionNames();
std::optional<TransferFunction> builtinTransferFunction(const std::string& name);

}  // namespace focal::io
