// Focal shapes (METHOD §6): exact intervals against brute-force containment on seeded random
// rays, degenerate rays (parallel, grazing, on a face, inside), zero/huge sizes, rotations,
// Euler round trips and conservative screen bounds. Tolerances are relative to the shape size.
#include "renderer/focal/focal_shape.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace focal {
namespace {

struct NamedShape {
    std::string name;
    ShapeParams params;
};

std::vector<NamedShape> allShapes() {
    return {{"sphere", Sphere{}},
            {"ellipsoid", Ellipsoid{}},
            {"box", Box{}},
            {"cylinder", Cylinder{}},
            {"wedge120", Wedge{120.0, WedgeProfile::Sector}},
            {"wedge180", Wedge{180.0, WedgeProfile::Sector}},
            {"wedge30", Wedge{30.0, WedgeProfile::Sector}},
            {"prism70", Wedge{70.0, WedgeProfile::Prism}},
            {"prism150", Wedge{150.0, WedgeProfile::Prism}}};
}

dvec3 randomUnit(std::mt19937_64& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    for (;;) {
        const dvec3 v(n(rng), n(rng), n(rng));
        const double l = glm::length(v);
        if (l > 1e-6) {
            return v / l;
        }
    }
}

Pose randomPose(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Pose p;
    p.centreMm = dvec3(40.0 * u(rng), 40.0 * u(rng), 40.0 * u(rng));
    p.sizeMm = dvec3(10.0 + 30.0 * (u(rng) + 1.0), 5.0 + 30.0 * (u(rng) + 1.0),
                     8.0 + 30.0 * (u(rng) + 1.0));
    p.rotation = glm::angleAxis(3.0 * u(rng), randomUnit(rng));
    return p;
}

bool finiteInterval(const DInterval& i) {
    return std::isfinite(i.t0) && std::isfinite(i.t1);
}

// Intervals vs point sampling with contains(): inside the interval every sample is contained,
// outside none is; the interval's ends are the boundary (just inside / just outside).
TEST(FocalShape, IntervalsMatchBruteForceContainment) {
    std::mt19937_64 rng(20261213);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const NamedShape& s : allShapes()) {
        for (int poseIndex = 0; poseIndex < 3; ++poseIndex) {
            const FocalShape shape(randomPose(rng), s.params);
            ASSERT_FALSE(shape.isEmpty()) << s.name;
            const double scale = glm::length(shape.pose().sizeMm);
            const double tol = 1e-9 * scale;
            const double delta = 1e-6 * scale;
            int hits = 0;
            int eyeInside = 0;
            constexpr int kRays = 2000;
            constexpr int kSamples = 150;
            for (int r = 0; r < kRays; ++r) {
                DRay ray;
                // Half the rays aim near the centre so that many hit; eyes from inside to 2x out.
                ray.origin = shape.pose().centreMm + scale * dvec3(u(rng), u(rng), u(rng));
                for (int tries = 0; r % 4 == 0 && tries < 200 && !shape.contains(ray.origin);
                     ++tries) {
                    ray.origin =
                        shape.pose().centreMm + 0.5 * scale * dvec3(u(rng), u(rng), u(rng));
                }
                const dvec3 aim =
                    shape.pose().centreMm + 0.15 * scale * dvec3(u(rng), u(rng), u(rng));
                ray.direction = r % 2 == 0 ? randomUnit(rng)
                                           : safeNormalize(aim - ray.origin, dvec3(1.0, 0.0, 0.0));
                const auto hit = shape.intersect(ray);
                const double tMax = 3.0 * scale;
                if (hit) {
                    ++hits;
                    ASSERT_TRUE(finiteInterval(*hit));
                    ASSERT_GE(hit->t0, 0.0);
                    ASSERT_GT(hit->t1, hit->t0);
                    EXPECT_TRUE(shape.contains(ray.at(0.5 * (hit->t0 + hit->t1)))) << s.name;
                    if (hit->t1 - hit->t0 > 4.0 * delta) {
                        EXPECT_TRUE(shape.contains(ray.at(hit->t0 + delta))) << s.name;
                        EXPECT_TRUE(shape.contains(ray.at(hit->t1 - delta))) << s.name;
                    }
                    EXPECT_FALSE(shape.contains(ray.at(hit->t1 + delta))) << s.name;
                    if (hit->t0 > 0.0) {
                        EXPECT_FALSE(shape.contains(ray.at(hit->t0 - delta))) << s.name;
                    } else {
                        ++eyeInside;
                        EXPECT_TRUE(shape.contains(ray.origin)) << s.name;
                    }
                }
                for (int k = 0; k < kSamples; ++k) {
                    const double t = tMax * (k + 0.5) / kSamples;
                    const bool inside = shape.contains(ray.at(t));
                    const bool inInterval = hit && t > hit->t0 + tol && t < hit->t1 - tol;
                    const bool nearEnd =
                        hit && (std::abs(t - hit->t0) <= tol || std::abs(t - hit->t1) <= tol);
                    if (!nearEnd) {
                        ASSERT_EQ(inside, inInterval)
                            << s.name << " pose " << poseIndex << " ray " << r << " t " << t;
                    }
                }
            }
            // The test exercises hits, misses and eyes inside for every shape.
            EXPECT_GT(hits, kRays / 10) << s.name;
            EXPECT_LT(hits, kRays) << s.name;
            EXPECT_GT(eyeInside, kRays / 10) << s.name;
        }
    }
}

