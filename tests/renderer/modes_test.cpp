// The integrators against closed forms (METHOD §8): a constant medium for random h and jitter,
// the fitted order of the midpoint rule on a smooth scene, iso refinement on f = x y z and hits
// on a sphere distance field, boundary = 0 off the mask, the dmip depth cue monotone.
#include <gtest/gtest.h>

#include <random>

#include "renderer/synthetic/analytic_volumes.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

using test::Scene;

RenderSettings plainSettings(ContextMode mode) {
    RenderSettings s;
    s.context.mode = mode;
    s.sampling.jitter = false;
    s.sampling.earlyTerminationEps = 0.0f;
    s.skip.bricks = false;
    s.focal.enabled = false;
    return s;
}

TEST(Modes, ConstantMediumMatchesClosedFormForRandomStepAndJitter) {
    Scene sc;
    const auto g = synthetic::centredGeometry(ivec3(24, 20, 16), dvec3(0.8, 1.0, 1.2));
    sc.volume = synthetic::makeConstant(g, 100.0f);
    const vec3 colour(0.2f, 0.5f, 0.9f);
    const double alphaPrime = 0.04;
    sc.contextTf = test::constantTf(colour, static_cast<float>(alphaPrime));
    sc.camera = test::orthoCamera(dvec3(0, 1, 0), 50.0);
    RenderSettings s = plainSettings(ContextMode::Dvr);
    const double sMin = sc.volume->minSpacingMm();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const DBox3 box{dvec3(-0.5), dvec3(sc.volume->dims()) - dvec3(0.5)};
    CpuRenderer r;
    for (int trial = 0; trial < 50; ++trial) {
        s.sampling.stepMm = static_cast<float>(sMin / 16.0 + u(rng) * (2.0 * sMin - sMin / 16.0));
        const double jitter = u(rng);
        const dvec3 dirIn = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
        const dvec3 target(8.0 * (u(rng) - 0.5), 8.0 * (u(rng) - 0.5), 8.0 * (u(rng) - 0.5));
        DRay ray{target - 100.0 * dirIn, dirIn};
        const dvec3 oIdx = sc.volume->indexFromWorld(ray.origin);
        const dvec3 dIdx = sc.volume->indexFromWorldLinear() * ray.direction;
        const DInterval chord = clipRayToBox(DRay{oIdx, dIdx}, box);
        ASSERT_FALSE(chord.empty());
        const double transmittance = std::pow(1.0 - alphaPrime, chord.t1 - chord.t0);
        const auto res = r.traceRay(sc.inputs(), s, ray, jitter, true);
        EXPECT_NEAR(res.colour.a, 1.0 - transmittance, 1e-6) << "h " << s.sampling.stepMm;
        EXPECT_NEAR(res.colour.r, colour.x * (1.0 - transmittance), 1e-6);
        EXPECT_NEAR(res.colour.b, colour.z * (1.0 - transmittance), 1e-6);
        // The float path agrees to float accuracy.
        const auto rf = r.traceRay(sc.inputs(), s, ray, jitter, false);
        EXPECT_NEAR(rf.colour.a, 1.0 - transmittance, 2e-5);
    }
}

TEST(Modes, MidpointRuleConvergesWithOrderTwo) {
    // f = index x (a ramp, 65 voxels), alpha' linear in f from a0 to a1; the ray runs along +x
    // with the clamp kinks (index 0 and 64) on lattice points of every h, so the error is the
    // midpoint rule's alone. Exact optical depth: clamp halves + integral of -ln(1 - a(f)).
    Scene sc;
    const auto g = synthetic::centredGeometry(ivec3(65, 4, 4), dvec3(1.0));
    sc.volume = synthetic::makeRamp(g, dvec3(1.0, 0.0, 0.0), 0.0);
    const double a0 = 0.01, a1 = 0.2;
    sc.contextTf.points = {TfPoint{0.0f, vec3(1.0f), static_cast<float>(a0)},
                           TfPoint{64.0f, vec3(1.0f), static_cast<float>(a1)}};
    sc.camera = test::orthoCamera(dvec3(1, 0, 0), 50.0);
    auto G = [](double x) { return (1.0 - x) * std::log1p(-x) + x; };
    const double od =
        0.5 * -std::log1p(-a0) + 64.0 / (a1 - a0) * (G(a1) - G(a0)) + 0.5 * -std::log1p(-a1);
    const double exactT = std::exp(-od);
    const DRay ray{dvec3(-42.0, 0.0, 0.0), dvec3(1.0, 0.0, 0.0)};
    ASSERT_NEAR(sc.volume->indexFromWorld(ray.origin).x + 10.0, 0.0, 1e-12);
    RenderSettings s = plainSettings(ContextMode::Dvr);
    CpuRenderer r;
    std::vector<double> lh, le;
    for (double h : {2.0, 1.0, 0.5, 0.25, 0.125}) {
        s.sampling.stepMm = static_cast<float>(h);
        const auto res = r.traceRay(sc.inputs(), s, ray, 0.0, true);
        const double err = std::abs((1.0 - res.colour.a) - exactT);
        ASSERT_GT(err, 0.0);
        lh.push_back(std::log(h));
        le.push_back(std::log(err));
    }
    const double n = static_cast<double>(lh.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < lh.size(); ++i) {
        sx += lh[i];
        sy += le[i];
        sxx += lh[i] * lh[i];
        sxy += lh[i] * le[i];
    }
    const double order = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    EXPECT_NEAR(order, 2.0, 0.2);
}

