// Focal region handles in the 3D view (docs/GUI.md): handle positions for every shape, and a
// drag along a handle's screen direction growing that extent by the dragged length in mm.
// Camera through focal::project (METHOD §0-§1), 400 x 300 view of the phantom.
#include <gtest/gtest.h>

#include "app/core/app_state.h"
#include "io/volume_loader.h"

namespace focal::app {
namespace {

AppState state() {
    AppState s;
    LoadedVolume loaded;
    loaded.volume = io::loadVolume("phantom:32x32x16");
    installVolume(s, std::move(loaded));
    return s;
}

TEST(FocalHandles, SixHandlesAtTheHalfExtentsOfEveryShape) {
    for (const ShapeParams& params :
         {ShapeParams(Sphere{}), ShapeParams(Ellipsoid{}), ShapeParams(Box{}),
          ShapeParams(Cylinder{}), ShapeParams(Wedge{})}) {
        Pose pose;
        pose.centreMm = dvec3(1.0, 2.0, 3.0);
        pose.sizeMm = dvec3(10.0, 20.0, 30.0);
        const FocalShape shape(pose, params);
        const auto h = focalHandlePoints(shape);
        const bool sphere = shape.kind() == ShapeKind::Sphere;
        EXPECT_NEAR(h[0].x, 6.0, 1e-12);
        EXPECT_NEAR(h[1].x, -4.0, 1e-12);
        EXPECT_NEAR(h[2].y, sphere ? 7.0 : 12.0, 1e-12);
        EXPECT_NEAR(h[5].z, sphere ? -2.0 : -12.0, 1e-12);
    }
}

TEST(FocalHandles, DraggingAHandleGrowsItsAxisOnly) {
    AppState s = state();
    Pose pose = s.edit.scene.focal.pose();
    pose.sizeMm = dvec3(10.0, 12.0, 14.0);
    s.edit.scene.focal = FocalShape(pose, Box{});
    s.orbit.setStandardView(StandardView::Anterior);  // screen x = patient right-to-left (+x)
    const Camera cam = s.orbit.pose().toCamera();
    const int w = 400, h = 300;
    // The +x handle moves right on screen when +x grows; drag it 20 px outwards.
    const auto before = focalHandlePoints(s.edit.scene.focal);
    const dvec2 c = project(cam, pose.centreMm, w, h).pixel;
    const dvec2 hx = project(cam, before[0], w, h).pixel;
    const dvec2 dir = glm::normalize(hx - c);
    const std::uint64_t v = s.sceneVersion;
    resizeFocalWithHandle(s, 0, 20.0 * dir.x, 20.0 * dir.y, cam, w, h);
    EXPECT_GT(s.sceneVersion, v);
    const Pose after = s.edit.scene.focal.pose();
    const double mmPerPx = 5.0 / glm::length(hx - c);
    EXPECT_NEAR(after.sizeMm.x, 10.0 + 2.0 * 20.0 * mmPerPx, 1e-6);
    EXPECT_EQ(after.sizeMm.y, 12.0);
    EXPECT_EQ(after.sizeMm.z, 14.0);
    EXPECT_EQ(after.centreMm, pose.centreMm);
    // The +y handle points away from an anterior viewer: no screen direction, no change.
    resizeFocalWithHandle(s, 2, 30.0, 30.0, cam, w, h);
    EXPECT_EQ(s.edit.scene.focal.pose().sizeMm.y, 12.0);
    // Shrinking never goes below 0.5 mm.
    resizeFocalWithHandle(s, 4, 0.0, 1.0e6, cam, w, h);
    EXPECT_GE(s.edit.scene.focal.pose().sizeMm.z, 0.5);
}

}  // namespace
}  // namespace focal::app
