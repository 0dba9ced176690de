// Camera controller math (docs/GUI.md): orbit keeps distance and target, standard views look
// from the named patient side, pan keeps the grabbed point under the mouse (checked through
// renderer/core/camera.h's project), zoom is geometric, pitch never reaches the pole.
#include "app/core/orbit_controller.h"

#include <gtest/gtest.h>

#include "renderer/core/camera.h"
#include "renderer/focal/focal_framing.h"
#include "renderer/focal/focal_shape.h"

namespace focal::app {
namespace {

TEST(OrbitController, OrbitKeepsTargetAndDistanceAndAnOrthonormalFrame) {
    OrbitController c;
    c.reset(dvec3(10, -20, 30), 100.0);
    const double d0 = c.pose().distanceMm;
    for (int n = 0; n < 50; ++n) {
        c.orbit(37.0, -23.0);
        EXPECT_NEAR(glm::length(c.pose().eyeMm() - dvec3(10, -20, 30)), d0, 1e-9);
        EXPECT_NEAR(glm::dot(c.pose().forward(), c.pose().up()), 0.0, 1e-12);
        EXPECT_NEAR(glm::length(c.pose().up()), 1.0, 1e-12);
        EXPECT_GT(c.pose().up().z, 0.0);  // never upside down
    }
    EXPECT_LT(c.pose().pitchRad, 1.5708);
}

TEST(OrbitController, StandardViewsLookFromThePatientSide) {
    OrbitController c;
    c.reset(dvec3(0.0), 50.0);
    c.setStandardView(StandardView::Anterior);
    EXPECT_NEAR(c.pose().eyeMm().y, -c.pose().distanceMm, 1e-9);  // LPS: anterior is -y
    EXPECT_NEAR(c.pose().right().x, 1.0, 1e-12);  // facing the patient: their left on the right
    c.setStandardView(StandardView::Left);
    EXPECT_NEAR(c.pose().eyeMm().x, c.pose().distanceMm, 1e-9);
    c.setStandardView(StandardView::Posterior);
    EXPECT_NEAR(c.pose().eyeMm().y, c.pose().distanceMm, 1e-9);
    c.setStandardView(StandardView::Superior);
    EXPECT_GT(c.pose().eyeMm().z, 0.999 * c.pose().distanceMm);
    c.setStandardView(StandardView::Inferior);
    EXPECT_LT(c.pose().eyeMm().z, -0.999 * c.pose().distanceMm);
}

TEST(OrbitController, ResetFramesTheSphere) {
    OrbitController c;
    c.reset(dvec3(1, 2, 3), 80.0);
    const Camera cam = c.pose().toCamera();
    // The sphere's top tangent point projects to the top edge of a square image.
    const dvec3 f = c.pose().forward();
    const double d = c.pose().distanceMm;
    const double halfAngle = c.pose().fovYRad * 0.5;
    const dvec3 tangent =
        c.pose().eyeMm() +
        (d * std::cos(halfAngle)) * (std::cos(halfAngle) * f + std::sin(halfAngle) * c.pose().up());
    const ProjectedPoint p = project(cam, tangent, 400, 400);
    EXPECT_NEAR(p.pixel.y, 0.0, 1e-6);
    EXPECT_NEAR(glm::length(tangent - dvec3(1, 2, 3)), 80.0, 1e-6);
}

TEST(OrbitController, PanKeepsTheGrabbedPointUnderTheMouse) {
    for (bool ortho : {false, true}) {
        OrbitController c;
        c.reset(dvec3(5, 5, 5), 60.0);
        c.orbit(40.0, 25.0);
        c.pose().orthographic = ortho;
        const dvec3 grabbed = c.pose().targetMm;
        const int w = 640, h = 480;
        const ProjectedPoint before = project(c.pose().toCamera(), grabbed, w, h);
        c.pan(40.0, -15.0, double(h));
        const ProjectedPoint after = project(c.pose().toCamera(), grabbed, w, h);
        EXPECT_NEAR(after.pixel.x - before.pixel.x, 40.0, 1e-6) << ortho;
        EXPECT_NEAR(after.pixel.y - before.pixel.y, -15.0, 1e-6) << ortho;
    }
}

TEST(OrbitController, ZoomIsGeometricAndClamped) {
    OrbitController c;
    c.reset(dvec3(0.0), 100.0);
    const double d0 = c.pose().distanceMm;
    c.zoom(3.0);
    EXPECT_NEAR(c.pose().distanceMm, d0 * std::pow(0.9, 3.0), 1e-9);
    c.zoom(-3.0);
    EXPECT_NEAR(c.pose().distanceMm, d0, 1e-9);
    c.zoom(1e4);
    EXPECT_EQ(c.pose().distanceMm, c.limits().minDistanceMm);
}

TEST(OrbitController, CursorProjectionMatchesTheCameraWithinAPixel) {
    // The 3D cursor is drawn at project(camera, cursor); the target of a camera is the image
    // centre, so a cursor at the target is drawn at the centre of the viewport.
    OrbitController c;
    c.reset(dvec3(-7, 3, 11), 40.0);
    c.orbit(120.0, 60.0);
    const ProjectedPoint p = project(c.pose().toCamera(), c.pose().targetMm, 300, 200);
    EXPECT_TRUE(p.inFront);
    EXPECT_NEAR(p.pixel.x, 150.0, 1.0);
    EXPECT_NEAR(p.pixel.y, 100.0, 1.0);
}

// The workbench's "frame focal region": frameFocalShape, then back to an orbit pose, keeps the
// shape's screen bound at 80 +- 5 % of the view and the view direction.
TEST(OrbitController, FramingTheFocalRegionSurvivesTheOrbitPose) {
    for (const bool ortho : {false, true}) {
        OrbitPose pose;
        pose.targetMm = dvec3(0.0);
        pose.distanceMm = 600.0;
        pose.yawRad = 0.4;
        pose.pitchRad = 0.3;
        pose.orthographic = ortho;
        const FocalShape shape(
            Pose{dvec3(30.0, -20.0, 15.0), {1, 0, 0, 0}, dvec3(40.0, 25.0, 30.0)}, Ellipsoid{});
        const OrbitPose framed =
            orbitPoseFromCamera(frameFocalShape(pose.toCamera(), shape, 640, 480));
        const PixelRect r = shape.screenBounds(framed.toCamera(), 640, 480);
        const double fraction = std::max(r.width() / 640.0, r.height() / 480.0);
        EXPECT_NEAR(fraction, 0.8, 0.05) << (ortho ? "orthographic" : "perspective");
        EXPECT_NEAR(glm::dot(framed.forward(), pose.forward()), 1.0, 1e-9);
    }
}

}  // namespace
}  // namespace focal::app
