// The reference mode's double features (ReferenceFeatures) against a plain double computation, and
// what they change in a reference render: no int16 / float feature rounding, thread independence.
// METHOD §2 (features), §4 (reference), §8 (1 vs N threads).
#include "renderer/features/reference_features.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "renderer/synthetic/analytic_volumes.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

// A small float volume, anisotropic and oblique, smooth structure plus noise (seeded).
VolumePtr obliqueNoisyVolume() {
    VolumeGeometry g;
    g.dims = ivec3(13, 11, 7);
    g.spacingMm = dvec3(0.8, 1.1, 1.7);
    g.originMm = dvec3(-4.0, 2.0, 1.0);
    const double c = std::cos(0.4);
    const double s = std::sin(0.4);
    g.direction = dmat3(dvec3(c, s, 0.0), dvec3(-s, c, 0.0), dvec3(0.0, 0.0, 1.0));
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> noise(-20.0f, 20.0f);
    std::vector<float> v;
    for (int k = 0; k < g.dims.z; ++k) {
        for (int j = 0; j < g.dims.y; ++j) {
            for (int i = 0; i < g.dims.x; ++i) {
                const double r = std::hypot(i - 6.0, j - 5.0, 1.5 * (k - 3.0));
                v.push_back(static_cast<float>(300.0 / (1.0 + std::exp(2.0 * (r - 4.0)))) +
                            noise(rng));
            }
        }
    }
    return Volume::fromFloat(g, std::move(v));
}

// The features written out plainly: values as double, one separable Gaussian pass per axis
// (clamp-to-edge), the ZH derivative neighbour by neighbour, A^-T, |g|, eps, a sorted
// percentile and METHOD §2's NMS rule literally.
struct PlainFeatures {
    std::vector<dvec3> gradient;
    std::vector<double> magnitude;
    std::vector<std::uint8_t> mask;
    std::vector<double> margin;  // the smaller slack of the two NMS comparisons (near-tie check)
    double epsilon = 0.0;
    double tau = 0.0;
};

