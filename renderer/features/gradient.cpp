// Gradient operators (Zucker-Hummel, central differences, Sobel) row by row, in the world frame.
// METHOD §2: normalised 3x3x3 weights, one-sided differences at borders, g_world = A^-T · g_idx.
// Choices: differences first, then weights, in float; one code path for all operators (weights
// only).
#include "renderer/features/gradient.h"

#include <algorithm>
#include <cmath>

#include "renderer/core/check.h"
#include "renderer/features/smoothing.h"

namespace focal {

std::array<float, 3> gradientWeightClasses(GradientOperator op) {
    switch (op) {
        case GradientOperator::ZuckerHummel: {
            // METHOD §2: w = 1, 1/sqrt2, 1/sqrt3; sum over the 3x3 transverse = 1 + 4/sqrt2 +
            // 4/sqrt3
            const double s = 1.0 + 4.0 / std::sqrt(2.0) + 4.0 / std::sqrt(3.0);
            return {static_cast<float>(1.0 / s), static_cast<float>(1.0 / std::sqrt(2.0) / s),
                    static_cast<float>(1.0 / std::sqrt(3.0) / s)};
        }
        case GradientOperator::Central:
            return {1.0f, 0.0f, 0.0f};
        case GradientOperator::Sobel:
            // [1,2,1] x [1,2,1] / 16 transverse, [-1,0,1] / 2 along: / 32 in all
            return {4.0f / 16.0f, 2.0f / 16.0f, 1.0f / 16.0f};
    }
    return {1.0f, 0.0f, 0.0f};
}

GradientRowKernel::GradientRowKernel(ScalarFieldView field, GradientOperator op,
                                     const dmat3& indexFromWorldLinear)
    : m_field(field),
      m_c(gradientWeightClasses(op)),
      m_worldFromIndexGrad(mat3(glm::transpose(indexFromWorldLinear))) {
    FOCAL_CHECK((field.f32 != nullptr) != (field.i16 != nullptr), "exactly one voxel array");
    FOCAL_CHECK(field.dims.x > 0 && field.dims.y > 0 && field.dims.z > 0, "non-empty field");
}

void GradientRowKernel::computeRow(int j, int k, float* gx, float* gy, float* gz) const {
    if (m_field.f32 != nullptr) {
        computeRowT(m_field.f32, j, k, gx, gy, gz);
    } else {
        computeRowT(m_field.i16, j, k, gx, gy, gz);
    }
}

template <typename T>
void GradientRowKernel::computeRowT(const T* data, int j, int k, float* gx, float* gy,
                                    float* gz) const {
    const int nx = m_field.dims.x;
    const int ny = m_field.dims.y;
    const int nz = m_field.dims.z;
    const auto rowPtr = [&](int jj, int kk) {
        return data + static_cast<std::size_t>(nx) *
                          (static_cast<std::size_t>(jj) +
                           static_cast<std::size_t>(ny) * static_cast<std::size_t>(kk));
    };
    const int jm = std::max(j - 1, 0);
    const int jp = std::min(j + 1, ny - 1);
    const int km = std::max(k - 1, 0);
    const int kp = std::min(k + 1, nz - 1);
    const float invDenY = jp > jm ? 1.0f / static_cast<float>(jp - jm) : 0.0f;
    const float invDenZ = kp > km ? 1.0f / static_cast<float>(kp - km) : 0.0f;
    const int js[3] = {jm, j, jp};
    const int ks[3] = {km, k, kp};
    const T* rx[3][3];
    for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
            rx[a][b] = rowPtr(js[a], ks[b]);
        }
    }
    const T* ryp[3];
    const T* rym[3];
    const T* rzp[3];
    const T* rzm[3];
    for (int a = 0; a < 3; ++a) {
        ryp[a] = rowPtr(jp, ks[a]);
        rym[a] = rowPtr(jm, ks[a]);
        rzp[a] = rowPtr(js[a], kp);
        rzm[a] = rowPtr(js[a], km);
    }
    const float c0 = m_c[0];
    const float c1 = m_c[1];
    const float c2 = m_c[2];

    const auto voxel = [&](int i, int im, int ip, float invDenX) {
        const auto f = [](const T* r, int idx) { return static_cast<float>(r[idx]); };
        // d/dx: differences along x on the 9 transverse rows
        const float dx11 = f(rx[1][1], ip) - f(rx[1][1], im);
        const float dxEdge =
            (f(rx[0][1], ip) - f(rx[0][1], im)) + (f(rx[2][1], ip) - f(rx[2][1], im)) +
            (f(rx[1][0], ip) - f(rx[1][0], im)) + (f(rx[1][2], ip) - f(rx[1][2], im));
        const float dxCorner =
            (f(rx[0][0], ip) - f(rx[0][0], im)) + (f(rx[0][2], ip) - f(rx[0][2], im)) +
            (f(rx[2][0], ip) - f(rx[2][0], im)) + (f(rx[2][2], ip) - f(rx[2][2], im));
        // d/dy: differences between rows j+ and j- at columns im, i, ip and slices k-, k, k+
        const float dy11 = f(ryp[1], i) - f(rym[1], i);
        const float dyEdge = (f(ryp[1], im) - f(rym[1], im)) + (f(ryp[1], ip) - f(rym[1], ip)) +
                             (f(ryp[0], i) - f(rym[0], i)) + (f(ryp[2], i) - f(rym[2], i));
        const float dyCorner = (f(ryp[0], im) - f(rym[0], im)) + (f(ryp[0], ip) - f(rym[0], ip)) +
                               (f(ryp[2], im) - f(rym[2], im)) + (f(ryp[2], ip) - f(rym[2], ip));
        const float dz11 = f(rzp[1], i) - f(rzm[1], i);
        const float dzEdge = (f(rzp[1], im) - f(rzm[1], im)) + (f(rzp[1], ip) - f(rzm[1], ip)) +
                             (f(rzp[0], i) - f(rzm[0], i)) + (f(rzp[2], i) - f(rzm[2], i));
        const float dzCorner = (f(rzp[0], im) - f(rzm[0], im)) + (f(rzp[0], ip) - f(rzm[0], ip)) +
                               (f(rzp[2], im) - f(rzm[2], im)) + (f(rzp[2], ip) - f(rzm[2], ip));
        gx[i] = (c0 * dx11 + c1 * dxEdge + c2 * dxCorner) * invDenX;
        gy[i] = (c0 * dy11 + c1 * dyEdge + c2 * dyCorner) * invDenY;
        gz[i] = (c0 * dz11 + c1 * dzEdge + c2 * dzCorner) * invDenZ;
    };

    if (nx == 1) {
        voxel(0, 0, 0, 0.0f);
    } else {
        voxel(0, 0, 1, 1.0f);
        for (int i = 1; i < nx - 1; ++i) {
            voxel(i, i - 1, i + 1, 0.5f);
        }
        voxel(nx - 1, nx - 2, nx - 1, 1.0f);
    }

    // g_world = (A^-1)^T g_idx; glm is column-major: M[c][r]
    const mat3& m = m_worldFromIndexGrad;
    const float m00 = m[0][0], m01 = m[1][0], m02 = m[2][0];
    const float m10 = m[0][1], m11 = m[1][1], m12 = m[2][1];
    const float m20 = m[0][2], m21 = m[1][2], m22 = m[2][2];
    for (int i = 0; i < nx; ++i) {
        const float a = gx[i];
        const float b = gy[i];
        const float c = gz[i];
        gx[i] = m00 * a + m01 * b + m02 * c;
        gy[i] = m10 * a + m11 * b + m12 * c;
        gz[i] = m20 * a + m21 * b + m22 * c;
    }
}

