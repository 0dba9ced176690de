// Analytic test volumes (see the header). Each voxel is evaluated at its world-space centre,
// worldFromIndex(i, j, k), so anisotropic spacing and any direction matrix are honoured.
// METHOD §8 relies on these fields having closed-form gradients, masks and integrals.
#include "renderer/synthetic/analytic_volumes.h"

#include <vector>

namespace focal::synthetic {
namespace {

template <typename F>
VolumePtr evaluate(const VolumeGeometry& g, F&& f) {
    const auto count = static_cast<std::size_t>(g.dims.x) * static_cast<std::size_t>(g.dims.y) *
                       static_cast<std::size_t>(g.dims.z);
    std::vector<float> voxels(count);
    const dmat3 A =
        g.direction * dmat3(g.spacingMm.x, 0, 0, 0, g.spacingMm.y, 0, 0, 0, g.spacingMm.z);
    std::size_t n = 0;
    for (int k = 0; k < g.dims.z; ++k) {
        for (int j = 0; j < g.dims.y; ++j) {
            for (int i = 0; i < g.dims.x; ++i) {
                const dvec3 index(i, j, k);
                voxels[n++] = static_cast<float>(f(index, g.originMm + A * index));
            }
        }
    }
    return Volume::fromFloat(g, std::move(voxels),
                             VolumeInfo{"", "analytic", "value", {}, 0, 0, 0, {}});
}

}  // namespace

VolumeGeometry centredGeometry(ivec3 dims, dvec3 spacingMm, dmat3 direction) {
    VolumeGeometry g;
    g.dims = dims;
    g.spacingMm = spacingMm;
    g.direction = direction;
    const dmat3 A = direction * dmat3(spacingMm.x, 0, 0, 0, spacingMm.y, 0, 0, 0, spacingMm.z);
    g.originMm = -(A * ((dvec3(dims) - 1.0) * 0.5));
    return g;
}

VolumePtr makeConstant(const VolumeGeometry& g, float value) {
    return evaluate(g, [&](const dvec3&, const dvec3&) { return value; });
}

VolumePtr makeRamp(const VolumeGeometry& g, dvec3 slopePerMm, double offset) {
    return evaluate(g, [&](const dvec3&, const dvec3& w) {
        return offset + glm::dot(slopePerMm, w - g.originMm);
    });
}

VolumePtr makeDelta(const VolumeGeometry& g, ivec3 at, float peak) {
    return evaluate(g, [&](const dvec3& i, const dvec3&) {
        return ivec3(i) == at ? static_cast<double>(peak) : 0.0;
    });
}

VolumePtr makeSphere(const VolumeGeometry& g, dvec3 centreWorldMm, double radiusMm, float inside,
                     float outside, double blurMm) {
    return evaluate(g, [&](const dvec3&, const dvec3& w) {
        const double d = glm::length(w - centreWorldMm) - radiusMm;
        const double t =
            blurMm > 0.0 ? 0.5 * (1.0 - std::tanh(d / blurMm)) : (d <= 0.0 ? 1.0 : 0.0);
        return static_cast<double>(outside) + t * (static_cast<double>(inside) - outside);
    });
}

VolumePtr makeSphereDistance(const VolumeGeometry& g, dvec3 centreWorldMm, double radiusMm) {
    return evaluate(
        g, [&](const dvec3&, const dvec3& w) { return glm::length(w - centreWorldMm) - radiusMm; });
}

VolumePtr makeTrilinearProduct(const VolumeGeometry& g, double scale, double c) {
    return evaluate(g, [&](const dvec3& i, const dvec3&) { return i.x * i.y * i.z * scale + c; });
}

}  // namespace focal::synthetic
