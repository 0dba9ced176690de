// Gradient operators: exact on ramps (every axis, oblique, anisotropic, flipped, oblique frame,
// border voxels included), the 27 impulse-response weights of each operator, Gaussian smoothing,
// hostile input. METHOD §2, §8. Tolerance |g - a| <= 1e-5 |a| + 1e-6 as METHOD states; impulse
// weights to 1e-7.
#include "renderer/features/gradient.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>

#include "renderer/features/smoothing.h"
#include "renderer/synthetic/analytic_volumes.h"

namespace focal {
namespace {

constexpr GradientOperator kOperators[] = {GradientOperator::ZuckerHummel,
                                           GradientOperator::Central, GradientOperator::Sobel};

dmat3 rotation(double ax, double ay, double az) {
    const auto rx = dmat3(1, 0, 0, 0, std::cos(ax), std::sin(ax), 0, -std::sin(ax), std::cos(ax));
    const auto ry = dmat3(std::cos(ay), 0, -std::sin(ay), 0, 1, 0, std::sin(ay), 0, std::cos(ay));
    const auto rz = dmat3(std::cos(az), std::sin(az), 0, -std::sin(az), std::cos(az), 0, 0, 0, 1);
    return rz * ry * rx;
}

struct Frame {
    const char* name;
    dvec3 spacing;
    dmat3 direction;
};

const Frame kFrames[] = {
    {"isotropic", dvec3(1.0), dmat3(1.0)},
    {"aniso 0.7x0.7x2.5", dvec3(0.7, 0.7, 2.5), dmat3(1.0)},
    {"flipped", dvec3(0.7, 0.7, 2.5), dmat3(dvec3(-1, 0, 0), dvec3(0, -1, 0), dvec3(0, 0, 1))},
    {"oblique", dvec3(0.7, 0.9, 2.5), rotation(0.3, -0.5, 0.8)},
};

const dvec3 kSlopes[] = {dvec3(2.5, 0, 0), dvec3(0, -1.5, 0), dvec3(0, 0, 3.0),
                         dvec3(0.3, -1.2, 0.7)};

TEST(Gradient, RampIsExactEverywhereForEveryOperatorAndFrame) {
    for (const Frame& fr : kFrames) {
        const VolumeGeometry g =
            synthetic::centredGeometry(ivec3(9, 7, 6), fr.spacing, fr.direction);
        for (const dvec3& a : kSlopes) {
            const VolumePtr v = synthetic::makeRamp(g, a, 10.0);
            for (const GradientOperator op : kOperators) {
                const std::vector<vec3> field = computeGradientField(*v, op);
                const double tol = 1e-5 * glm::length(a) + 1e-6;
                double worst = 0.0;
                for (const vec3& gv : field) {
                    worst = std::max(worst, glm::length(dvec3(gv) - a));
                }
                EXPECT_LE(worst, tol) << fr.name << " slope " << a.x << "," << a.y << "," << a.z
                                      << " op " << toString(op);
            }
        }
    }
}

TEST(Gradient, RampOnOneSliceIsExactInPlane) {
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(8, 6, 1), dvec3(0.7, 0.7, 2.5));
    const dvec3 a(1.25, -0.5, 0.0);
    const VolumePtr v = synthetic::makeRamp(g, a, 3.0);
    for (const GradientOperator op : kOperators) {
        for (const vec3& gv : computeGradientField(*v, op)) {
            EXPECT_LE(glm::length(dvec3(gv) - a), 1e-5 * glm::length(a) + 1e-6) << toString(op);
        }
    }
}

// Expected weight of neighbour o (each component in -1..1) for d/d(axis), written from METHOD §2.
double expectedWeight(GradientOperator op, ivec3 o, int axis) {
    const int along = o[axis];
    const int t1 = o[(axis + 1) % 3];
    const int t2 = o[(axis + 2) % 3];
    if (along == 0) {
        return 0.0;
    }
    switch (op) {
        case GradientOperator::ZuckerHummel: {
            const int nz = (t1 != 0) + (t2 != 0);
            const double w =
                nz == 0 ? 1.0 : (nz == 1 ? 1.0 / std::sqrt(2.0) : 1.0 / std::sqrt(3.0));
            return along * w / 12.2757;
        }
        case GradientOperator::Central:
            return (t1 == 0 && t2 == 0) ? along * 0.5 : 0.0;
        case GradientOperator::Sobel: {
            const auto b = [](int x) { return x == 0 ? 2.0 : 1.0; };
            return along * b(t1) * b(t2) / 32.0;
        }
    }
    return 0.0;
}

TEST(Gradient, DeltaRecoversThe27WeightsOfEachOperator) {
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(7, 7, 7));
    const ivec3 c(3, 3, 3);
    const VolumePtr v = synthetic::makeDelta(g, c, 1.0f);
    for (const GradientOperator op : kOperators) {
        const std::vector<vec3> field = computeGradientField(*v, op);
        for (int k = 0; k < 7; ++k) {
            for (int j = 0; j < 7; ++j) {
                for (int i = 0; i < 7; ++i) {
                    const ivec3 o = ivec3(i, j, k) - c;
                    const bool near =
                        std::abs(o.x) <= 1 && std::abs(o.y) <= 1 && std::abs(o.z) <= 1;
                    const vec3 got = field[v->linearIndex(i, j, k)];
                    for (int axis = 0; axis < 3; ++axis) {
                        // response at c + o of the operator is its weight for neighbour -o
                        const double want = near ? expectedWeight(op, -o, axis) : 0.0;
                        // 12.2757 is METHOD's 4-digit constant: allow its rounding (4e-6 relative)
                        EXPECT_NEAR(got[axis], want, 1e-7 + 5e-6 * std::fabs(want))
                            << toString(op) << " o " << o.x << "," << o.y << "," << o.z << " axis "
                            << axis;
                    }
                }
            }
        }
    }
}

