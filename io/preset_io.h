// Presets: JSON <-> RenderSettings, TransferFunction, Camera, FocalShape and the image size, with a
// schema version, unknown-key warnings and an IoError per bad field naming its JSON path.
// METHOD §0, §3, §5-§6: lengths in mm, positions relative to the volume centre (presets/README.md).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "renderer/camera.h"
#include "renderer/focal_shape.h"
#include "renderer/render_settings.h"
#include "renderer/transfer_function.h"
#include "renderer/volume.h"

namespace focal::io {

inline constexpr int kPresetVersion = 1;

// Output image of a preset (the CLI's --size overrides it).
struct ImageSpec {
    int width = 512;
    int height = 512;
    vec3 background{0.0f};  // linear RGB the premultiplied image is composited over
};

// Everything a preset file describes. Positions are RELATIVE TO THE VOLUME CENTRE (the centre of
// the volume's index box in world mm, Volume::centreWorld()): camera.eyeMm / targetMm and the
// focal shape's pose.centreMm. resolveCamera() / resolveFocalShape() make them world positions.
struct Preset {
    std::string name;
    std::string description;
    RenderSettings settings;
    TransferFunction contextTf = tfPresetSoftTissue();
    TransferFunction focalTf = tfPresetContrastVessels();
    std::optional<FocalShape> focalShape;  // none: no focal region
    CameraPlacement cameraPlacement = CameraPlacement::Fit;
    Camera camera;  // relative to the volume centre (Explicit), or direction + intrinsics (Fit)
    ImageSpec image;
};

struct PresetLoad {
    Preset preset;
    std::vector<std::string> warnings;  // "<file>: unknown key context.boundry (ignored)", ...
};

// Parse a preset. `sourceName` names the file in messages. `overrides` are "json.path=value"
// (value parsed as JSON, else taken as a string), applied before parsing, e.g.
// "context.boundary.ks=1.5", "context.mode=dmip"; an override of an unknown key is an error.
// Throws IoError(sourceName, "<json.path>: expected ..., got ...") on the first bad field, a
// wrong or missing version, or malformed JSON.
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

// World-space camera / shape for a volume (aspect = width / height of the output image).
Camera resolveCamera(const Preset& preset, const Volume& volume, double aspect);
FocalShape resolveFocalShape(const FocalShape& relative, const Volume& volume);

// Names accepted for "tf": "<name>" strings (built-in TF presets).
std::vector<std::string> builtinTransferFunctionNames();
std::optional<TransferFunction> builtinTransferFunction(const std::string& name);

}  // namespace focal::io