Pose axisPose(dvec3 size) {
    Pose p;
    p.sizeMm = size;
    return p;
}

void expectInterval(const std::optional<DInterval>& i, double t0, double t1) {
    ASSERT_TRUE(i.has_value());
    EXPECT_NEAR(i->t0, t0, 1e-9);
    EXPECT_NEAR(i->t1, t1, 1e-9);
}

TEST(FocalShape, BoxDegenerateRays) {
    const FocalShape box(axisPose(dvec3(20.0)), Box{});
    const dvec3 x(1.0, 0.0, 0.0);
    // Parallel to two faces, inside the slabs.
    expectInterval(box.intersect(DRay{dvec3(-30.0, 3.0, 5.0), x}), 20.0, 40.0);
    // In the plane of a face (closed shape: the face counts), and just outside it.
    expectInterval(box.intersect(DRay{dvec3(-30.0, 3.0, 10.0), x}), 20.0, 40.0);
    EXPECT_FALSE(box.intersect(DRay{dvec3(-30.0, 3.0, 10.0 + 1e-9), x}).has_value());
    // Along an edge.
    expectInterval(box.intersect(DRay{dvec3(-30.0, 10.0, 10.0), x}), 20.0, 40.0);
    // Through a corner only: zero length, no hit.
    const dvec3 diag = glm::normalize(dvec3(1.0, -1.0, 0.0));
    EXPECT_FALSE(box.intersect(DRay{dvec3(0.0, 20.0, 10.0), diag}).has_value());
    // Eye exactly on a face, looking in and out.
    expectInterval(box.intersect(DRay{dvec3(-10.0, 0.0, 0.0), x}), 0.0, 20.0);
    EXPECT_FALSE(box.intersect(DRay{dvec3(-10.0, 0.0, 0.0), -x}).has_value());
    // Eye inside.
    expectInterval(box.intersect(DRay{dvec3(0.0, 0.0, 0.0), x}), 0.0, 10.0);
    // Shape behind the eye.
    EXPECT_FALSE(box.intersect(DRay{dvec3(30.0, 0.0, 0.0), x}).has_value());
    // Nearly parallel direction: finite, correct within rounding.
    const auto nearly =
        box.intersect(DRay{dvec3(-30.0, 0.0, 0.0), glm::normalize(dvec3(1.0, 1e-300, 0.0))});
    expectInterval(nearly, 20.0, 40.0);
}

