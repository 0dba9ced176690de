// CpuRenderer properties (METHOD §4, §6, §8): 1 vs 8 threads bit-identical on >= 16 tiles for every
// mode, early termination (>= 30 % fewer samples, no pixel off by more than eps), a focal sphere
// in a constant medium vs its closed form, context off casting only shape pixels, hostile inputs.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <random>

#include "renderer/synthetic/analytic_volumes.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

using test::Scene;

const Scene& phantomScene() {
    static const Scene scene = test::makePhantomScene(ivec3(64, 64, 24));
    return scene;
}

TEST(CpuRenderer, OneAndEightThreadsGiveIdenticalBitsForEveryMode) {
    const Scene& sc = phantomScene();
    FocalShape sphere(
        Pose{sc.volume->centreWorld() + dvec3(-20.0, 0.0, 10.0), {1, 0, 0, 0}, dvec3(60.0)},
        Sphere{});
    for (ContextMode mode : {ContextMode::Boundary, ContextMode::Dmip, ContextMode::Iso,
                             ContextMode::Dvr, ContextMode::Off}) {
        for (FocalMode fm : {FocalMode::Dvr, FocalMode::Mip, FocalMode::Iso}) {
            RenderSettings s;
            s.context.mode = mode;
            s.context.iso.valueHu = 200.0f;
            s.context.shading = mode == ContextMode::Dvr;
            s.focal.mode = fm;
            s.focal.iso.opacity = 0.6f;
            s.sampling.stepMm = 1.5f;
            tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            Image a(64, 64), b(64, 64);
            FrameStats sa, sb;
            RenderInputs in = sc.inputs();
            in.focalShape = &sphere;
            CpuRenderer r;
            r.render(in, s, a, sa);
            {
                tbb::global_control eight(tbb::global_control::max_allowed_parallelism, 8);
                r.render(in, s, b, sb);
            }
            EXPECT_GE(sa.tiles, 16u);
            EXPECT_TRUE(test::bitIdentical(a, b)) << toString(mode) << "/" << toString(fm);
            EXPECT_EQ(sa.counters.cellsSampled, sb.counters.cellsSampled);
            EXPECT_TRUE(test::invariantHolds(a));
            if (mode != ContextMode::Off || fm != FocalMode::Iso) {
                EXPECT_GT(test::imageAlphaSum(a), 1.0) << toString(mode) << "/" << toString(fm);
            }
        }
    }
}

TEST(CpuRenderer, AutoStepIsTheModesDefaultInVoxels) {
    const Scene& sc = phantomScene();
    const double sMin = sc.volume->minSpacingMm();
    EXPECT_EQ(defaultStepVoxels(ContextMode::Boundary), 0.25);
    for (ContextMode mode :
         {ContextMode::Boundary, ContextMode::Dmip, ContextMode::Iso, ContextMode::Dvr}) {
        RenderSettings autoStep;
        autoStep.context.mode = mode;
        autoStep.sampling.stepAuto = true;
        autoStep.sampling.stepMm = 3.0f;  // ignored with stepAuto
        RenderSettings explicitStep = autoStep;
        explicitStep.sampling.stepAuto = false;
        explicitStep.sampling.stepMm = static_cast<float>(defaultStepVoxels(mode) * sMin);
        EXPECT_NEAR(resolvedStepMm(autoStep, sMin), explicitStep.sampling.stepMm, 1e-6);
        FrameStats sa, sb;
        const Image a = sc.render(autoStep, 48, 48, &sa);
        const Image b = sc.render(explicitStep, 48, 48, &sb);
        EXPECT_EQ(sa.counters.cellsSampled, sb.counters.cellsSampled) << toString(mode);
        EXPECT_LT(std::fabs(test::imageAlphaSum(a) - test::imageAlphaSum(b)), 1e-3)
            << toString(mode);
        RenderSettings reference = autoStep;
        reference.sampling.reference = true;
        EXPECT_EQ(resolvedStepMm(reference, sMin), sMin / 16.0);
    }
}

TEST(CpuRenderer, EarlyTerminationSavesSamplesWithinItsThreshold) {
    Scene sc;
    const auto g = synthetic::centredGeometry(ivec3(32, 32, 32));
    sc.volume = synthetic::makeSphere(g, dvec3(0.0), 14.0, 300.0f, 0.0f, 1.5);
    sc.contextTf = test::rampTf(50.0f, 250.0f, vec3(0.9f, 0.6f, 0.4f), 0.6f);
    sc.camera = test::orthoCamera(dvec3(0.3, 1.0, 0.2), 34.0);
    RenderSettings s;
    s.context.mode = ContextMode::Dvr;
    s.sampling.stepMm = 0.5f;
    s.sampling.earlyTerminationEps = 0.0f;
    FrameStats off, on;
    const Image full = sc.render(s, 32, 32, &off);
    s.sampling.earlyTerminationEps = 1.0f / 255.0f;
    const Image cut = sc.render(s, 32, 32, &on);
    EXPECT_LE(static_cast<double>(on.counters.cellsSampled),
              0.7 * static_cast<double>(off.counters.cellsSampled));
    double maxDiff = 0.0;
    for (std::size_t i = 0; i < full.pixels().size(); ++i) {
        for (int c = 0; c < 4; ++c) {
            maxDiff = std::max(
                maxDiff, static_cast<double>(std::abs(full.pixels()[i][c] - cut.pixels()[i][c])));
        }
    }
    EXPECT_LE(maxDiff, 1.0 / 255.0 + 1e-6);
    EXPECT_GT(maxDiff, 0.0);  // termination did act
}