PlainFeatures plainFeatures(const Volume& vol, double sigmaMm, double percentile) {
    const ivec3 n = vol.dims();
    auto idx = [&](int i, int j, int k) { return vol.linearIndex(i, j, k); };
    std::vector<double> f(vol.voxelCount());
    for (std::size_t v = 0; v < f.size(); ++v) {
        f[v] = vol.valueAt(v);
    }
    for (int a = 0; a < 3; ++a) {
        const double sv = sigmaMm / vol.spacingMm()[a];
        const int r = static_cast<int>(std::ceil(3.0 * sv));
        std::vector<double> w;
        double sum = 0.0;
        for (int t = -r; t <= r; ++t) {
            w.push_back(std::exp(-0.5 * t * t / (sv * sv)));
            sum += w.back();
        }
        std::vector<double> out(f.size());
        for (int k = 0; k < n.z; ++k) {
            for (int j = 0; j < n.y; ++j) {
                for (int i = 0; i < n.x; ++i) {
                    double acc = 0.0;
                    for (int t = -r; t <= r; ++t) {
                        ivec3 q(i, j, k);
                        q[a] = std::clamp(q[a] + t, 0, n[a] - 1);
                        acc += w[static_cast<std::size_t>(t + r)] / sum * f[idx(q.x, q.y, q.z)];
                    }
                    out[idx(i, j, k)] = acc;
                }
            }
        }
        f = out;
    }
    PlainFeatures p;
    p.gradient.resize(f.size());
    p.magnitude.resize(f.size());
    const dmat3 worldFromIndexGrad = glm::transpose(vol.indexFromWorldLinear());
    const double zh = 2.0 * (1.0 + 4.0 / std::sqrt(2.0) + 4.0 / std::sqrt(3.0));
    for (int k = 0; k < n.z; ++k) {
        for (int j = 0; j < n.y; ++j) {
            for (int i = 0; i < n.x; ++i) {
                const ivec3 v(i, j, k);
                dvec3 gi(0.0);
                for (int a = 0; a < 3; ++a) {
                    const int lo = std::max(v[a] - 1, 0);
                    const int hi = std::min(v[a] + 1, n[a] - 1);
                    if (lo == hi) {
                        continue;
                    }
                    const int b = (a + 1) % 3;
                    const int c = (a + 2) % 3;
                    for (int db = -1; db <= 1; ++db) {
                        for (int dc = -1; dc <= 1; ++dc) {
                            const int off = (db != 0) + (dc != 0);
                            const double w = off == 0 ? 1.0 : 1.0 / std::sqrt(off + 1.0);
                            ivec3 P = v;
                            P[b] = std::clamp(v[b] + db, 0, n[b] - 1);
                            P[c] = std::clamp(v[c] + dc, 0, n[c] - 1);
                            ivec3 M = P;
                            P[a] = hi;
                            M[a] = lo;
                            // zh = 2 (1 + 4/sqrt2 + 4/sqrt3); the index distance replaces the 2
                            gi[a] += w * (f[idx(P.x, P.y, P.z)] - f[idx(M.x, M.y, M.z)]) /
                                     (zh / 2.0 * (hi - lo));
                        }
                    }
                }
                p.gradient[idx(i, j, k)] = worldFromIndexGrad * gi;
                p.magnitude[idx(i, j, k)] = glm::length(p.gradient[idx(i, j, k)]);
            }
        }
    }
    p.epsilon = 1e-6 * (static_cast<double>(vol.maxValue()) - vol.minValue()) / vol.minSpacingMm();
    std::vector<double> sorted;
    for (const double m : p.magnitude) {
        if (m >= p.epsilon) {
            sorted.push_back(m);
        }
    }
    std::sort(sorted.begin(), sorted.end());
    const auto rank = static_cast<std::size_t>(
        std::ceil(percentile / 100.0 * static_cast<double>(sorted.size())));
    p.tau = sorted[std::max<std::size_t>(rank, 1) - 1];
    auto trilinear = [&](dvec3 q) {
        int i0[3], i1[3];
        double t[3];
        for (int a = 0; a < 3; ++a) {
            const double c = std::clamp(q[a], 0.0, static_cast<double>(n[a] - 1));
            i0[a] = static_cast<int>(std::floor(c));
            i1[a] = std::min(i0[a] + 1, n[a] - 1);
            t[a] = c - i0[a];
        }
        auto m = [&](int x, int y, int z) { return p.magnitude[idx(x, y, z)]; };
        auto lerp = [](double a, double b, double s) { return a + s * (b - a); };
        const double a0 = lerp(lerp(m(i0[0], i0[1], i0[2]), m(i1[0], i0[1], i0[2]), t[0]),
                               lerp(m(i0[0], i1[1], i0[2]), m(i1[0], i1[1], i0[2]), t[0]), t[1]);
        const double a1 = lerp(lerp(m(i0[0], i0[1], i1[2]), m(i1[0], i0[1], i1[2]), t[0]),
                               lerp(m(i0[0], i1[1], i1[2]), m(i1[0], i1[1], i1[2]), t[0]), t[1]);
        return lerp(a0, a1, t[2]);
    };
    p.mask.assign(f.size(), 0);
    p.margin.assign(f.size(), 1e300);
    for (int k = 0; k < n.z; ++k) {
        for (int j = 0; j < n.y; ++j) {
            for (int i = 0; i < n.x; ++i) {
                const std::size_t l = idx(i, j, k);
                const double G = p.magnitude[l];
                if (!(G >= p.tau && G >= p.epsilon && G > 0.0)) {
                    continue;
                }
                const dvec3 d = vol.indexFromWorldLinear() * (p.gradient[l] / G);
                const double dInf = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
                const dvec3 u = d / dInf;
                const dvec3 v(i, j, k);
                const double ahead = G - (trilinear(v + u) - 1e-4 * G);
                const double behind = G - (trilinear(v - u) + 1e-4 * G);
                p.margin[l] = std::min(std::fabs(ahead), std::fabs(behind));
                p.mask[l] = ahead >= 0.0 && behind > 0.0 ? 1 : 0;
            }
        }
    }
    return p;
}