TEST(FocalShape, CurvedShapesDegenerateRays) {
    const dvec3 x(1.0, 0.0, 0.0);
    const dvec3 z(0.0, 0.0, 1.0);
    const FocalShape sphere(axisPose(dvec3(20.0, 99.0, 99.0)), Sphere{});  // diameter = size.x
    expectInterval(sphere.intersect(DRay{dvec3(-30.0, 0.0, 0.0), x}), 20.0, 40.0);
    expectInterval(sphere.intersect(DRay{dvec3(0.0, 0.0, 0.0), x}), 0.0, 10.0);
    expectInterval(sphere.intersect(DRay{dvec3(-10.0, 0.0, 0.0), x}), 0.0, 20.0);  // on surface
    EXPECT_FALSE(sphere.intersect(DRay{dvec3(10.0, 0.0, 0.0), x}).has_value());    // leaving
    // Tangent: zero or rounding-size length, never NaN.
    const auto tangent = sphere.intersect(DRay{dvec3(-30.0, 10.0, 0.0), x});
    if (tangent) {
        EXPECT_TRUE(finiteInterval(*tangent));
        EXPECT_LT(tangent->t1 - tangent->t0, 1e-4);
    }
    EXPECT_FALSE(sphere.intersect(DRay{dvec3(-30.0, 10.0 + 1e-7, 0.0), x}).has_value());

    const FocalShape cylinder(axisPose(dvec3(20.0, 10.0, 40.0)), Cylinder{});
    // Along the axis (parallel to the side), inside and outside the section.
    expectInterval(cylinder.intersect(DRay{dvec3(0.0, 0.0, -50.0), z}), 30.0, 70.0);
    expectInterval(cylinder.intersect(DRay{dvec3(9.0, 0.0, -50.0), z}), 30.0, 70.0);
    EXPECT_FALSE(cylinder.intersect(DRay{dvec3(11.0, 0.0, -50.0), z}).has_value());
    EXPECT_FALSE(cylinder.intersect(DRay{dvec3(0.0, 5.5, -50.0), z}).has_value());
    // Across, parallel to the caps, and in a cap plane.
    expectInterval(cylinder.intersect(DRay{dvec3(-30.0, 0.0, 7.0), x}), 20.0, 40.0);
    expectInterval(cylinder.intersect(DRay{dvec3(-30.0, 0.0, 20.0), x}), 20.0, 40.0);
    EXPECT_FALSE(cylinder.intersect(DRay{dvec3(-30.0, 0.0, 20.0 + 1e-9), x}).has_value());

    const FocalShape wedge(axisPose(dvec3(20.0, 20.0, 20.0)), Wedge{90.0, WedgeProfile::Sector});
    // Along the apex edge (in both side planes) and along one side face.
    expectInterval(wedge.intersect(DRay{dvec3(0.0, 0.0, -30.0), z}), 20.0, 40.0);
    // Along a side face (in its plane up to the last bit of cos 45 deg): a miss or [0, 10].
    const dvec3 side = glm::normalize(dvec3(1.0, 1.0, 0.0));
    const auto onFace = wedge.intersect(DRay{dvec3(0.0, 0.0, 0.0), side});
    if (onFace) {
        EXPECT_NEAR(onFace->t0, 0.0, 1e-9);
        EXPECT_NEAR(onFace->t1, 10.0, 1e-9);
    }
    const dvec3 justInside = glm::normalize(dvec3(1.0, 1.0 - 1e-9, 0.0));
    expectInterval(wedge.intersect(DRay{dvec3(0.0, 0.0, 0.0), justInside}), 0.0, 10.0);
    // Through the apex from behind: enters at the apex, leaves through the arc.
    expectInterval(wedge.intersect(DRay{dvec3(-30.0, 0.0, 0.0), x}), 30.0, 40.0);
    // Across the open side: misses.
    EXPECT_FALSE(wedge.intersect(DRay{dvec3(-5.0, -30.0, 0.0), dvec3(0.0, 1.0, 0.0)}).has_value());

    const FocalShape prism(axisPose(dvec3(20.0, 20.0, 20.0)), Wedge{90.0, WedgeProfile::Prism});
    // The chord of the 90 degree prism is the plane x = cos 45 deg (unit frame), x = 7.07 mm.
    const auto chord = prism.intersect(DRay{dvec3(-30.0, 0.0, 0.0), x});
    expectInterval(chord, 30.0, 30.0 + 10.0 * std::cos(std::numbers::pi / 4.0));
}

