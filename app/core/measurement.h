// Rulers of the Measurements panel (docs/GUI.md, "Measurements"): two world points placed on a
// slice view or on the 3D view's first hit, their length in mm, and the two-click placement.
// METHOD §0: points are world positions (LPS mm) from worldFromIndex, so spacing, origin and
// direction matrix are all in the length; slice points are not snapped to voxel centres.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/preset_io.h"
#include "renderer/core/camera.h"
#include "renderer/core/volume.h"
#include "renderer/features/feature_volumes.h"

namespace focal::app {

struct RenderScene;  // app/core/render_service.h

using Measurement = io::SessionMeasurement;

// |b - a| in mm.
double lengthMm(const Measurement& m);

// "ruler N" with the smallest N >= 1 no measurement in `list` is named.
std::string nextMeasurementName(const std::vector<Measurement>& list);

// Placing a ruler: the first click keeps its point, the second adds the ruler to `list` (named by
// nextMeasurementName) and starts over. Returns the index of the ruler added, if any.
struct RulerPlacement {
    bool active = false;  // clicks on the views place ruler points instead of the cursor
    std::optional<dvec3> firstMm;
};
std::optional<std::size_t> placeRulerPoint(RulerPlacement& placing, std::vector<Measurement>& list,
                                           const dvec3& worldMm);

// The world point of voxel (i, j, k)'s centre (Volume::worldFromIndex; for tests and probes).
dvec3 voxelCentreMm(const Volume& volume, const ivec3& index);

// The 3D view's first hit at screen position (xPx, yPx) of a widthPx x heightPx view of `camera`
// (pixel (i, j) spans [i, i+1) x [j, j+1)): where the renderer's own ray for the scene
// (CpuRenderer::traceRay, no jitter) first reaches accumulated alpha 1/2, or meets the iso
// surface; nullopt when the ray reaches neither. `features`: what requiredFeatures(settings) asks
// for (null: modes that need them see nothing). `labels` may be null.
std::optional<dvec3> firstHitMm(const Volume& volume, const Volume* labels,
                                const RenderScene& scene, const FeatureVolumes* features,
                                const Camera& camera, double xPx, double yPx, int widthPx,
                                int heightPx);

// "(i, j, k)  V unit" of the voxel nearest `worldMm`, or "" outside the volume: the probe text of
// the slice views and of the 3D view's first hit.
std::string probeText(const Volume& volume, const dvec3& worldMm);

// "12.3 mm" (one decimal below 100 mm, none above).
std::string lengthLabel(double lengthMm);

}  // namespace focal::app