TEST(ReferenceFeatures, EqualAPlainDoubleComputation) {
    const VolumePtr vol = obliqueNoisyVolume();
    FeatureSettings fs;
    fs.sigmaMm = 1.3;
    fs.tauMode = TauMode::Percentile;
    fs.tau = 40.0;
    const ReferenceFeaturesPtr ref = ReferenceFeatures::build(*vol, fs, FeatureRequest{true, true});
    ASSERT_TRUE(ref && ref->hasGradient() && ref->hasMask());
    const PlainFeatures plain = plainFeatures(*vol, fs.sigmaMm, fs.tau);
    const double scale = *std::max_element(plain.magnitude.begin(), plain.magnitude.end());
    ASSERT_GT(scale, 1.0);
    const double tol = 1e-12 * scale;
    EXPECT_NEAR(ref->epsilon(), plain.epsilon, 1e-12 * plain.epsilon);
    EXPECT_NEAR(ref->tauAbsolute(), plain.tau, tol);
    double worst = 0.0;
    int masked = 0, nearTies = 0, differ = 0;
    const ivec3 n = vol->dims();
    for (int k = 0; k < n.z; ++k) {
        for (int j = 0; j < n.y; ++j) {
            for (int i = 0; i < n.x; ++i) {
                const std::size_t l = vol->linearIndex(i, j, k);
                const dvec3 dg = ref->gradientAtVoxel(i, j, k) - plain.gradient[l];
                worst = std::max({worst, std::fabs(dg.x), std::fabs(dg.y), std::fabs(dg.z),
                                  std::fabs(ref->magnitudeAtVoxel(i, j, k) - plain.magnitude[l])});
                masked += plain.mask[l];
                if (plain.margin[l] < tol) {
                    ++nearTies;  // a decision within rounding of the two computations
                } else if ((ref->maskAtVoxel(i, j, k) ? 1 : 0) != plain.mask[l]) {
                    ++differ;
                }
            }
        }
    }
    EXPECT_LE(worst, tol) << "largest |difference| of a gradient component or |g|";
    EXPECT_EQ(differ, 0) << "mask voxels that differ away from near-ties";
    EXPECT_EQ(nearTies, 0);
    EXPECT_GT(masked, 20) << "the scene must have a mask to compare";
    EXPECT_EQ(ref->boundaryVoxels(), static_cast<std::uint64_t>(masked));
}

TEST(ReferenceFeatures, AccessorsAreTheNestedLerpOfTheVoxelValues) {
    const VolumePtr vol = obliqueNoisyVolume();
    const ReferenceFeaturesPtr ref =
        ReferenceFeatures::build(*vol, FeatureSettings{}, FeatureRequest{true, true});
    ASSERT_TRUE(ref);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 14.0);
    for (int t = 0; t < 200; ++t) {
        const dvec3 p(u(rng), u(rng) * 0.8, u(rng) * 0.5);
        const dvec3 c = glm::clamp(p, dvec3(0.0), dvec3(vol->dims() - ivec3(1)));
        const ivec3 i0 = ivec3(glm::floor(c));
        const ivec3 i1 = glm::min(i0 + ivec3(1), vol->dims() - ivec3(1));
        const dvec3 f = c - dvec3(i0);
        auto g = [&](int x, int y, int z) { return ref->gradientAtVoxel(x, y, z); };
        const dvec3 a = glm::mix(glm::mix(g(i0.x, i0.y, i0.z), g(i1.x, i0.y, i0.z), f.x),
                                 glm::mix(g(i0.x, i1.y, i0.z), g(i1.x, i1.y, i0.z), f.x), f.y);
        const dvec3 b = glm::mix(glm::mix(g(i0.x, i0.y, i1.z), g(i1.x, i0.y, i1.z), f.x),
                                 glm::mix(g(i0.x, i1.y, i1.z), g(i1.x, i1.y, i1.z), f.x), f.y);
        const dvec3 want = glm::mix(a, b, f.z);
        const dvec3 got = ref->gradientAt(p);
        EXPECT_LE(glm::length(got - want), 1e-12 * (1.0 + glm::length(want)));
        const ivec3 nearVoxel = ivec3(c + dvec3(0.5));
        EXPECT_EQ(ref->maskNearest(p), ref->maskAtVoxel(nearVoxel.x, nearVoxel.y, nearVoxel.z));
    }
}

// A gentle ramp (0.05 HU/mm along x) beside one steep block (20000 HU): the int16 gradient's
// scale is set by the block (max |g| / 32767 > 0.1 HU/mm), so the interactive features round the
// ramp's gradient to 0 and the reference used to shade the ramp as flat. Features are local, so
// away from the block the reference must shade the ramp exactly as without the block.
VolumePtr gentleRamp(bool withBlock) {
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(32, 32, 8));
    std::vector<float> v;
    for (int k = 0; k < 8; ++k) {
        for (int j = 0; j < 32; ++j) {
            for (int i = 0; i < 32; ++i) {
                const bool block = withBlock && i >= 27 && j >= 27;
                v.push_back(0.05f * static_cast<float>(i) + (block ? 20000.0f : 0.0f));
            }
        }
    }
    return Volume::fromFloat(g, std::move(v));
}