ScalarFieldView fieldView(const Volume& volume, const std::vector<float>& field) {
    ScalarFieldView v;
    v.dims = volume.dims();
    if (!field.empty()) {
        FOCAL_CHECK(field.size() == volume.voxelCount(), "field size matches the volume");
        v.f32 = field.data();
    } else if (volume.voxelType() == VoxelType::Int16) {
        v.i16 = volume.int16Voxels().data();
    } else {
        v.f32 = volume.floatVoxels().data();
    }
    return v;
}

std::vector<vec3> computeGradientField(const Volume& volume, GradientOperator op, double sigmaMm) {
    std::vector<float> field = sanitisedFeatureInput(volume);
    if (sigmaMm > 0.0) {
        field = gaussianSmooth(volume, field, sigmaMm);
    }
    const ScalarFieldView view = fieldView(volume, field);
    const GradientRowKernel kernel(view, op, volume.indexFromWorldLinear());
    const ivec3 n = volume.dims();
    std::vector<vec3> out(volume.voxelCount());
    std::vector<float> gx(static_cast<std::size_t>(n.x));
    std::vector<float> gy(gx.size());
    std::vector<float> gz(gx.size());
    for (int k = 0; k < n.z; ++k) {
        for (int j = 0; j < n.y; ++j) {
            kernel.computeRow(j, k, gx.data(), gy.data(), gz.data());
            const std::size_t base = volume.linearIndex(0, j, k);
            for (int i = 0; i < n.x; ++i) {
                const auto u = static_cast<std::size_t>(i);
                out[base + u] = vec3(gx[u], gy[u], gz[u]);
            }
        }
    }
    return out;
}

}  // namespace focal
