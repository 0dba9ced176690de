// Framing the focal shape: frameFocalShape puts the shape's screen bound at
// 80 +- 5 % of the image for every shape, random poses and both projections, keeping the view.
// METHOD §6. The sphere's footprint is also measured independently, by intersecting every pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "renderer/core/camera.h"
#include "renderer/focal/focal_framing.h"
#include "renderer/focal/focal_shape.h"

namespace focal {
namespace {

struct NamedParams {
    const char* name;
    ShapeParams params;
};

std::vector<NamedParams> shapes(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> opening(30.0, 180.0);
    return {{"sphere", Sphere{}},
            {"ellipsoid", Ellipsoid{}},
            {"box", Box{}},
            {"cylinder", Cylinder{}},
            {"wedge-sector", Wedge{opening(rng), WedgeProfile::Sector}},
            {"wedge-prism", Wedge{opening(rng), WedgeProfile::Prism}}};
}

dvec3 randomUnit(std::mt19937_64& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    for (;;) {
        const dvec3 v(n(rng), n(rng), n(rng));
        if (glm::length(v) > 1e-3) {
            return glm::normalize(v);
        }
    }
}

Pose randomPose(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> centre(-60.0, 60.0);
    std::uniform_real_distribution<double> size(4.0, 90.0);
    std::uniform_real_distribution<double> angle(-180.0, 180.0);
    Pose p;
    p.centreMm = dvec3(centre(rng), centre(rng), centre(rng));
    p.sizeMm = dvec3(size(rng), size(rng), size(rng));
    p.rotation = rotationFromEulerDeg(dvec3(angle(rng), angle(rng), angle(rng)));
    return p;
}

// A camera anywhere (eye inside the shape included) looking in a random direction.
Camera randomCamera(std::mt19937_64& rng, Projection projection) {
    std::uniform_real_distribution<double> pos(-300.0, 300.0);
    std::uniform_real_distribution<double> fov(10.0, 70.0);
    std::uniform_real_distribution<double> height(20.0, 400.0);
    Camera c;
    c.projection = projection;
    c.eyeMm = dvec3(pos(rng), pos(rng), pos(rng));
    c.targetMm =
        c.eyeMm + randomUnit(rng) * std::uniform_real_distribution<double>(1.0, 500.0)(rng);
    do {
        c.up = randomUnit(rng);
    } while (std::abs(glm::dot(c.up, c.viewDirection())) > 0.95);
    c.fovYDeg = fov(rng);
    c.orthoHeightMm = height(rng);
    c.nearMm = std::uniform_real_distribution<double>(-50.0, 50.0)(rng);
    return c;
}

double boundFraction(const FocalShape& s, const Camera& c, int w, int h) {
    const PixelRect r = s.screenBounds(c, w, h);
    return std::max(static_cast<double>(r.width()) / w, static_cast<double>(r.height()) / h);
}

TEST(CameraFraming, BoundIsEightyPercentForEveryShapeAndProjection) {
    std::mt19937_64 rng(5005);
    const int sizes[3][2] = {{96, 64}, {64, 96}, {128, 128}};
    int cases = 0;
    for (const NamedParams& s : shapes(rng)) {
        for (const Projection proj : {Projection::Perspective, Projection::Orthographic}) {
            for (int i = 0; i < 30; ++i) {
                const FocalShape shape(randomPose(rng), s.params);
                ASSERT_FALSE(shape.isEmpty());
                const Camera cam = randomCamera(rng, proj);
                const int w = sizes[i % 3][0];
                const int h = sizes[i % 3][1];
                const Camera framed = frameFocalShape(cam, shape, w, h);
                const std::string where = std::string(s.name) + " " + std::string(toString(proj)) +
                                          " case " + std::to_string(i);
                ASSERT_FALSE(framed.validate().has_value()) << where;
                const double f = boundFraction(shape, framed, w, h);
                EXPECT_GE(f, 0.75) << where;
                EXPECT_LE(f, 0.85) << where;
                // The view is kept: direction, up, projection and fov; the target is the centre.
                EXPECT_GT(glm::dot(framed.viewDirection(), cam.viewDirection()), 1.0 - 1e-12)
                    << where;
                EXPECT_EQ(framed.up, cam.up) << where;
                EXPECT_EQ(framed.projection, cam.projection) << where;
                EXPECT_EQ(framed.fovYDeg, cam.fovYDeg) << where;
                EXPECT_LT(glm::length(framed.targetMm - shape.pose().centreMm), 1e-9) << where;
                // The whole shape lies in front of the eye / near plane: the centre ray enters it
                // at t > 0 rather than starting inside it.
                const auto centreHit =
                    shape.intersect(framed.generateRay(0.5 * w - 0.5, 0.5 * h - 0.5, w, h));
                if (centreHit) {
                    EXPECT_GT(centreHit->t0, 0.0) << where;
                }
                EXPECT_FALSE(shape.contains(framed.eyeMm)) << where;
                ++cases;
            }
        }
    }
    EXPECT_EQ(cases, 6 * 2 * 30);
}

// The sphere's bound is tight, so its real footprint — the pixels whose ray meets it, found by
// intersecting every pixel — spans 80 % too, up to the bound's pixel of slack on each side.
TEST(CameraFraming, SphereFootprintSpansEightyPercent) {
    std::mt19937_64 rng(77);
    for (const Projection proj : {Projection::Perspective, Projection::Orthographic}) {
        for (int i = 0; i < 6; ++i) {
            Pose pose = randomPose(rng);
            const FocalShape sphere(pose, Sphere{});
            const Camera cam = randomCamera(rng, proj);
            const int w = i % 2 == 0 ? 96 : 64;
            const int h = i % 2 == 0 ? 64 : 96;
            const Camera framed = frameFocalShape(cam, sphere, w, h);
            const CameraFrame cf = cameraFrame(framed, w, h);
            int x0 = w, x1 = -1, y0 = h, y1 = -1;
            for (int y = 0; y < h; ++y) {
                for (int x = 0; x < w; ++x) {
                    if (sphere.intersect(cf.rayD(x, y))) {
                        x0 = std::min(x0, x);
                        x1 = std::max(x1, x);
                        y0 = std::min(y0, y);
                        y1 = std::max(y1, y);
                    }
                }
            }
            ASSERT_GE(x1, x0);
            const double f = std::max(static_cast<double>(x1 - x0 + 1) / w,
                                      static_cast<double>(y1 - y0 + 1) / h);
            const double slack = 3.0 / std::min(w, h);
            EXPECT_GE(f, 0.75 - slack) << toString(proj) << " " << i;
            EXPECT_LE(f, 0.85) << toString(proj) << " " << i;
            // Centred: the footprint's middle is within a pixel and a half of the image centre.
            EXPECT_NEAR(0.5 * (x0 + x1 + 1), 0.5 * w, 1.5) << toString(proj) << " " << i;
            EXPECT_NEAR(0.5 * (y0 + y1 + 1), 0.5 * h, 1.5) << toString(proj) << " " << i;
        }
    }
}

TEST(CameraFraming, OtherFractionsAndLeftAloneCases) {
    const FocalShape box(Pose{dvec3(10.0, -5.0, 3.0), rotationFromEulerDeg(dvec3(20, 30, 40)),
                              dvec3(30.0, 20.0, 10.0)},
                         Box{});
    Camera cam;
    for (const double target : {0.3, 0.5, 0.95}) {
        const double f = boundFraction(box, frameFocalShape(cam, box, 200, 150, target), 200, 150);
        EXPECT_NEAR(f, target, 0.02) << target;
    }
    // An empty shape, an unusable camera, no image or a bad fraction: the camera is unchanged.
    const FocalShape empty(Pose{dvec3(0.0), {1, 0, 0, 0}, dvec3(0.0)}, Sphere{});
    EXPECT_EQ(frameFocalShape(cam, empty, 64, 64).eyeMm, cam.eyeMm);
    Camera bad = cam;
    bad.targetMm = bad.eyeMm;
    EXPECT_EQ(frameFocalShape(bad, box, 64, 64).targetMm, bad.targetMm);
    EXPECT_EQ(frameFocalShape(cam, box, 0, 64).eyeMm, cam.eyeMm);
    EXPECT_EQ(frameFocalShape(cam, box, 64, 64, 0.0).eyeMm, cam.eyeMm);
    EXPECT_EQ(frameFocalShape(cam, box, 64, 64, 1.5).eyeMm, cam.eyeMm);
    // Framing twice changes nothing that matters: the same bound.
    const Camera once = frameFocalShape(cam, box, 64, 64);
    const Camera twice = frameFocalShape(once, box, 64, 64);
    EXPECT_EQ(box.screenBounds(once, 64, 64).width(), box.screenBounds(twice, 64, 64).width());
    EXPECT_EQ(box.screenBounds(once, 64, 64).height(), box.screenBounds(twice, 64, 64).height());
}

}  // namespace
}  // namespace focal
