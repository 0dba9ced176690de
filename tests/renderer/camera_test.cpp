// Camera tests: rays through pixel centres (|d| = 1, t from eye / near plane), project() as the
// inverse of generateRay, the orbit/dolly/zoom/pan helpers and the anchor / fit placements.
// METHOD §1. Tolerances: 1e-9 in double, 1e-5 for float rays built from the same double frame.
#include "renderer/core/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace focal {
namespace {

constexpr double kPi = std::numbers::pi;

Camera obliqueCamera(Projection p) {
    Camera c;
    c.projection = p;
    c.eyeMm = dvec3(120.0, -340.0, 85.0);
    c.targetMm = dvec3(10.0, 5.0, -20.0);
    c.up = dvec3(0.1, 0.0, 1.0);
    c.fovYDeg = 35.0;
    c.orthoHeightMm = 180.0;
    c.nearMm = 12.5;
    return c;
}

double angleBetween(const dvec3& a, const dvec3& b) {
    return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0));
}

TEST(Camera, CentreRayIsTheViewDirection) {
    const Camera c = obliqueCamera(Projection::Perspective);
    // 5 x 3: pixel (2, 1) is the centre pixel.
    const DRay r = c.generateRay(2.0, 1.0, 5, 3);
    EXPECT_NEAR(glm::length(r.origin - c.eyeMm), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(r.direction - c.viewDirection()), 0.0, 1e-12);
}

TEST(Camera, PerspectiveEdgesSpanTheFieldOfView) {
    const Camera c = obliqueCamera(Projection::Perspective);
    const int w = 64;
    const int h = 48;
    // Pixel position -0.5 is the image edge: top and bottom edge rays of the middle column span
    // fovY; left and right edges span the horizontal angle 2 atan(tan(fovY/2) * w / h).
    const DRay top = c.generateRay(31.5, -0.5, w, h);
    const DRay bottom = c.generateRay(31.5, h - 0.5, w, h);
    EXPECT_NEAR(angleBetween(top.direction, bottom.direction), c.fovYDeg * kPi / 180.0, 1e-9);
    const DRay left = c.generateRay(-0.5, 23.5, w, h);
    const DRay right = c.generateRay(w - 0.5, 23.5, w, h);
    const double fovX = 2.0 * std::atan(std::tan(0.5 * c.fovYDeg * kPi / 180.0) * w / h);
    EXPECT_NEAR(angleBetween(left.direction, right.direction), fovX, 1e-9);
    // Row 0 is the top: its ray points more along up than the bottom row's.
    const dvec3 up = glm::normalize(c.up - glm::dot(c.up, c.viewDirection()) * c.viewDirection());
    EXPECT_GT(glm::dot(top.direction, up), glm::dot(bottom.direction, up));
    // Column 0 is the left: its ray points against the right vector.
    const dvec3 rightV = glm::cross(c.viewDirection(), up);
    EXPECT_LT(glm::dot(left.direction, rightV), glm::dot(right.direction, rightV));
}

TEST(Camera, DirectionsAreUnitAndFloatMatchesDouble) {
    for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
        const Camera c = obliqueCamera(p);
        for (int y = 0; y < 7; ++y) {
            for (int x = 0; x < 9; ++x) {
                const DRay d = c.generateRay(static_cast<double>(x), static_cast<double>(y), 9, 7);
                const Ray f = c.generateRay(x, y, 9, 7);
                const Ray g = c.generateRay(static_cast<float>(x), static_cast<float>(y), 9, 7);
                EXPECT_NEAR(glm::length(d.direction), 1.0, 1e-12);
                EXPECT_NEAR(glm::length(f.direction), 1.0f, 1e-6f);
                EXPECT_NEAR(glm::length(dvec3(f.origin) - d.origin), 0.0, 1e-4);
                EXPECT_NEAR(glm::length(dvec3(f.direction) - d.direction), 0.0, 1e-6);
                EXPECT_EQ(f.origin, g.origin);
                EXPECT_EQ(f.direction, g.direction);
            }
        }
    }
}

