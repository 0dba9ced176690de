// Boundary mask: a ramp is empty; spheres (sharp/blurred, iso/aniso) lie on the radius without
// holes and no mask voxel has a mask voxel at v +- u; tau, exact percentile and hysteresis; phantom
// vs labels. METHOD §2, §8. "Within one voxel" = within the 3x3x3 (index) neighbourhood.
#include "renderer/features/boundary_mask.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "renderer/features/feature_volumes.h"
#include "renderer/features/gradient.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/mask_quality.h"

namespace focal {
namespace {

using test::coveredFraction;
using test::labelBoundary;

FeatureVolumesPtr maskOf(const VolumePtr& v, FeatureSettings s = {}) {
    return FeatureVolumes::build(v, s, FeatureRequest{false, true});
}

TEST(BoundaryMask, RampGivesAnEmptyMask) {
    const dmat3 flip(dvec3(-1, 0, 0), dvec3(0, -1, 0), dvec3(0, 0, 1));
    for (const dvec3 spacing : {dvec3(1.0), dvec3(0.7, 0.7, 2.5)}) {
        for (const dmat3& dir : {dmat3(1.0), flip}) {
            const VolumeGeometry g = synthetic::centredGeometry(ivec3(16, 12, 8), spacing, dir);
            for (const dvec3 a : {dvec3(1, 0, 0), dvec3(0.2, -0.9, 0.4), dvec3(0, 0, -3)}) {
                const VolumePtr v = synthetic::makeRamp(g, a, -500.0);
                for (const GradientOperator op :
                     {GradientOperator::ZuckerHummel, GradientOperator::Central,
                      GradientOperator::Sobel}) {
                    FeatureSettings s;
                    s.gradientOperator = op;
                    EXPECT_EQ(maskOf(v, s)->boundaryVoxels(), 0u) << toString(op);
                }
            }
        }
    }
}

struct SphereCase {
    dvec3 spacing;
    double blurMm;
};

// Index-space distance helpers for diagonal frames: world distance of the box [p - 1, p + 1] to c.
double minMaxDistanceMm(const dvec3& pIdx, const dvec3& cIdx, const dvec3& s, bool wantMax) {
    double acc = 0.0;
    for (int a = 0; a < 3; ++a) {
        const double lo = pIdx[a] - 1.0 - cIdx[a];
        const double hi = pIdx[a] + 1.0 - cIdx[a];
        double d;
        if (wantMax) {
            d = std::max(std::fabs(lo), std::fabs(hi));
        } else {
            d = (lo <= 0.0 && hi >= 0.0) ? 0.0 : std::min(std::fabs(lo), std::fabs(hi));
        }
        acc += (d * s[a]) * (d * s[a]);
    }
    return std::sqrt(acc);
}

TEST(BoundaryMask, SphereMaskLiesOnTheRadiusWithoutHolesOrDoubleVoxels) {
    // "sharp" anisotropic = 0.35 mm partial-volume edge: the pure step on 2.5 mm slices leaves
    // holes under the METHOD NMS itself (measured, docs/FEATURES.md).
    const SphereCase cases[] = {{dvec3(1.0), 0.0},
                                {dvec3(1.0), 1.5},
                                {dvec3(0.7, 0.7, 2.5), 0.35},
                                {dvec3(0.7, 0.7, 2.5), 1.5}};
    for (const SphereCase& sc : cases) {
        const dvec3 extent(32.0, 32.0, 36.0);
        const ivec3 dims = ivec3(glm::round(extent / sc.spacing)) + 1;
        const VolumeGeometry g = synthetic::centredGeometry(dims, sc.spacing);
        const double r = 11.3;
        const dvec3 centre(0.4, -0.3, 0.6);
        const VolumePtr v = synthetic::makeSphere(g, centre, r, 200.0f, -100.0f, sc.blurMm);
        const FeatureVolumesPtr f = maskOf(v);
        const std::vector<vec3> grad = computeGradientField(*v, GradientOperator::ZuckerHummel);
        const dvec3 cIdx = v->indexFromWorld(centre);
        const mat3 ainv(v->indexFromWorldLinear());
        ASSERT_GT(f->boundaryVoxels(), 100u);
        int offRadius = 0;
        int doubled = 0;
        int onGrid = 0;
        for (int k = 0; k < dims.z; ++k) {
            for (int j = 0; j < dims.y; ++j) {
                for (int i = 0; i < dims.x; ++i) {
                    if (!f->maskAtVoxel(i, j, k))
                        continue;
                    const dvec3 p(i, j, k);
                    // the surface must pass within one voxel: the box [p-1, p+1] straddles r
                    if (!(minMaxDistanceMm(p, cIdx, sc.spacing, false) <= r &&
                          minMaxDistanceMm(p, cIdx, sc.spacing, true) >= r)) {
                        ++offRadius;
                    }
                    const vec3 gw = grad[v->linearIndex(i, j, k)];
                    const vec3 d = ainv * (gw / glm::length(gw));
                    const vec3 u = d / std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
                    // where v +- u is a voxel, METHOD's >= / > rule forbids a second mask voxel
                    // there; for oblique u the trilinear |g|(v +- u) lies below both voxels of a
                    // two-voxel plateau and both may be kept (a property of the definition)
                    if (!glm::all(glm::lessThan(glm::abs(u - glm::round(u)), vec3(1e-4f)))) {
                        continue;
                    }
                    ++onGrid;
                    for (const float sgn : {1.0f, -1.0f}) {
                        const ivec3 w = ivec3(glm::round(vec3(p) + sgn * u));
                        if (glm::all(glm::greaterThanEqual(w, ivec3(0))) &&
                            glm::all(glm::lessThan(w, dims)) && f->maskAtVoxel(w.x, w.y, w.z)) {
                            ++doubled;
                        }
                    }
                }
            }
        }
        EXPECT_EQ(offRadius, 0) << "spacing z " << sc.spacing.z << " blur " << sc.blurMm;
        EXPECT_EQ(doubled, 0) << "spacing z " << sc.spacing.z << " blur " << sc.blurMm;
        if (sc.blurMm == 0.0) {
            EXPECT_GT(onGrid,
                      50);  // the sharp sphere has many axis-aligned normals: the check bites
        }
        // no hole: every point of the surface has a mask voxel within one voxel: in its 3x3x3 index
        // neighbourhood, or (anisotropic: the slice staircase) within the longest spacing in mm
        const double sMax = std::max({sc.spacing.x, sc.spacing.y, sc.spacing.z});
        int holes = 0;
        const int kDirs = 2000;
        for (int n = 0; n < kDirs; ++n) {
            const double zc = 1.0 - 2.0 * (n + 0.5) / kDirs;
            const double phi = n * 2.399963229728653;
            const double rho = std::sqrt(1.0 - zc * zc);
            const dvec3 q =
                v->indexFromWorld(centre + r * dvec3(rho * std::cos(phi), rho * std::sin(phi), zc));
            bool found = false;
            const ivec3 base = ivec3(glm::floor(q));
            for (int dk = -1; dk <= 2 && !found; ++dk) {
                for (int dj = -4; dj <= 5 && !found; ++dj) {
                    for (int di = -4; di <= 5 && !found; ++di) {
                        const ivec3 w = base + ivec3(di, dj, dk);
                        if (glm::any(glm::lessThan(w, ivec3(0))) ||
                            glm::any(glm::greaterThanEqual(w, dims)))
                            continue;
                        const dvec3 dq = dvec3(w) - q;
                        const bool near = glm::all(glm::lessThanEqual(glm::abs(dq), dvec3(1.0))) ||
                                          glm::length(dq * sc.spacing) <= sMax;
                        if (near && f->maskAtVoxel(w.x, w.y, w.z)) {
                            found = true;
                        }
                    }
                }
            }
            holes += found ? 0 : 1;
        }
        EXPECT_EQ(holes, 0) << "spacing z " << sc.spacing.z << " blur " << sc.blurMm;
    }
}

TEST(BoundaryMask, TauKeepsExactlyTheTauZeroMaximaAboveTau) {
    synthetic::PhantomOptions po;
    po.dims = ivec3(64, 64, 16);
    po.spacingMm = dvec3(2.8, 2.8, 9.4);
    po.noise = false;
    const VolumePtr v = synthetic::makeAbdominalPhantom(po).ct;
    const FeatureVolumesPtr paper = maskOf(v);
    FeatureSettings s;
    s.tau = 0.25 * paper->maxMagnitude();
    const FeatureVolumesPtr cut = maskOf(v, s);
    std::uint64_t expected = 0;
    for (std::size_t n = 0; n < v->voxelCount(); ++n) {
        const bool want = paper->maskData()[n] != 0 && paper->magnitudeData()[n] >= s.tau;
        expected += want ? 1 : 0;
        ASSERT_EQ(cut->maskData()[n] != 0, want) << n;
    }
    EXPECT_EQ(cut->boundaryVoxels(), expected);
    EXPECT_LT(expected, paper->boundaryVoxels());
    EXPECT_GT(expected, 0u);
    EXPECT_FLOAT_EQ(cut->tauAbsolute(), static_cast<float>(s.tau));
}

// The mask equals METHOD §2 written out literally (trilinear |g| at v +- u, >= / > with delta).
TEST(BoundaryMask, EqualsTheLiteralMethodDefinition) {
    synthetic::PhantomOptions po;
    po.dims = ivec3(48, 40, 12);
    po.spacingMm = dvec3(3.7, 4.5, 12.5);
    const VolumePtr v = synthetic::makeAbdominalPhantom(po).ct;
    FeatureSettings s;
    s.sigmaMm = 2.0;
    const auto f = maskOf(v, s);
    const std::vector<vec3> grad = computeGradientField(*v, GradientOperator::ZuckerHummel, 2.0);
    const mat3 ainv(v->indexFromWorldLinear());
    const ivec3 n = v->dims();
    std::uint64_t count = 0;
    for (int k = 0; k < n.z; ++k) {
        for (int j = 0; j < n.y; ++j) {
            for (int i = 0; i < n.x; ++i) {
                const std::size_t l = v->linearIndex(i, j, k);
                const float g = f->magnitudeData()[l];
                bool m = false;
                if (g >= f->epsilon() && g > 0.0f) {
                    const vec3 d = ainv * (grad[l] / g);
                    const vec3 u = d / std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
                    const vec3 p(static_cast<float>(i), static_cast<float>(j),
                                 static_cast<float>(k));
                    m = g >= trilinearAt(f->magnitudeData(), n, p + u) - kNmsDelta * g &&
                        g > trilinearAt(f->magnitudeData(), n, p - u) + kNmsDelta * g;
                }
                count += m ? 1 : 0;
                ASSERT_EQ(f->maskData()[l] != 0, m) << i << " " << j << " " << k;
            }
        }
    }
    EXPECT_EQ(f->boundaryVoxels(), count);
    EXPECT_GT(count, 100u);
}

TEST(BoundaryMask, ExactPercentileMatchesNthElement) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> dist(0.0f, 50.0f);
    std::vector<float> values(5003);
    for (float& x : values)
        x = dist(rng);
    for (std::size_t n = 0; n < 200; ++n)
        values[n] = 0.0f;  // flat voxels, excluded by minValue
    values[300] = std::numeric_limits<float>::quiet_NaN();
    const float minValue = 1e-3f;
    std::vector<float> copy;
    for (const float x : values) {
        if (x >= minValue)
            copy.push_back(x);
    }
    for (const double p : {0.0, 1.0, 37.5, 50.0, 90.0, 99.9, 100.0}) {
        std::vector<float> c = copy;
        std::size_t rank =
            static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(c.size())));
        rank = std::clamp<std::size_t>(rank, 1, c.size()) - 1;
        std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(rank), c.end());
        EXPECT_EQ(exactPercentile(values.data(), values.size(), minValue, p), c[rank]) << p;
    }
    EXPECT_EQ(exactPercentile(values.data(), 100, 1.0f, 50.0), 0.0f);  // nothing qualifies
}

