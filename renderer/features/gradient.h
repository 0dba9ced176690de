// Gradient operators (Zucker-Hummel, central differences, Sobel) row by row, in the world frame.
// METHOD §2: normalised 3x3x3 weights, one-sided differences at borders, g_world = A^-T · g_idx.
// Choices: differences first, then weights (float, no per-voxel operator branch); transverse
// neighbours clamp to the edge; an axis of one voxel has derivative 0 along it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/core/volume.h"
#include "renderer/features/feature_volumes.h"

namespace focal {

// A read-only scalar grid, x fastest; exactly one of f32 / i16 is set.
struct ScalarFieldView {
    const float* f32 = nullptr;
    const std::int16_t* i16 = nullptr;
    ivec3 dims{0};
};

// The field feature extraction reads: `field` when non-empty (smoothed or sanitised copy), else the
// volume's own voxels.
ScalarFieldView fieldView(const Volume& volume, const std::vector<float>& field);

// Transverse weight classes of an operator for d/di: c[0] for (j, k) = (0, 0), c[1] for one of them
// non-zero, c[2] for both; already divided so that c0 + 4 c1 + 4 c2 = 1 (the difference is then
// divided by its index distance, 2 inside, 1 at a border).
std::array<float, 3> gradientWeightClasses(GradientOperator op);

// Computes the world gradient (value/mm) of one row (j, k) of a field. Thread-safe (const);
// distinct rows may be computed concurrently. gx, gy, gz each hold dims.x floats.
class GradientRowKernel {
public:
    // indexFromWorldLinear = A^-1; g_world = (A^-1)^T · g_idx.
    GradientRowKernel(ScalarFieldView field, GradientOperator op,
                      const dmat3& indexFromWorldLinear);
    void computeRow(int j, int k, float* gx, float* gy, float* gz) const;
    ivec3 dims() const { return m_field.dims; }

private:
    template <typename T>
    void computeRowT(const T* data, int j, int k, float* gx, float* gy, float* gz) const;

    ScalarFieldView m_field;
    std::array<float, 3> m_c{};
    mat3 m_worldFromIndexGrad{1.0f};  // (A^-1)^T in float
};

// The whole world gradient of a volume (12 bytes per voxel): for tests and small volumes.
// sigmaMm > 0 smooths first (renderer/features/smoothing.h). Non-finite voxels are handled as in
// features.
std::vector<vec3> computeGradientField(const Volume& volume, GradientOperator op,
                                       double sigmaMm = 0.0);

}  // namespace focal