TEST(Camera, OrthographicRaysAreParallelAndStartOnTheNearPlane) {
    const Camera c = obliqueCamera(Projection::Orthographic);
    const int w = 40;
    const int h = 20;
    const dvec3 f = c.viewDirection();
    const DRay a = c.generateRay(0.0, 0.0, w, h);
    const DRay b = c.generateRay(1.0, 0.0, w, h);
    const DRay d = c.generateRay(0.0, 1.0, w, h);
    EXPECT_NEAR(glm::length(a.direction - f), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(b.direction - f), 0.0, 1e-12);
    // Origins on the plane eye + near * f (so t is measured from the near plane).
    EXPECT_NEAR(glm::dot(a.origin - c.eyeMm, f), c.nearMm, 1e-9);
    EXPECT_NEAR(glm::dot(b.origin - c.eyeMm, f), c.nearMm, 1e-9);
    // Pixel pitch = orthoHeight / height in both directions (square pixels).
    EXPECT_NEAR(glm::length(b.origin - a.origin), c.orthoHeightMm / h, 1e-9);
    EXPECT_NEAR(glm::length(d.origin - a.origin), c.orthoHeightMm / h, 1e-9);
}

TEST(Camera, ProjectInvertsGenerateRay) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
        const Camera c = obliqueCamera(p);
        const int w = 320;
        const int h = 200;
        for (int i = 0; i < 200; ++i) {
            const double px = u(rng) * (w - 1);
            const double py = u(rng) * (h - 1);
            const double t = 10.0 + 500.0 * u(rng);
            const DRay r = c.generateRay(px, py, w, h);
            const ProjectedPoint q = project(c, r.at(t), w, h);
            ASSERT_TRUE(q.inFront);
            EXPECT_NEAR(q.pixel.x, px + 0.5, 1e-7);
            EXPECT_NEAR(q.pixel.y, py + 0.5, 1e-7);
            EXPECT_NEAR(q.tMm, t, 1e-7);
        }
    }
    // A point behind a perspective eye is flagged.
    const Camera c = obliqueCamera(Projection::Perspective);
    EXPECT_FALSE(project(c, c.eyeMm - 10.0 * c.viewDirection(), 10, 10).inFront);
}

TEST(Camera, OrbitKeepsTargetAndDistance) {
    const Camera c = obliqueCamera(Projection::Perspective);
    const Camera o = orbit(c, 0.7, -0.3);
    EXPECT_EQ(o.targetMm, c.targetMm);
    EXPECT_NEAR(o.distanceMm(), c.distanceMm(), 1e-9);
    EXPECT_GT(glm::length(o.eyeMm - c.eyeMm), 1.0);
    // A full turn of yaw is the identity; yaw and its inverse cancel.
    const Camera full = orbit(c, 2.0 * kPi, 0.0);
    EXPECT_NEAR(glm::length(full.eyeMm - c.eyeMm), 0.0, 1e-9);
    const Camera back = orbit(orbit(c, 0.4, 0.2), -0.4, 0.0);
    const Camera pitched = orbit(c, 0.0, 0.2);
    EXPECT_NEAR(glm::length(back.eyeMm - pitched.eyeMm), 0.0, 1e-9);
    // Yaw about up keeps the elevation (the component along up).
    const dvec3 up = glm::normalize(c.up);
    EXPECT_NEAR(glm::dot(o.eyeMm - o.targetMm, up) / o.distanceMm(),
                glm::dot(orbit(c, 0.0, -0.3).eyeMm - c.targetMm, up) / c.distanceMm(), 1e-9);
}

TEST(Camera, OrbitPitchIsClampedShortOfThePole) {
    const Camera c = obliqueCamera(Projection::Perspective);
    const Camera o = orbit(c, 0.0, 10.0);
    const double angleToUp = angleBetween(o.eyeMm - o.targetMm, c.up);
    EXPECT_GE(angleToUp, 0.5 * kPi / 180.0 - 1e-9);
    EXPECT_LT(angleToUp, 1.0 * kPi / 180.0);
    EXPECT_FALSE(o.validate().has_value());
}

TEST(Camera, DollyZoomAndPan) {
    const Camera c = obliqueCamera(Projection::Perspective);
    const Camera d = dolly(c, 0.5);
    EXPECT_NEAR(d.distanceMm(), 0.5 * c.distanceMm(), 1e-9);
    EXPECT_NEAR(glm::length(d.viewDirection() - c.viewDirection()), 0.0, 1e-12);
    EXPECT_NEAR(zoom(c, 1.5).fovYDeg, c.fovYDeg / 1.5, 1e-12);
    const Camera co = obliqueCamera(Projection::Orthographic);
    EXPECT_NEAR(zoom(co, 2.0).orthoHeightMm, co.orthoHeightMm / 2.0, 1e-12);
    EXPECT_NEAR(dolly(co, 2.0).orthoHeightMm, co.orthoHeightMm * 2.0, 1e-12);
    // Pan: the old target moves by exactly (dx, dy) pixels on screen.
    for (const Camera& cam : {c, co}) {
        const int w = 300;
        const int h = 200;
        const Camera p = pan(cam, 17.0, -9.0, w, h);
        const ProjectedPoint q = project(p, cam.targetMm, w, h);
        EXPECT_NEAR(q.pixel.x, 0.5 * w + 17.0, 1e-7);
        EXPECT_NEAR(q.pixel.y, 0.5 * h - 9.0, 1e-7);
        EXPECT_NEAR(glm::length(p.viewDirection() - cam.viewDirection()), 0.0, 1e-12);
    }
}

