// Analytic test volumes with known answers: constant, linear ramp, delta, sphere, trilinear
// product. Standard library + GLM only. Used by the METHOD §8 tests, the stress search and the
// bench. Values are float volumes unless said otherwise, so that analytic answers are not rounded
// to int16.
#pragma once

#include "renderer/core/volume.h"

namespace focal::synthetic {

// Geometry helper: dims, spacing and direction; origin so that the index box is centred at 0 mm.
VolumeGeometry centredGeometry(ivec3 dims, dvec3 spacingMm = dvec3(1.0),
                               dmat3 direction = dmat3(1.0));

// f = value everywhere.
VolumePtr makeConstant(const VolumeGeometry& g, float value);

// f(x_world) = offset + dot(slopePerMm, x_world - g.originMm): exactly linear in world mm.
VolumePtr makeRamp(const VolumeGeometry& g, dvec3 slopePerMm, double offset = 0.0);

// f = 0 except `peak` at voxel `at` (the impulse response of a gradient operator).
VolumePtr makeDelta(const VolumeGeometry& g, ivec3 at, float peak = 1.0f);

// Sphere of radius radiusMm around centreWorldMm: `inside` within, `outside` beyond; with
// blurMm > 0 the profile is a smooth erf-free ramp 0.5 * (1 - tanh(d / blurMm)) of the signed
// distance d, otherwise a partial-volume-free step.
VolumePtr makeSphere(const VolumeGeometry& g, dvec3 centreWorldMm, double radiusMm, float inside,
                     float outside, double blurMm = 0.0);

// Signed distance to a sphere in mm (negative inside): a smooth field for iso-hit tests.
VolumePtr makeSphereDistance(const VolumeGeometry& g, dvec3 centreWorldMm, double radiusMm);

// f(i, j, k) = i * j * k * scale + c in index units: exactly trilinear within each cell.
VolumePtr makeTrilinearProduct(const VolumeGeometry& g, double scale, double c);

}  // namespace focal::synthetic