TEST(FocalShape, ZeroInvalidAndHugeSizesNeverGiveNaN) {
    std::mt19937_64 rng(7);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const std::vector<dvec3> emptySizes = {dvec3(0.0),
                                           dvec3(0.0, 10.0, 10.0),
                                           dvec3(10.0, -1.0, 10.0),
                                           dvec3(10.0, nan, 10.0),
                                           dvec3(inf, 10.0, 10.0),
                                           dvec3(10.0, 10.0, 1e-320)};
    for (const NamedShape& s : allShapes()) {
        for (const dvec3& size : emptySizes) {
            const FocalShape shape(axisPose(size), s.params);
            const bool usesOnlyX = s.name == "sphere";
            if (usesOnlyX && size.x > 0.0 && std::isfinite(size.x)) {
                continue;  // a sphere ignores y and z
            }
            EXPECT_TRUE(shape.isEmpty()) << s.name;
            EXPECT_FALSE(shape.contains(dvec3(0.0))) << s.name;
            for (int r = 0; r < 50; ++r) {
                EXPECT_FALSE(shape.intersect(DRay{-20.0 * randomUnit(rng), randomUnit(rng)}))
                    << s.name;
            }
        }
        // Huge shapes: the eye is deep inside; the exit is finite and clamped.
        const FocalShape huge(axisPose(dvec3(1e300)), s.params);
        ASSERT_FALSE(huge.isEmpty());
        for (int r = 0; r < 50; ++r) {
            const auto hit = huge.intersect(DRay{dvec3(1.0, 0.5, 0.25), randomUnit(rng)});
            if (hit) {
                EXPECT_TRUE(finiteInterval(*hit)) << s.name;
                EXPECT_LE(hit->t1, FocalShape::kMaxT);
            }
        }
        // Tiny shapes far away: no NaN, and a hit through the centre for the full shapes.
        const FocalShape tiny(axisPose(dvec3(1e-200)), s.params);
        const auto tinyHit = tiny.intersect(DRay{dvec3(-1e5, 0.0, 1e-201), dvec3(1.0, 0.0, 0.0)});
        if (tinyHit) {
            EXPECT_TRUE(finiteInterval(*tinyHit));
        }
        // Broken rays.
        const FocalShape unit(axisPose(dvec3(10.0)), s.params);
        EXPECT_FALSE(unit.intersect(DRay{dvec3(nan, 0.0, 0.0), dvec3(1.0, 0.0, 0.0)}));
        EXPECT_FALSE(unit.intersect(DRay{dvec3(-20.0, 0.0, 0.0), dvec3(nan, 0.0, 0.0)}));
        EXPECT_FALSE(unit.intersect(DRay{dvec3(-20.0, 0.0, 0.0), dvec3(0.0)}));
        EXPECT_FALSE(unit.intersect(DRay{dvec3(-20.0, 0.0, 0.0), dvec3(inf, 0.0, 0.0)}));
    }
    // A zero opening wedge has no volume; a non-finite pose is empty.
    EXPECT_TRUE(FocalShape(axisPose(dvec3(10.0)), Wedge{0.0, WedgeProfile::Sector}).isEmpty());
    EXPECT_TRUE(FocalShape(axisPose(dvec3(10.0)), Wedge{180.0, WedgeProfile::Prism}).isEmpty());
    Pose badCentre = axisPose(dvec3(10.0));
    badCentre.centreMm.x = nan;
    EXPECT_TRUE(FocalShape(badCentre, Box{}).isEmpty());
}