TEST(CpuRenderer, FocalSphereInConstantMediumMatchesClosedForm) {
    Scene sc;
    const auto g = synthetic::centredGeometry(ivec3(30, 30, 30), dvec3(1.0, 0.9, 1.1));
    sc.volume = synthetic::makeConstant(g, 10.0f);
    const double ac = 0.02, af = 0.15;
    const vec3 cc(0.2f, 0.3f, 0.4f), cf(0.9f, 0.1f, 0.1f);
    sc.contextTf = test::constantTf(cc, static_cast<float>(ac));
    sc.focalTf = test::constantTf(cf, static_cast<float>(af));
    sc.camera = test::orthoCamera(dvec3(0, 1, 0), 40.0);
    const FocalShape sphere(Pose{dvec3(1.0, -2.0, 0.5), {1, 0, 0, 0}, dvec3(16.0)}, Sphere{});
    RenderInputs in = sc.inputs();
    in.focalShape = &sphere;
    RenderSettings s;
    s.context.mode = ContextMode::Dvr;
    s.context.front = FrontTreatment::Composite;
    s.focal.shading = false;
    s.sampling.earlyTerminationEps = 0.0f;
    s.skip.bricks = false;
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const DBox3 box{dvec3(-0.5), dvec3(sc.volume->dims()) - dvec3(0.5)};
    CpuRenderer r;
    int hitFocal = 0;
    for (int trial = 0; trial < 50; ++trial) {
        s.sampling.stepMm = static_cast<float>(0.9 / 16.0 + u(rng) * (1.8 - 0.9 / 16.0));
        const dvec3 dir = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
        const dvec3 target = dvec3(1.0, -2.0, 0.5) + 10.0 * (dvec3(u(rng), u(rng), u(rng)) - 0.5);
        const DRay ray{target - 80.0 * dir, dir};
        const DInterval chord = clipRayToBox(
            DRay{sc.volume->indexFromWorld(ray.origin), sc.volume->indexFromWorldLinear() * dir},
            box);
        const auto f = sphere.intersect(ray);
        double front = chord.t1 - chord.t0, inside = 0.0, back = 0.0;
        if (f) {
            inside = f->t1 - f->t0;
            front = f->t0 - chord.t0;
            back = chord.t1 - f->t1;
            ++hitFocal;
        }
        const double tf = std::pow(1 - ac, front), ti = std::pow(1 - af, inside);
        const double tb = std::pow(1 - ac, back);
        const double alpha = 1.0 - tf * ti * tb;
        const double red = cc.x * (1 - tf) + tf * cf.x * (1 - ti) + tf * ti * cc.x * (1 - tb);
        const auto res = r.traceRay(in, s, ray, u(rng), true);
        EXPECT_NEAR(res.colour.a, alpha, 1e-6);
        EXPECT_NEAR(res.colour.r, red, 1e-6);
    }
    EXPECT_GE(hitFocal, 30);
}

TEST(CpuRenderer, ContextOffCastsOnlyPixelsWhoseRaysMeetTheShape) {
    const Scene& sc = phantomScene();
    const FocalShape sphere(Pose{sc.volume->centreWorld(), {1, 0, 0, 0}, dvec3(50.0)}, Sphere{});
    RenderInputs in = sc.inputs();
    in.focalShape = &sphere;
    RenderSettings s;
    s.context.mode = ContextMode::Off;
    Image img(48, 48);
    FrameStats st;
    CpuRenderer r;
    r.render(in, s, img, st);
    const CameraFrame cf = cameraFrame(sc.camera, 48, 48);
    std::uint64_t meet = 0;
    for (int y = 0; y < 48; ++y) {
        for (int x = 0; x < 48; ++x) {
            const bool hits = sphere.intersect(cf.rayD(x, y)).has_value();
            meet += hits ? 1u : 0u;
            if (!hits) {
                EXPECT_EQ(img.at(x, y).w, 0.0f);
            }
        }
    }
    EXPECT_EQ(st.counters.raysCast, meet);
    EXPECT_GT(meet, 100u);
    EXPECT_GT(test::imageAlphaSum(img), 1.0);
}

// --- hostile inputs (METHOD §8 list): finite output and the invariant, every mode ---