TEST(Gradient, WeightClassesAreNormalised) {
    for (const GradientOperator op : kOperators) {
        const auto c = gradientWeightClasses(op);
        EXPECT_NEAR(c[0] + 4.0f * c[1] + 4.0f * c[2], 1.0f, 1e-6f) << toString(op);
    }
    const auto zh = gradientWeightClasses(GradientOperator::ZuckerHummel);
    EXPECT_NEAR(zh[0] / 2.0, 1.0 / 12.2757, 1e-6);
}

TEST(Gradient, OperatorsParseAndPrint) {
    for (const GradientOperator op : kOperators) {
        EXPECT_EQ(gradientOperatorFromString(toString(op)), op);
    }
    EXPECT_FALSE(gradientOperatorFromString("laplace").has_value());
}

TEST(Smoothing, KernelIsNormalisedAndOffAtZero) {
    EXPECT_EQ(gaussianKernel(0.0).size(), 1u);
    const std::vector<float> k = gaussianKernel(1.5);
    EXPECT_EQ(k.size(), 2u * 5u + 1u);
    EXPECT_NEAR(std::accumulate(k.begin(), k.end(), 0.0), 1.0, 1e-6);
    EXPECT_FLOAT_EQ(k.front(), k.back());
}

TEST(Smoothing, KeepsConstantsAndInteriorRampSlope) {
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(24, 20, 12), dvec3(0.7, 0.7, 2.5));
    const VolumePtr c = synthetic::makeConstant(g, 42.0f);
    for (const float x : gaussianSmooth(*c, {}, 1.0)) {
        EXPECT_NEAR(x, 42.0f, 1e-4f);
    }
    // a ramp along x stays a ramp (the symmetric kernel) away from the clamped borders
    const dvec3 a(2.0, 0.0, 0.0);
    const VolumePtr r = synthetic::makeRamp(g, a, 0.0);
    const std::vector<vec3> field = computeGradientField(*r, GradientOperator::ZuckerHummel, 1.0);
    const int rx = static_cast<int>(std::ceil(3.0 * 1.0 / 0.7)) + 1;
    for (int k = 0; k < 12; ++k) {
        for (int j = 0; j < 20; ++j) {
            for (int i = rx; i < 24 - rx; ++i) {
                EXPECT_NEAR(field[r->linearIndex(i, j, k)].x, 2.0f, 1e-4f);
            }
        }
    }
}

TEST(Gradient, HostileInputsGiveFiniteGradients) {
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(6, 5, 4), dvec3(0.7, 0.7, 2.5));
    std::vector<float> vox(6 * 5 * 4);
    for (std::size_t n = 0; n < vox.size(); ++n) {
        vox[n] = (n % 2 == 0) ? 32768.0f : -32768.0f;
    }
    vox[3] = std::numeric_limits<float>::quiet_NaN();
    vox[7] = std::numeric_limits<float>::infinity();
    vox[11] = -std::numeric_limits<float>::infinity();
    const VolumePtr v = Volume::fromFloat(g, vox);
    for (const GradientOperator op : kOperators) {
        for (const double sigma : {0.0, 1.0}) {
            for (const vec3& gv : computeGradientField(*v, op, sigma)) {
                EXPECT_TRUE(std::isfinite(gv.x) && std::isfinite(gv.y) && std::isfinite(gv.z));
            }
        }
    }
    const VolumePtr c = synthetic::makeConstant(g, -1000.0f);
    for (const vec3& gv : computeGradientField(*c, GradientOperator::ZuckerHummel, 2.0)) {
        EXPECT_EQ(gv, vec3(0.0f));
    }
    const VolumePtr single =
        synthetic::makeConstant(synthetic::centredGeometry(ivec3(1, 1, 1)), 5.0f);
    EXPECT_EQ(computeGradientField(*single, GradientOperator::Sobel)[0], vec3(0.0f));
}

}  // namespace
}  // namespace focal