// First sign change of f - v along the ray, by a fine scan and bisection on the analytic field.
template <typename F>
std::optional<double> analyticFirstCrossing(F f, double t0, double t1, double v) {
    const double dt = 1e-3;
    double prev = f(t0) - v;
    for (double t = t0 + dt; t < t1; t += dt) {
        const double cur = f(t) - v;
        if ((prev >= 0) != (cur >= 0)) {
            double lo = t - dt, hi = t;
            for (int i = 0; i < 100; ++i) {
                const double m = 0.5 * (lo + hi);
                ((f(m) - v >= 0) == (prev >= 0) ? lo : hi) = m;
            }
            return 0.5 * (lo + hi);
        }
        prev = cur;
    }
    return std::nullopt;
}

TEST(Modes, IsoRefinementWithinOneThousandthVoxelOnTrilinearField) {
    Scene sc;
    const auto g = synthetic::centredGeometry(ivec3(16, 16, 16), dvec3(1.0));
    sc.volume = synthetic::makeTrilinearProduct(g, 1.0, 0.0);
    sc.camera = test::orthoCamera(dvec3(1, 1, 1), 50.0);
    RenderSettings s = plainSettings(ContextMode::Iso);
    s.context.iso.valueHu = 700.0f;
    s.sampling.stepMm = 0.5f;
    const DBox3 box{dvec3(-0.5), dvec3(15.5)};
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    CpuRenderer r;
    int checked = 0;
    for (int trial = 0; trial < 60; ++trial) {
        // From the low corner side (f small at the entry) towards the high region.
        const dvec3 targetIdx(6.0 + 8.0 * u(rng), 6.0 + 8.0 * u(rng), 6.0 + 8.0 * u(rng));
        const dvec3 fromIdx(-10.0 + 8.0 * u(rng), -10.0 + 8.0 * u(rng), -10.0 + 8.0 * u(rng));
        const dvec3 o = sc.volume->worldFromIndex(fromIdx);
        const dvec3 d = glm::normalize(sc.volume->worldFromIndex(targetIdx) - o);
        const DRay ray{o, d};
        const dvec3 oIdx = sc.volume->indexFromWorld(o);
        const dvec3 dIdx = sc.volume->indexFromWorldLinear() * d;
        const DInterval chord = clipRayToBox(DRay{oIdx, dIdx}, box);
        auto f = [&](double t) {
            const dvec3 p = glm::clamp(oIdx + t * dIdx, dvec3(0.0), dvec3(15.0));
            return p.x * p.y * p.z;
        };
        const auto exact = analyticFirstCrossing(f, chord.t0, chord.t1, 700.0);
        if (!exact || f(chord.t0) >= 700.0) {
            continue;
        }
        for (bool dbl : {false, true}) {
            const auto res = r.traceRay(sc.inputs(), s, ray, 0.37, dbl);
            ASSERT_TRUE(std::isfinite(res.firstHitT));
            EXPECT_LE(std::abs(res.firstHitT - *exact) * glm::length(dIdx), 1e-3)
                << "trial " << trial << (dbl ? " double" : " float");
        }
        ++checked;
    }
    EXPECT_GE(checked, 30);
}

TEST(Modes, IsoHitWithinOneHundredthVoxelOnSphereDistanceField) {
    Scene sc;
    const ivec3 dims(72, 72, 72);
    const auto g = synthetic::centredGeometry(dims, dvec3(1.0));
    const double radius = 30.0;  // trilinear error of |x| - R is about 1 / (4 R) voxel
    std::vector<float> v(static_cast<std::size_t>(dims.x * dims.y * dims.z));
    std::size_t i = 0;
    for (int z = 0; z < dims.z; ++z) {
        for (int y = 0; y < dims.y; ++y) {
            for (int x = 0; x < dims.x; ++x) {
                const dvec3 w = g.originMm + dvec3(x, y, z);
                v[i++] = static_cast<float>(radius - glm::length(w));  // positive inside
            }
        }
    }
    sc.volume = Volume::fromFloat(g, std::move(v));
    sc.camera = test::orthoCamera(dvec3(0, 1, 0), 100.0);
    RenderSettings s = plainSettings(ContextMode::Iso);
    s.context.iso.valueHu = 0.0f;
    s.sampling.stepMm = 0.7f;
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    CpuRenderer r;
    for (int trial = 0; trial < 200; ++trial) {
        const dvec3 dir = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
        const dvec3 target = (0.8 * radius) * (dvec3(u(rng), u(rng), u(rng)) - dvec3(0.5));
        const DRay ray{target - 100.0 * dir, dir};
        const auto res = r.traceRay(sc.inputs(), s, ray, u(rng), false);
        ASSERT_TRUE(std::isfinite(res.firstHitT));
        const dvec3 p = ray.origin + res.firstHitT * ray.direction;
        EXPECT_LE(std::abs(glm::length(p) - radius), 0.01) << "trial " << trial;
    }
}

