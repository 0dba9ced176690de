// Non-maximum-suppression boundary mask, exact percentile of |g| and Canny-like hysteresis.
// METHOD §2: u = d/||d||_inf with d = A^-1·n, M = 1 iff G >= tau, G >= |g|(v+u) - dG, G > |g|(v-u)
// + dG. Choices: delta = 1e-4; flat voxels (G < eps) are never boundary; percentile by exact radix
// select on the float bits (nearest rank, thread-count independent); hysteresis is 26-connected.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/progress.h"

namespace focal {

inline constexpr float kNmsDelta = 1e-4f;

// Trilinear (nested lerp) of a float grid at index-space p, clamped to [0, n-1] per axis.
float trilinearAt(const float* data, ivec3 dims, const vec3& p);

struct NmsParams {
    mat3 indexFromWorld{1.0f};  // A^-1 (linear part)
    float tau = 0.0f;           // absolute, value/mm
    float epsilon = 0.0f;       // flat threshold, value/mm
    float delta = kNmsDelta;
};

// Mask row (j, k): out[i] = 1 for local maxima along u. gx/gy/gz are the row's world gradient,
// magnitude the whole |g| grid. Returns the number of voxels set.
std::size_t nonMaximumSuppressionRow(const float* magnitude, ivec3 dims, int j, int k,
                                     const float* gx, const float* gy, const float* gz,
                                     const NmsParams& params, std::uint8_t* out);

// The value of nearest rank ceil(p/100 · N) (1-based) among values v >= minValue (NaN ignored);
// p clamped to [0, 100]; 0 when no value qualifies. Exact: equals nth_element on the filtered copy.
// Asks `progress` (stage "percentile", fraction 0..1 over both passes) before every 1/1024 of each
// of its two passes, and throws Cancelled when told to stop.
float exactPercentile(const float* values, std::size_t count, float minValue, double percentile,
                      const ProgressCallback& progress = {});

// Keeps the mask voxels that are 26-connected (through mask voxels) to a voxel with |g| >= tauHigh;
// clears the rest. Returns the number kept. Serial flood fill: the result is a set, order-free.
// Asks `progress` (stage "hysteresis", fractions f0..f1) after every 1/1024 of a voxel count of
// work (seeds scanned, voxels filled, voxels relabelled) and throws Cancelled when told to stop;
// the mask is then partly relabelled, and the caller drops it.
std::size_t applyHysteresis(std::uint8_t* mask, const float* magnitude, ivec3 dims, float tauHigh,
                            const ProgressCallback& progress = {}, double f0 = 0.0,
                            double f1 = 1.0);

}  // namespace focal