TEST(BoundaryMask, HysteresisKeepsComponents26ConnectedToAStrongVoxel) {
    const ivec3 dims(6, 6, 6);
    std::vector<std::uint8_t> mask(216, 0);
    std::vector<float> mag(216, 1.0f);
    const auto at = [&](int i, int j, int k) {
        return static_cast<std::size_t>(i + 6 * (j + 6 * k));
    };
    // component A: a diagonal chain (26-connected only) with one strong voxel at its end
    mask[at(0, 0, 0)] = mask[at(1, 1, 1)] = mask[at(2, 2, 2)] = 1;
    mag[at(2, 2, 2)] = 10.0f;
    // component B: weak only
    mask[at(5, 0, 5)] = mask[at(5, 1, 5)] = 1;
    EXPECT_EQ(applyHysteresis(mask.data(), mag.data(), dims, 5.0f), 3u);
    EXPECT_EQ(mask[at(0, 0, 0)], 1);
    EXPECT_EQ(mask[at(1, 1, 1)], 1);
    EXPECT_EQ(mask[at(5, 0, 5)], 0);
    EXPECT_EQ(mask[at(5, 1, 5)], 0);
}

TEST(BoundaryMask, HysteresisMaskLiesBetweenTheLowAndHighMasks) {
    synthetic::PhantomOptions po;
    po.dims = ivec3(64, 64, 16);
    po.spacingMm = dvec3(2.8, 2.8, 9.4);
    const VolumePtr ct = synthetic::makeAbdominalPhantom(po).ct;
    FeatureSettings lo, hi, hy;
    lo.tauMode = hi.tauMode = hy.tauMode = TauMode::Percentile;
    lo.tau = 60.0;
    hi.tau = 90.0;
    hy.tau = 90.0;
    hy.tauLow = 60.0;
    hy.hysteresis = true;
    const auto mLo = maskOf(ct, lo);
    const auto mHi = maskOf(ct, hi);
    const auto mHy = maskOf(ct, hy);
    for (std::size_t n = 0; n < ct->voxelCount(); ++n) {
        ASSERT_LE(mHi->maskData()[n], mHy->maskData()[n]) << n;
        ASSERT_LE(mHy->maskData()[n], mLo->maskData()[n]) << n;
    }
    EXPECT_GT(mHy->boundaryVoxels(), mHi->boundaryVoxels());
    EXPECT_LT(mHy->boundaryVoxels(), mLo->boundaryVoxels());
}