TEST(Modes, BoundaryGivesZeroOpacityOffTheMask) {
    // A ramp has an empty mask: boundary draws nothing where dvr of the same TF is opaque.
    Scene ramp;
    ramp.volume = synthetic::makeRamp(synthetic::centredGeometry(ivec3(24, 24, 24)),
                                      dvec3(3.0, 1.0, 0.5), 0.0);
    ramp.contextTf = test::constantTf(vec3(1.0f), 0.2f);
    ramp.camera = test::orthoCamera(dvec3(0.3, 1, 0.2), 40.0);
    RenderSettings s = plainSettings(ContextMode::Boundary);
    ramp.prepare(s);
    ASSERT_EQ(ramp.features->boundaryVoxels(), 0u);
    EXPECT_EQ(test::imageAlphaSum(ramp.render(s, 24, 24)), 0.0);
    s.context.mode = ContextMode::Dvr;
    EXPECT_GT(test::imageAlphaSum(ramp.render(s, 24, 24)), 10.0);

    // A sphere: every pixel whose ray passes no mask voxel (within one voxel) is exactly 0.
    Scene sp;
    const auto g = synthetic::centredGeometry(ivec3(32, 32, 32));
    sp.volume = synthetic::makeSphere(g, dvec3(0.0), 9.0, 200.0f, 0.0f, 1.0);
    sp.contextTf = test::constantTf(vec3(1.0f), 0.5f);
    sp.camera = test::orthoCamera(dvec3(0.2, 1, 0.1), 36.0);
    s.context.mode = ContextMode::Boundary;
    sp.prepare(s);
    const Image img = sp.render(s, 32, 32);
    const CameraFrame cf = cameraFrame(sp.camera, 32, 32);
    const ivec3 n = sp.volume->dims();
    int zeroChecked = 0, lit = 0;
    for (int y = 0; y < 32; ++y) {
        for (int x = 0; x < 32; ++x) {
            const DRay wr = cf.rayD(x, y);
            bool nearMask = false;
            const DInterval chord =
                clipRayToBox(DRay{sp.volume->indexFromWorld(wr.origin),
                                  sp.volume->indexFromWorldLinear() * wr.direction},
                             DBox3{dvec3(-0.5), dvec3(n) - dvec3(0.5)});
            // 0.25 mm steps with a one-voxel neighbourhood: no cell sample can pass a mask voxel
            // unseen.
            for (double t = chord.t0; t < chord.t1 && !nearMask; t += 0.25) {
                const dvec3 p = sp.volume->indexFromWorld(wr.origin + t * wr.direction);
                const ivec3 c = ivec3(glm::round(p));
                for (int dz = -1; dz <= 1 && !nearMask; ++dz) {
                    for (int dy = -1; dy <= 1 && !nearMask; ++dy) {
                        for (int dx = -1; dx <= 1 && !nearMask; ++dx) {
                            const ivec3 q = c + ivec3(dx, dy, dz);
                            if (glm::all(glm::greaterThanEqual(q, ivec3(0))) &&
                                glm::all(glm::lessThan(q, n)) &&
                                sp.features->maskAtVoxel(q.x, q.y, q.z)) {
                                nearMask = true;
                            }
                        }
                    }
                }
            }
            if (!nearMask) {
                EXPECT_EQ(img.at(x, y).w, 0.0f) << x << "," << y;
                ++zeroChecked;
            } else if (img.at(x, y).w > 0.0f) {
                ++lit;
            }
        }
    }
    EXPECT_GT(zeroChecked, 100);
    EXPECT_GT(lit, 100);
}

TEST(Modes, DmipDepthCueIsMonotone) {
    const auto g = synthetic::centredGeometry(ivec3(32, 32, 64));
    RenderSettings s = plainSettings(ContextMode::Dmip);
    s.context.dmip.windowLoHu = 0.0f;
    s.context.dmip.windowHiHu = 100.0f;
    s.context.dmip.kd = 0.8f;
    double previous = 2.0;
    for (double z : {-20.0, -10.0, 0.0, 10.0, 20.0}) {
        Scene sc;
        sc.volume = synthetic::makeSphere(g, dvec3(0.0, 0.0, z), 5.0, 100.0f, 0.0f, 1.0);
        sc.camera = test::orthoCamera(dvec3(0, 0, 1), 32.0, dvec3(0, 1, 0));
        sc.prepare(s);
        const Image img = sc.render(s, 16, 16);
        double best = 0.0;
        for (const vec4& p : img.pixels()) {
            best = std::max(best, static_cast<double>(p.w));
        }
        EXPECT_GT(best, 0.05);
        EXPECT_LT(best, previous) << "z " << z;
        previous = best;
        EXPECT_TRUE(test::invariantHolds(img));
    }
}

}  // namespace
}  // namespace focal