// A rotated box seen by a ray equals the axis-aligned box seen by the inversely rotated ray.
TEST(FocalShape, RotatedBoxEqualsUnrotatedBoxWithRotatedRay) {
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const NamedShape& s : allShapes()) {
        for (int trial = 0; trial < 200; ++trial) {
            Pose rotated = randomPose(rng);
            Pose aligned = rotated;
            aligned.rotation = glm::dquat(1.0, 0.0, 0.0, 0.0);
            const FocalShape a(rotated, s.params);
            const FocalShape b(aligned, s.params);
            const dvec3 c = rotated.centreMm;
            const DRay ray{c + 60.0 * dvec3(u(rng), u(rng), u(rng)),
                           safeNormalize(c + 10.0 * dvec3(u(rng), u(rng), u(rng)) -
                                             (c + 60.0 * dvec3(u(rng), u(rng), u(rng))),
                                         dvec3(1.0, 0.0, 0.0))};
            const glm::dquat inv = glm::conjugate(rotated.rotation);
            const DRay local{c + inv * (ray.origin - c), inv * ray.direction};
            const auto ha = a.intersect(ray);
            const auto hb = b.intersect(local);
            ASSERT_EQ(ha.has_value(), hb.has_value()) << s.name << " trial " << trial;
            if (ha) {
                EXPECT_NEAR(ha->t0, hb->t0, 1e-9) << s.name;
                EXPECT_NEAR(ha->t1, hb->t1, 1e-9) << s.name;
            }
        }
    }
}

TEST(FocalShape, FloatRayOverloadAgreesWithDouble) {
    std::mt19937_64 rng(5);
    const FocalShape shape(randomPose(rng), Ellipsoid{});
    int hits = 0;
    for (int r = 0; r < 500; ++r) {
        const dvec3 o = shape.pose().centreMm - 80.0 * randomUnit(rng);
        const dvec3 d =
            safeNormalize(shape.pose().centreMm + 10.0 * randomUnit(rng) - o, dvec3(1.0, 0.0, 0.0));
        const Ray fr{vec3(o), vec3(d)};
        const auto hf = shape.intersect(fr);
        const auto hd = shape.intersect(DRay{dvec3(fr.origin), dvec3(fr.direction)});
        ASSERT_EQ(hf.has_value(), hd.has_value());
        if (hf) {
            ++hits;
            EXPECT_NEAR(hf->t0, hd->t0, 1e-4);
            EXPECT_NEAR(hf->t1, hd->t1, 1e-4);
        }
    }
    EXPECT_GT(hits, 100);
}

TEST(FocalShape, EulerDegreesRoundTrip) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> a(-179.0, 179.0);
    std::uniform_real_distribution<double> b(-89.0, 89.0);
    for (int i = 0; i < 200; ++i) {
        const dvec3 deg(a(rng), b(rng), a(rng));
        const dvec3 back = eulerDegFromRotation(rotationFromEulerDeg(deg));
        EXPECT_NEAR(back.x, deg.x, 1e-7);
        EXPECT_NEAR(back.y, deg.y, 1e-7);
        EXPECT_NEAR(back.z, deg.z, 1e-7);
    }
    // Convention: z rotation of 90 deg maps local +x to world +y; x is applied first.
    const glm::dquat q = rotationFromEulerDeg(dvec3(90.0, 0.0, 90.0));
    const dvec3 ex = q * dvec3(1.0, 0.0, 0.0);
    const dvec3 ey = q * dvec3(0.0, 1.0, 0.0);
    EXPECT_NEAR(glm::length(ex - dvec3(0.0, 1.0, 0.0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(ey - dvec3(0.0, 0.0, 1.0)), 0.0, 1e-12);
    // Gimbal lock keeps the rotation.
    const dvec3 lock = eulerDegFromRotation(rotationFromEulerDeg(dvec3(30.0, 90.0, 10.0)));
    const dmat3 m1 = glm::mat3_cast(rotationFromEulerDeg(dvec3(30.0, 90.0, 10.0)));
    const dmat3 m2 = glm::mat3_cast(rotationFromEulerDeg(lock));
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(glm::length(m1[c] - m2[c]), 0.0, 1e-9);
    }
}

