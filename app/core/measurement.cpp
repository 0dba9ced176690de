// Rulers (see the header): length and naming, the two-click placement. METHOD §0: the length is
// the Euclidean distance of two world points, so it holds for any spacing, origin and direction.
// METHOD: none beyond §0 (docs/GUI.md, "Measurements").
#include "app/core/measurement.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/core/render_service.h"
#include "renderer/cpu/cpu_renderer.h"

namespace focal::app {

double lengthMm(const Measurement& m) {
    return glm::distance(m.aMm, m.bMm);
}

std::string nextMeasurementName(const std::vector<Measurement>& list) {
    for (int n = 1;; ++n) {
        const std::string name = "ruler " + std::to_string(n);
        if (std::none_of(list.begin(), list.end(),
                         [&](const Measurement& m) { return m.name == name; })) {
            return name;
        }
    }
}

std::optional<std::size_t> placeRulerPoint(RulerPlacement& placing, std::vector<Measurement>& list,
                                           const dvec3& worldMm) {
    if (!placing.firstMm) {
        placing.firstMm = worldMm;
        return std::nullopt;
    }
    Measurement m;
    m.name = nextMeasurementName(list);
    m.aMm = *placing.firstMm;
    m.bMm = worldMm;
    list.push_back(std::move(m));
    placing.firstMm.reset();
    return list.size() - 1;
}

dvec3 voxelCentreMm(const Volume& volume, const ivec3& index) {
    return volume.worldFromIndex(dvec3(index));
}

std::optional<dvec3> firstHitMm(const Volume& volume, const Volume* labels,
                                const RenderScene& scene, const FeatureVolumes* features,
                                const Camera& camera, double xPx, double yPx, int widthPx,
                                int heightPx) {
    if (widthPx < 1 || heightPx < 1 || camera.validate()) {
        return std::nullopt;
    }
    RenderInputs in;
    in.volume = &volume;
    in.camera = &camera;
    in.features = features;
    in.contextTf = &scene.contextTf;
    in.focalTf = &scene.focalTf;
    in.labels = labels;
    in.focalShape = &scene.focal;
    RenderSettings settings = scene.settings;
    settings.validate();
    settings.sampling.jitter = false;
    const DRay ray = camera.generateRay(xPx - 0.5, yPx - 0.5, widthPx, heightPx);
    const CpuRenderer renderer;
    const CpuRenderer::RayResult hit = renderer.traceRay(in, settings, ray, 0.0, false);
    if (!std::isfinite(hit.firstHitT)) {
        return std::nullopt;
    }
    return ray.origin + hit.firstHitT * ray.direction;
}

std::string probeText(const Volume& volume, const dvec3& worldMm) {
    const dvec3 idx = volume.indexFromWorld(worldMm);
    const ivec3 v(int(std::lround(idx.x)), int(std::lround(idx.y)), int(std::lround(idx.z)));
    const ivec3 dims = volume.dims();
    if (!std::isfinite(idx.x + idx.y + idx.z) || v.x < 0 || v.y < 0 || v.z < 0 || v.x >= dims.x ||
        v.y >= dims.y || v.z >= dims.z) {
        return "";
    }
    char line[160];
    std::snprintf(line, sizeof line, "(%d, %d, %d)  %.0f %s", v.x, v.y, v.z,
                  double(volume.valueClamped(v.x, v.y, v.z)), volume.info().valueUnit.c_str());
    return line;
}

std::string lengthLabel(double lengthMm) {
    char text[32];
    std::snprintf(text, sizeof text, lengthMm < 100.0 ? "%.1f mm" : "%.0f mm", lengthMm);
    return text;
}

}  // namespace focal::app