TEST(ReferenceRender, ShadesAGentleRampAwayFromASteepEdgeAsWithoutIt) {
    RenderSettings s;
    s.context.mode = ContextMode::Dvr;
    s.context.shading = true;
    s.sampling.reference = true;
    test::Scene sc;
    sc.contextTf = test::constantTf(vec3(0.8f, 0.7f, 0.6f), 0.2f);
    sc.focalTf = sc.contextTf;
    sc.camera = test::orthoCamera(dvec3(0.0, 0.0, 1.0), 32.0, dvec3(0.0, 1.0, 0.0));
    const int size = 32;

    sc.volume = gentleRamp(true);
    sc.prepare(s);
    ASSERT_TRUE(sc.features->hasGradient());
    // The scene is one where the int16 gradient matters: the ramp's gradient rounds to 0.
    ASSERT_EQ(sc.features->gradientAtVoxel(10, 10, 4), vec3(0.0f));
    const Image withBlock = sc.render(s, size, size);
    sc.volume = gentleRamp(false);
    sc.prepare(s);
    ASSERT_GT(sc.features->gradientAtVoxel(10, 10, 4).x, 0.0f);
    const Image without = sc.render(s, size, size);
    s.context.shading = false;
    const Image unshaded = sc.render(s, size, size);

    const CameraFrame cam = cameraFrame(sc.camera, size, size);
    int away = 0;
    double worst = 0.0, shadedBy = 1.0;
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const dvec3 p = sc.volume->indexFromWorld(cam.rayD(x, y).origin);
            if (p.x > 23.0 || p.y > 23.0 || p.x < 0.0 || p.y < 0.0 || p.x > 31.0 || p.y > 31.0) {
                continue;  // near the block, or outside the volume
            }
            ++away;
            for (int c = 0; c < 4; ++c) {
                worst = std::max(worst, static_cast<double>(std::fabs(withBlock.at(x, y)[c] -
                                                                      without.at(x, y)[c])));
            }
            shadedBy = std::min(
                shadedBy, static_cast<double>(std::fabs(unshaded.at(x, y).x - without.at(x, y).x)));
        }
    }
    ASSERT_GT(away, 300);
    EXPECT_EQ(worst, 0.0) << "the steep block changed the reference away from it";
    EXPECT_GT(shadedBy, 0.05) << "the ramp's gradient must shade it (it is across the view)";
}

// The reference render is the same bits with 1 and 4 threads, its double features included
// (sigma, percentile tau and hysteresis: every serial and parallel pass).
TEST(ReferenceRender, IsTheSameBitsWithOneAndFourThreads) {
    test::Scene sc = test::makePhantomScene(ivec3(40, 40, 16));
    FeatureSettings fs;
    fs.sigmaMm = 1.0;
    fs.tauMode = TauMode::Percentile;
    fs.tau = 85.0;
    fs.hysteresis = true;
    fs.tauLow = 70.0;
    sc.features = FeatureVolumes::build(sc.volume, fs, FeatureRequest{true, true});
    RenderSettings s;
    s.context.mode = ContextMode::Boundary;
    s.context.boundary.ks = 0.5f;
    s.sampling.reference = true;
    Image one(20, 20), four(20, 20);
    ReferenceFeaturesPtr f1, f4;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = sc.render(s, 20, 20);
        f1 = ReferenceFeatures::build(*sc.volume, fs, FeatureRequest{true, true});
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 4);
        four = sc.render(s, 20, 20);
        f4 = ReferenceFeatures::build(*sc.volume, fs, FeatureRequest{true, true});
    }
    EXPECT_TRUE(test::bitIdentical(one, four));
    EXPECT_GT(test::imageAlphaSum(one), 1.0);
    ASSERT_TRUE(f1 && f4);
    EXPECT_GT(f1->boundaryVoxels(), 0u);
    EXPECT_EQ(f1->boundaryVoxels(), f4->boundaryVoxels());
    const ivec3 n = sc.volume->dims();
    bool same = true;
    for (int k = 0; k < n.z; ++k) {
        for (int j = 0; j < n.y; ++j) {
            for (int i = 0; i < n.x; ++i) {
                same = same && f1->magnitudeAtVoxel(i, j, k) == f4->magnitudeAtVoxel(i, j, k) &&
                       f1->gradientAtVoxel(i, j, k) == f4->gradientAtVoxel(i, j, k) &&
                       f1->maskAtVoxel(i, j, k) == f4->maskAtVoxel(i, j, k);
            }
        }
    }
    EXPECT_TRUE(same);
}

TEST(ReferenceFeatures, ACancelledBuildReturnsNothing) {
    const VolumePtr vol = obliqueNoisyVolume();
    const std::function<bool()> stop = [] { return true; };
    EXPECT_EQ(ReferenceFeatures::build(*vol, FeatureSettings{}, FeatureRequest{true, true}, &stop),
              nullptr);
    const std::function<bool()> go = [] { return false; };
    EXPECT_NE(ReferenceFeatures::build(*vol, FeatureSettings{}, FeatureRequest{true, true}, &go),
              nullptr);
}

}  // namespace
}  // namespace focal