TEST(BoundaryMask, HostileVolumesGiveFiniteFeaturesAndNoFlatBoundary) {
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(10, 9, 5), dvec3(0.7, 0.7, 2.5));
    std::vector<float> vox(g.dims.x * g.dims.y * g.dims.z);
    for (std::size_t n = 0; n < vox.size(); ++n)
        vox[n] = (n * 7919 % 13 < 6) ? 32768.0f : -32768.0f;
    vox[5] = std::numeric_limits<float>::quiet_NaN();
    vox[17] = std::numeric_limits<float>::infinity();
    vox[40] = -std::numeric_limits<float>::infinity();
    const VolumePtr hostile = Volume::fromFloat(g, vox);
    const VolumePtr flat = synthetic::makeConstant(g, 7.0f);
    const VolumePtr slice = synthetic::makeSphere(synthetic::centredGeometry(ivec3(20, 20, 1)),
                                                  dvec3(0.0), 5.0, 1.0f, 0.0f);
    for (const VolumePtr& v : {hostile, flat, slice}) {
        FeatureSettings s;
        s.sigmaMm = 1.0;
        for (const double sigma : {0.0, 1.0}) {
            s.sigmaMm = sigma;
            const auto f = FeatureVolumes::build(v, s, FeatureRequest{true, true});
            for (std::size_t n = 0; n < v->voxelCount(); ++n) {
                ASSERT_TRUE(std::isfinite(f->magnitudeData()[n]));
                const vec3 gv = f->gradientAtLinear(n);
                ASSERT_TRUE(std::isfinite(gv.x) && std::isfinite(gv.y) && std::isfinite(gv.z));
            }
            EXPECT_TRUE(std::isfinite(f->epsilon()));
        }
    }
    EXPECT_EQ(maskOf(flat)->boundaryVoxels(), 0u);
    EXPECT_EQ(maskOf(flat)->maxMagnitude(), 0.0f);
    EXPECT_GT(maskOf(slice)->boundaryVoxels(), 0u);  // a one-slice disc still has its rim
}

