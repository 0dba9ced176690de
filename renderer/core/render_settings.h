// RenderSettings: every knob of one frame as plain data (sampling, context, focal, skipping,
// light). METHOD §1, §3-§7. Lengths in mm; opacities per h_ref; validate() clamps NaN /
// out-of-range values to safe defaults and reports each change as a warning (it never throws).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/core/math.h"

namespace focal {

// Context modes (METHOD §5): the region outside the focal shape.
enum class ContextMode : std::uint8_t { Boundary, Dmip, Iso, Dvr, Off };
// How the context in front of the focal region is drawn (METHOD §6). Auto = the mode's default.
enum class FrontTreatment : std::uint8_t { Auto, Composite, Ghost, Cut };
// Focal modes (METHOD §6).
enum class FocalMode : std::uint8_t { Dvr, Mip, Iso };
// Debug views replace the picture by one stage's data (METHOD §7 "every frame reports").
enum class DebugView : std::uint8_t {
    None,
    Depth,  // first-hit depth of the composited ray (alpha >= 0.5), normalised to the box
    GradientMagnitude,  // |g| at the first sample with alpha > 0, normalised by the max |g|
    Mask,               // mask MIP along the ray (boundary mask of METHOD §2)
    BrickOccupancy,     // fraction of the ray's bricks that the active mode can see
    SamplesPerPixel,    // cells sampled / (cells sampled + skipped) on the lattice
};

std::string_view toString(ContextMode m);
std::string_view toString(FrontTreatment f);
std::string_view toString(FocalMode m);
std::string_view toString(DebugView v);
std::optional<ContextMode> contextModeFromString(std::string_view s);
std::optional<FrontTreatment> frontTreatmentFromString(std::string_view s);
std::optional<FocalMode> focalModeFromString(std::string_view s);
std::optional<DebugView> debugViewFromString(std::string_view s);
// Generic form used by preset_io: fromString<ContextMode>("dmip").
template <typename E>
std::optional<E> fromString(std::string_view s);
template <>
inline std::optional<ContextMode> fromString<ContextMode>(std::string_view s) {
    return contextModeFromString(s);
}
template <>
inline std::optional<FrontTreatment> fromString<FrontTreatment>(std::string_view s) {
    return frontTreatmentFromString(s);
}
template <>
inline std::optional<FocalMode> fromString<FocalMode>(std::string_view s) {
    return focalModeFromString(s);
}
template <>
inline std::optional<DebugView> fromString<DebugView>(std::string_view s) {
    return debugViewFromString(s);
}
// The valid names, comma-separated, for error messages ("boundary, dmip, iso, dvr, off").
template <typename E>
std::string validNames();

// The front treatment each context mode uses when FrontTreatment::Auto (METHOD §5).
FrontTreatment defaultFront(ContextMode m);
// Auto resolved to the mode's default; other values unchanged.
FrontTreatment resolveFront(ContextMode m, FrontTreatment f);

// Ray lattice and integration (METHOD §1, §4).
struct SamplingSettings {
    float stepMm = 0.5f;                        // h; reference mode uses s_min / 16 instead
    bool jitter = true;                         // j from the pixel hash, 0 when off
    float earlyTerminationEps = 1.0f / 255.0f;  // stop when T <= eps; 0 disables
    bool reference = false;  // double, h = s_min/16, TF from control points, no jitter/term/skip
    std::uint32_t seed = 0;  // frame seed of the jitter hash
    // h = defaultStepVoxels(context mode) * s_min instead of stepMm: the user-facing default
    // (presets and the workbench), chosen from the bench's Pareto fronts (docs/BENCHMARKS.md).
    bool stepAuto = false;
    bool operator==(const SamplingSettings&) const = default;
};

// Blinn-Phong headlight (METHOD §4). Light = eye direction; two-sided normals.
struct LightingSettings {
    float ambient = 0.3f;
    float diffuse = 0.7f;
    float specular = 0.3f;
    float shininess = 32.0f;
    bool operator==(const LightingSettings&) const = default;
};

// `boundary` (METHOD §5): Eq. 1 on mask voxels with the silhouette term of Eq. 2.
struct BoundarySettings {
    float kn = 0.3f;        // non-silhouette scale
    float ks = 1.0f;        // silhouette enhancement
    float n = 2.0f;         // sharpness exponent
    bool softMask = false;  // trilinear mask instead of nearest voxel
    bool operator==(const BoundarySettings&) const = default;
};

// `dmip` (METHOD §5): depth-cued MIP of the contour volume.
struct DmipSettings {
    float kd = 0.6f;                  // depth cue: value * (1 - kd * depth)
    float windowLoHu = -100.0f;       // L of the ramp window
    float windowHiHu = 300.0f;        // H of the ramp window
    float opacityScale = 1.0f;        // alpha = value * opacityScale
    vec3 colourLo{0.0f, 0.0f, 0.0f};  // ramp colour at value 0
    vec3 colourHi{1.0f, 1.0f, 1.0f};  // ramp colour at value 1
    bool operator==(const DmipSettings&) const = default;
};

// `iso` (METHOD §5), for the context and the focal region.
struct IsoSettings {
    float valueHu = 150.0f;
    vec3 colour{0.9f, 0.85f, 0.75f};
    float opacity = 1.0f;  // < 1 lets later crossings show through
    bool operator==(const IsoSettings&) const = default;
};

// `mip` focal mode: the maximum of f over the segment, through the focal TF.
struct MipSettings {
    float opacityScale = 1.0f;  // alpha of the MIP layer = alpha_tf(max) * opacityScale
    bool operator==(const MipSettings&) const = default;
};

struct ContextSettings {
    ContextMode mode = ContextMode::Boundary;
    FrontTreatment front = FrontTreatment::Auto;
    float ghostFactor = 0.3f;  // gamma of the ghost front treatment, [0, 1]
    bool shading = false;      // Blinn-Phong for `dvr` and `boundary`
    BoundarySettings boundary;
    DmipSettings dmip;
    IsoSettings iso;
    bool operator==(const ContextSettings&) const = default;
};

struct FocalSettings {
    bool enabled = true;  // false: no focal region even when a shape is given
    FocalMode mode = FocalMode::Dvr;
    bool shading = true;
    IsoSettings iso;
    MipSettings mip;
    float outlineWidthPx = 0.0f;  // thin outline of the focal border (0 = off)
    vec3 outlineColour{1.0f, 0.9f, 0.2f};
    bool operator==(const FocalSettings&) const = default;
};

// Empty-space skipping (METHOD §7).
struct SkipSettings {
    bool bricks = true;
    int brickSize = 8;
    bool operator==(const SkipSettings&) const = default;
};

struct RenderSettings {
    SamplingSettings sampling;
    ContextSettings context;
    FocalSettings focal;
    SkipSettings skip;
    LightingSettings lighting;
    DebugView debug = DebugView::None;

    // Clamps NaN / out-of-range fields to usable values; one warning per field changed.
    std::vector<std::string> validate();
    // Field by field (what the render service diffs to decide what to recast).
    bool operator==(const RenderSettings&) const = default;
};

// The default step in voxels of s_min for a context mode: the fastest point of the bench's step
// sweep at RMSE <= 1/255 against the reference mode (liver CT, 512^2, docs/BENCHMARKS.md):
// `boundary` 0.25 (its hard mask makes the midpoint rule first order); `dvr` 0.5; `dmip` and
// `iso` reach 1/255 at no swept step and take 0.5 too; `off` renders the focal region: 0.5.
double defaultStepVoxels(ContextMode m);
// The h (mm) a frame samples with: s_min / 16 in reference mode, defaultStepVoxels * s_min with
// stepAuto, else stepMm, never below 1e-4 s_min.
double resolvedStepMm(const RenderSettings& s, double sMinMm);

}  // namespace focal