TEST(FocalShape, KindNamesRoundTrip) {
    for (const ShapeKind k : {ShapeKind::Sphere, ShapeKind::Ellipsoid, ShapeKind::Box,
                              ShapeKind::Cylinder, ShapeKind::Wedge}) {
        EXPECT_EQ(shapeKindFromString(toString(k)), k);
    }
    EXPECT_FALSE(shapeKindFromString("cone").has_value());
    EXPECT_EQ(wedgeProfileFromString("prism"), WedgeProfile::Prism);
    EXPECT_EQ(FocalShape(Pose{}, Cylinder{}).kind(), ShapeKind::Cylinder);
    EXPECT_EQ(FocalShape(Pose{}, Wedge{60.0, WedgeProfile::Prism}),
              FocalShape(Pose{}, Wedge{60.0, WedgeProfile::Prism}));
    EXPECT_FALSE(FocalShape(Pose{}, Wedge{60.0, WedgeProfile::Prism}) ==
                 FocalShape(Pose{}, Wedge{60.0, WedgeProfile::Sector}));
    EXPECT_FALSE(FocalShape(Pose{}, Box{}) == FocalShape(Pose{}, Ellipsoid{}));
}

TEST(FocalShape, WorldBoundsContainTheShape) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const NamedShape& s : allShapes()) {
        const FocalShape shape(randomPose(rng), s.params);
        const DBox3 b = shape.worldBounds();
        const double scale = glm::length(shape.pose().sizeMm);
        for (int i = 0; i < 4000; ++i) {
            const dvec3 p = shape.pose().centreMm + scale * dvec3(u(rng), u(rng), u(rng));
            if (shape.contains(p)) {
                EXPECT_TRUE(p.x >= b.lo.x && p.y >= b.lo.y && p.z >= b.lo.z && p.x <= b.hi.x &&
                            p.y <= b.hi.y && p.z <= b.hi.z)
                    << s.name;
            }
        }
    }
}