TEST(BoundaryMask, PhantomNoiseFreeMatchesItsLabels) {
    synthetic::PhantomOptions po;
    po.dims = ivec3(128, 128, 60);  // half the default in-plane resolution, its 2.5 mm slices
    po.spacingMm = dvec3(1.4, 1.4, 2.5);
    po.noise = false;
    const synthetic::Phantom ph = synthetic::makeAbdominalPhantom(po);
    const auto f = maskOf(ph.ct);
    const std::vector<std::uint8_t> lb = labelBoundary(*ph.labels);
    const double recall = coveredFraction(lb.data(), f->maskData(), po.dims);
    const double precision = coveredFraction(f->maskData(), lb.data(), po.dims);
    RecordProperty("recall", std::to_string(recall));
    RecordProperty("precision", std::to_string(precision));
    EXPECT_GE(recall, 0.95);
    EXPECT_GE(precision, 0.80);
}

// At the 90th percentile, tau on this phantom (63 HU/mm at the full 256x256x60) is above the
// liver/body, liver/vessel and liver/tumour edges and recall is only 0.50 (docs/FEATURES.md).
// The 80th percentile reaches recall 85 % and precision 60 %, so that is what is held.
TEST(BoundaryMask, PhantomWithNoiseSmoothedAndPercentile80MatchesItsLabels) {
    synthetic::PhantomOptions po;
    po.dims = ivec3(128, 128, 60);  // half the default in-plane resolution, its 2.5 mm slices
    po.spacingMm = dvec3(1.4, 1.4, 2.5);
    po.noise = true;
    const synthetic::Phantom ph = synthetic::makeAbdominalPhantom(po);
    FeatureSettings s;
    s.sigmaMm = 1.0;
    s.tauMode = TauMode::Percentile;
    s.tau = 80.0;
    const auto f = maskOf(ph.ct, s);
    const std::vector<std::uint8_t> lb = labelBoundary(*ph.labels);
    const double recall = coveredFraction(lb.data(), f->maskData(), po.dims);
    const double precision = coveredFraction(f->maskData(), lb.data(), po.dims);
    RecordProperty("recall", std::to_string(recall));
    RecordProperty("precision", std::to_string(precision));
    EXPECT_GE(recall, 0.85);
    EXPECT_GE(precision, 0.60);
}

}  // namespace
}  // namespace focal