TEST(Camera, AnchorCameraMatchesTheVtkParityFrame) {
    const dvec3 centre(3.0, -7.0, 11.0);
    const double r = 250.0;
    const Camera c = anchorCamera(centre, r);
    EXPECT_EQ(c.projection, Projection::Perspective);
    EXPECT_NEAR(c.fovYDeg, 20.0, 1e-12);
    EXPECT_EQ(c.targetMm, centre);
    EXPECT_NEAR(c.distanceMm(), r / std::sin(15.0 * kPi / 180.0) * 1.02, 1e-9);
    const double a = 30.0 * kPi / 180.0;
    const double e = 20.0 * kPi / 180.0;
    const dvec3 dir(std::sin(a) * std::cos(e), -std::cos(a) * std::cos(e), std::sin(e));
    EXPECT_NEAR(glm::length(glm::normalize(c.eyeMm - centre) - dir), 0.0, 1e-12);
    EXPECT_EQ(c.up, dvec3(0.0, 0.0, 1.0));
}

TEST(Camera, FitCameraHoldsTheSphere) {
    const dvec3 centre(1.0, 2.0, 3.0);
    const double r = 100.0;
    for (double aspect : {0.5, 1.0, 2.0}) {
        const Camera c = fitCamera(obliqueCamera(Projection::Perspective), centre, r, aspect, 1.1);
        const double halfY = 0.5 * c.fovYDeg * kPi / 180.0;
        const double halfX = std::atan(std::tan(halfY) * aspect);
        EXPECT_NEAR(c.distanceMm() * std::sin(std::min(halfX, halfY)), 1.1 * r, 1e-9);
        EXPECT_EQ(c.targetMm, centre);
        const Camera o = fitCamera(obliqueCamera(Projection::Orthographic), centre, r, aspect, 1.1);
        EXPECT_NEAR(std::min(o.orthoHeightMm, o.orthoHeightMm * aspect), 2.2 * r, 1e-9);
    }
}

TEST(Camera, PlaceCameraExplicitIsRelativeToTheCentre) {
    Camera rel = obliqueCamera(Projection::Perspective);
    const dvec3 centre(50.0, 60.0, 70.0);
    const Camera c = placeCamera(CameraPlacement::Explicit, rel, centre, 10.0, 1.0);
    EXPECT_EQ(c.eyeMm, rel.eyeMm + centre);
    EXPECT_EQ(c.targetMm, rel.targetMm + centre);
    const Camera a = placeCamera(CameraPlacement::Anchor, rel, centre, 10.0, 1.0);
    EXPECT_NEAR(a.fovYDeg, 20.0, 1e-12);
}

TEST(Camera, ValidateNamesTheProblem) {
    Camera c;
    EXPECT_FALSE(c.validate().has_value());
    c.targetMm = c.eyeMm;
    EXPECT_TRUE(c.validate().has_value());
    c = Camera{};
    c.up = c.targetMm - c.eyeMm;
    ASSERT_TRUE(c.validate().has_value());
    EXPECT_NE(c.validate()->find("parallel"), std::string::npos);
    c = Camera{};
    c.fovYDeg = 180.0;
    EXPECT_TRUE(c.validate().has_value());
    c = Camera{};
    c.eyeMm.x = std::nan("");
    EXPECT_TRUE(c.validate().has_value());
}

TEST(Camera, EnumNamesRoundTrip) {
    for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
        EXPECT_EQ(projectionFromString(toString(p)), p);
    }
    for (CameraPlacement p :
         {CameraPlacement::Explicit, CameraPlacement::Anchor, CameraPlacement::Fit}) {
        EXPECT_EQ(cameraPlacementFromString(toString(p)), p);
    }
    EXPECT_FALSE(projectionFromString("fisheye").has_value());
}

}  // namespace
}  // namespace focal