void expectFiniteEverywhere(Scene& sc, const FocalShape* shape, float stepMm, int size,
                            const char* what) {
    for (ContextMode mode : {ContextMode::Boundary, ContextMode::Dmip, ContextMode::Iso,
                             ContextMode::Dvr, ContextMode::Off}) {
        for (bool reference : {false, true}) {
            RenderSettings s;
            s.context.mode = mode;
            s.context.shading = true;
            s.focal.mode = mode == ContextMode::Dmip
                               ? FocalMode::Mip
                               : (mode == ContextMode::Iso ? FocalMode::Iso : FocalMode::Dvr);
            s.sampling.stepMm = stepMm;
            s.sampling.reference = reference && stepMm > 0.01f;
            sc.prepare(s, true);
            RenderInputs in = sc.inputs();
            in.focalShape = shape;
            Image img(size, size);
            FrameStats st;
            CpuRenderer r;
            r.render(in, s, img, st);
            EXPECT_TRUE(test::invariantHolds(img)) << what << " " << toString(mode);
        }
    }
}

TEST(CpuRenderer, HostileInputsGiveFiniteOutput) {
    const auto g16 = synthetic::centredGeometry(ivec3(16, 16, 16));
    const FocalShape sphere(Pose{dvec3(1.0), {1, 0, 0, 0}, dvec3(8.0)}, Sphere{});
    const FocalShape zero(Pose{dvec3(0.0), {1, 0, 0, 0}, dvec3(0.0)}, Sphere{});
    Scene sc;
    sc.contextTf = tfPresetSoftTissue();
    sc.focalTf = tfPresetBone();
    sc.camera = test::orthoCamera(dvec3(0.2, 1, 0.3), 24.0);

    sc.volume = synthetic::makeConstant(g16, 100.0f);
    expectFiniteEverywhere(sc, &sphere, 0.5f, 12, "constant");

    std::vector<float> v(16 * 16 * 16);
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> u(-1000.0f, 1000.0f);
    for (std::size_t i = 0; i < v.size(); ++i) {
        const int r = static_cast<int>(i % 7);
        v[i] = r == 0 ? std::nanf("") : (r == 1 ? kInfinity : (r == 2 ? -kInfinity : u(rng)));
    }
    sc.volume = Volume::fromFloat(g16, v);
    expectFiniteEverywhere(sc, &sphere, 0.5f, 12, "nan/inf voxels");

    for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] = (i % 2 != 0) ? 3.0e38f : -3.0e38f;
    }
    sc.volume = Volume::fromFloat(g16, v);
    expectFiniteEverywhere(sc, &sphere, 0.5f, 12, "extreme values");

    sc.volume = synthetic::makeSphere(synthetic::centredGeometry(ivec3(16, 16, 1)), dvec3(0.0), 5.0,
                                      300.0f, -100.0f, 1.0);
    expectFiniteEverywhere(sc, &sphere, 0.5f, 12, "one slice");

    sc.volume =
        synthetic::makeSphere(synthetic::centredGeometry(ivec3(16, 16, 8), dvec3(0.5, 0.5, 10.0)),
                              dvec3(0.0), 5.0, 300.0f, -100.0f, 1.0);
    expectFiniteEverywhere(sc, &zero, 0.3f, 12, "anisotropic 1:20, zero-size shape");

    // Eye inside the volume and inside the shape (perspective).
    sc.volume = synthetic::makeSphere(g16, dvec3(0.0), 5.0, 300.0f, -100.0f, 1.0);
    sc.camera = Camera{};
    sc.camera.eyeMm = dvec3(1.0, 0.5, 1.0);
    sc.camera.targetMm = dvec3(1.0, 10.0, 1.0);
    expectFiniteEverywhere(sc, &sphere, 0.5f, 12, "eye inside");
    // Eye exactly on a box face.
    const FocalShape box(Pose{dvec3(0.0), {1, 0, 0, 0}, dvec3(8.0)}, Box{});
    sc.camera.eyeMm = dvec3(0.0, -4.0, 0.0);
    sc.camera.targetMm = dvec3(0.0, 4.0, 0.0);
    expectFiniteEverywhere(sc, &box, 0.5f, 12, "eye on a face");
    // Rays exactly in voxel-face planes: orthographic, pixel centres at integer world x / z.
    sc.camera = test::orthoCamera(dvec3(0, 1, 0), 16.0);
    expectFiniteEverywhere(sc, &box, 0.5f, 16, "rays in face planes");
    // h = 1e-4 voxel on a tiny volume.
    Scene tiny = sc;
    tiny.volume = synthetic::makeSphere(synthetic::centredGeometry(ivec3(6, 6, 6)), dvec3(0.0), 2.0,
                                        300.0f, -100.0f, 1.0);
    tiny.camera = test::orthoCamera(dvec3(0.3, 1, 0.2), 8.0);
    expectFiniteEverywhere(tiny, &sphere, 1e-4f, 4, "h = 1e-4 voxel");
}

}  // namespace
}  // namespace focal