// Every pixel whose ray meets the shape lies in screenBounds; for a sphere the bound is tight.
TEST(FocalShape, ScreenBoundsContainEveryHitPixel) {
    constexpr int kW = 64;
    constexpr int kH = 48;
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const Projection projection : {Projection::Perspective, Projection::Orthographic}) {
        for (const NamedShape& s : allShapes()) {
            for (int trial = 0; trial < 4; ++trial) {
                const FocalShape shape(randomPose(rng), s.params);
                Camera camera;
                camera.projection = projection;
                camera.targetMm = dvec3(10.0 * u(rng), 10.0 * u(rng), 10.0 * u(rng));
                camera.eyeMm = camera.targetMm - 250.0 * randomUnit(rng);
                camera.fovYDeg = 35.0;
                camera.orthoHeightMm = 220.0;
                camera.nearMm = -300.0;
                if (camera.validate()) {
                    continue;
                }
                const PixelRect rect = shape.screenBounds(camera, kW, kH);
                int minX = kW;
                int minY = kH;
                int maxX = -1;
                int maxY = -1;
                for (int py = 0; py < kH; ++py) {
                    for (int px = 0; px < kW; ++px) {
                        const DRay ray = camera.generateRay(static_cast<double>(px),
                                                            static_cast<double>(py), kW, kH);
                        if (shape.intersect(ray)) {
                            EXPECT_TRUE(rect.contains(px, py))
                                << s.name << " pixel " << px << "," << py;
                            minX = std::min(minX, px);
                            maxX = std::max(maxX, px);
                            minY = std::min(minY, py);
                            maxY = std::max(maxY, py);
                        }
                    }
                }
                if (s.name == "sphere" && maxX >= 0) {
                    // Tight up to one pixel per side, where the image does not clip it.
                    EXPECT_LE(minX - rect.x0, 1);
                    EXPECT_LE(rect.x1 - 1 - maxX, 1);
                    EXPECT_LE(minY - rect.y0, 1);
                    EXPECT_LE(rect.y1 - 1 - maxY, 1);
                }
            }
        }
    }
    // Behind a perspective eye: nothing; around the eye: the whole image (conservative).
    Camera camera;  // eye at (0, -500, 0) looking +y
    Pose behind = axisPose(dvec3(20.0));
    behind.centreMm = dvec3(0.0, -600.0, 0.0);
    EXPECT_TRUE(FocalShape(behind, Sphere{}).screenBounds(camera, kW, kH).empty());
    EXPECT_TRUE(FocalShape(behind, Box{}).screenBounds(camera, kW, kH).empty());
    Pose around = axisPose(dvec3(20.0));
    around.centreMm = camera.eyeMm;
    const PixelRect full = FocalShape(around, Cylinder{}).screenBounds(camera, kW, kH);
    EXPECT_EQ(full.width(), kW);
    EXPECT_EQ(full.height(), kH);
    EXPECT_TRUE(FocalShape(axisPose(dvec3(0.0)), Sphere{}).screenBounds(camera, kW, kH).empty());
}

// A sphere's bound is exact up to the one pixel of slack, also when it fills much of the view.
TEST(FocalShape, SphereScreenBoundIsTight) {
    constexpr int kSize = 128;
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int checked = 0;
    for (const Projection projection : {Projection::Perspective, Projection::Orthographic}) {
        for (int trial = 0; trial < 8; ++trial) {
            Pose pose;
            pose.centreMm = dvec3(40.0 * u(rng), 40.0 * u(rng), 40.0 * u(rng));
            pose.sizeMm = dvec3(80.0 + 40.0 * u(rng));
            const FocalShape sphere(pose, Sphere{});
            Camera camera;
            camera.projection = projection;
            camera.eyeMm = dvec3(0.0) - 200.0 * randomUnit(rng);
            camera.fovYDeg = 50.0;
            camera.orthoHeightMm = 260.0;
            camera.nearMm = -300.0;
            if (camera.validate() || glm::length(pose.centreMm - camera.eyeMm) < pose.sizeMm.x) {
                continue;
            }
            const PixelRect rect = sphere.screenBounds(camera, kSize, kSize);
            int minX = kSize;
            int minY = kSize;
            int maxX = -1;
            int maxY = -1;
            for (int py = 0; py < kSize; ++py) {
                for (int px = 0; px < kSize; ++px) {
                    const DRay ray = camera.generateRay(static_cast<double>(px),
                                                        static_cast<double>(py), kSize, kSize);
                    if (sphere.intersect(ray)) {
                        ASSERT_TRUE(rect.contains(px, py));
                        minX = std::min(minX, px);
                        maxX = std::max(maxX, px);
                        minY = std::min(minY, py);
                        maxY = std::max(maxY, py);
                    }
                }
            }
            if (maxX < 0) {
                continue;
            }
            ++checked;
            EXPECT_LE(minX - rect.x0, 1);
            EXPECT_LE(rect.x1 - 1 - maxX, 1);
            EXPECT_LE(minY - rect.y0, 1);
            EXPECT_LE(rect.y1 - 1 - maxY, 1);
        }
    }
    EXPECT_GT(checked, 8);
}

}  // namespace
}  // namespace focal
