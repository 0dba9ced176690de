// Focal region in the views (docs/GUI.md): the slice outline agrees with contains() (inside at
// the outline, outside just beyond it, at 8 points around the shape), moving the shape on screen
// by (dx, dy) px moves its projection by exactly that, and placing it at the cursor centres it.
#include <gtest/gtest.h>

#include <cmath>

#include "app/core/app_state.h"
#include "app/core/slice_overlay.h"
#include "renderer/core/camera.h"
#include "renderer/synthetic/analytic_volumes.h"

namespace focal::app {
namespace {

TEST(FocalOverlay, SliceOutlineMatchesContainsAtEightPoints) {
    const dmat3 flip(dvec3(-1, 0, 0), dvec3(0, -1, 0), dvec3(0, 0, 1));
    for (const dmat3& d : {dmat3(1.0), flip}) {
        const auto volume = synthetic::makeConstant(
            synthetic::centredGeometry(ivec3(64, 48, 20), dvec3(0.8, 0.8, 2.0), d), 0.0f);
        const FocalShape shape(
            Pose{dvec3(3.0, -2.0, 1.0), glm::dquat(1, 0, 0, 0), dvec3(20.0, 20.0, 20.0)}, Sphere{});
        for (SliceView view : kSliceViews) {
            const SliceAxes axes = sliceAxes(volume->geometry(), view);
            const int slice = axes.sliceCount / 2;
            const auto mask = focalOutlineMask(*volume, axes, slice, shape);
            // The shape's centre in image coordinates; walk 8 directions to the outline.
            const dvec3 c = imageFromIndex(axes, volume->indexFromWorld(shape.pose().centreMm));
            int found = 0;
            for (int k = 0; k < 8; ++k) {
                const double a = k * 0.7853981633974483;
                for (double r = 0.0; r < 64.0; r += 0.25) {
                    const int p = int(std::floor(c.x + r * std::cos(a)));
                    const int q = int(std::floor(c.y + r * std::sin(a)));
                    if (p < 0 || q < 0 || p >= axes.dimU || q >= axes.dimV) {
                        break;
                    }
                    if (mask[std::size_t(q) * std::size_t(axes.dimU) + std::size_t(p)] == 0) {
                        continue;
                    }
                    auto world = [&](int pp, int qq) {
                        return volume->worldFromIndex(
                            indexFromImage(axes, pp + 0.5, qq + 0.5, double(slice)));
                    };
                    EXPECT_TRUE(shape.contains(world(p, q))) << toString(view) << " k " << k;
                    const bool outsideNeighbour =
                        !shape.contains(world(p - 1, q)) || !shape.contains(world(p + 1, q)) ||
                        !shape.contains(world(p, q - 1)) || !shape.contains(world(p, q + 1));
                    EXPECT_TRUE(outsideNeighbour) << toString(view) << " k " << k;
                    ++found;
                    break;
                }
            }
            EXPECT_EQ(found, 8) << toString(view);
        }
    }
}

TEST(FocalOverlay, EmptyShapeHasNoOutline) {
    const auto volume = synthetic::makeConstant(synthetic::centredGeometry(ivec3(16, 16, 4)), 0.0f);
    const FocalShape empty(Pose{dvec3(0.0), glm::dquat(1, 0, 0, 0), dvec3(0.0)}, Sphere{});
    const auto mask =
        focalOutlineMask(*volume, sliceAxes(volume->geometry(), SliceView::Axial), 2, empty);
    for (auto m : mask) {
        ASSERT_EQ(m, 0);
    }
}

TEST(FocalOverlay, ScreenMoveShiftsTheProjectionByThePixels) {
    for (bool ortho : {false, true}) {
        AppState s;
        s.orbit.reset(dvec3(0.0), 100.0);
        s.orbit.orbit(30.0, -20.0);
        s.orbit.pose().orthographic = ortho;
        Pose pose = s.edit.scene.focal.pose();
        pose.centreMm = dvec3(10.0, 20.0, -5.0);
        s.edit.scene.focal.setPose(pose);
        const int w = 500, h = 400;
        const Camera cam = s.orbit.pose().toCamera();
        const ProjectedPoint before = project(cam, s.edit.scene.focal.pose().centreMm, w, h);
        const auto version = s.sceneVersion;
        moveFocalOnScreen(s, 40.0, -12.0, double(h));
        const ProjectedPoint after = project(cam, s.edit.scene.focal.pose().centreMm, w, h);
        EXPECT_NEAR(after.pixel.x - before.pixel.x, 40.0, 1e-6) << ortho;
        EXPECT_NEAR(after.pixel.y - before.pixel.y, -12.0, 1e-6) << ortho;
        EXPECT_GT(s.sceneVersion, version);
    }
}

TEST(FocalOverlay, PlaceAtCursorCentresTheShape) {
    AppState s;
    installVolume(s, {synthetic::makeConstant(synthetic::centredGeometry(ivec3(20, 20, 10)), 1.0f),
                      {},
                      "c",
                      "c",
                      {}});
    setCursor(s, dvec3(3.0, -4.0, 2.0));
    placeFocalAtCursor(s);
    EXPECT_LT(glm::length(s.edit.scene.focal.pose().centreMm - dvec3(3.0, -4.0, 2.0)), 1e-12);
}

}  // namespace
}  // namespace focal::app
