// Slice navigator mapping (paper §6): a click on the screen pixel that shows voxel (i,j,k)
// gives worldFromIndex(i,j,k) within 0.5 voxel in every view, on the phantom geometry and with
// direction diag(-1,-1,1); orientation labels (radiological) for identity, flipped and permuted.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "app/core/slice_view_math.h"
#include "renderer/sampling/slice_sampler.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "renderer/synthetic/phantom.h"

namespace focal::app {
namespace {

// A volume whose value is one index coordinate, so the slice image says which voxel it shows:
// with window width 255 and level 127.5 the grey byte equals the value.
VolumePtr indexVolume(const VolumeGeometry& g, int axis) {
    std::vector<float> v(std::size_t(g.dims.x) * std::size_t(g.dims.y) * std::size_t(g.dims.z));
    std::size_t n = 0;
    for (int k = 0; k < g.dims.z; ++k) {
        for (int j = 0; j < g.dims.y; ++j) {
            for (int i = 0; i < g.dims.x; ++i) {
                v[n++] = float(ivec3(i, j, k)[axis]);
            }
        }
    }
    return Volume::fromFloat(g, std::move(v));
}

// For every pixel of every view: the voxel the sampler displays there, and the world point a
// click on that pixel's centre gives, must agree within 0.5 voxel per index axis.
void checkClicks(const VolumeGeometry& g) {
    const std::array<VolumePtr, 3> byAxis{indexVolume(g, 0), indexVolume(g, 1), indexVolume(g, 2)};
    const Volume& volume = *byAxis[0];
    const ScreenRect panel{13.0, 27.0, 300.0, 200.0};
    for (SliceView view : kSliceViews) {
        const SliceAxes axes = sliceAxes(g, view);
        const SliceLayout layout = fitSlice(axes, panel, 1.7, dvec2(5.0, -3.0));
        for (int slice : {0, axes.sliceCount / 2, axes.sliceCount - 1}) {
            std::array<std::vector<std::uint8_t>, 3> images;
            for (int a = 0; a < 3; ++a) {
                sampleSliceRgba8(*byAxis[std::size_t(a)], axes, slice, 255.0, 127.5,
                                 images[std::size_t(a)]);
            }
            for (int q = 0; q < axes.dimV; q += 3) {
                for (int p = 0; p < axes.dimU; p += 3) {
                    const std::size_t o =
                        (std::size_t(q) * std::size_t(axes.dimU) + std::size_t(p)) * 4;
                    const dvec3 shown(images[0][o], images[1][o], images[2][o]);
                    const dvec2 click = screenFromImage(layout, p + 0.5, q + 0.5);
                    const dvec3 world = worldFromScreen(volume, axes, layout, slice, click);
                    const dvec3 expected = volume.worldFromIndex(shown);
                    const dvec3 idx = volume.indexFromWorld(world);
                    for (int a = 0; a < 3; ++a) {
                        ASSERT_NEAR(idx[a], shown[a], 0.5)
                            << toString(view) << " pixel " << p << "," << q << " axis " << a;
                    }
                    ASSERT_LT(glm::length(world - expected), 0.5 * volume.minSpacingMm() + 1e-9);
                    const dvec2 back = screenFromWorld(volume, axes, layout, expected);
                    ASSERT_NEAR(back.x, click.x, 1e-6);
                    ASSERT_NEAR(back.y, click.y, 1e-6);
                }
            }
            EXPECT_EQ(sliceContaining(volume, axes,
                                      worldFromScreen(volume, axes, layout, slice,
                                                      screenFromImage(layout, 1.5, 1.5))),
                      slice);
        }
    }
}

TEST(SliceMapping, ClickGivesVoxelOnPhantomGeometry) {
    synthetic::PhantomOptions options;
    options.dims = ivec3(40, 36, 12);
    const auto phantom = synthetic::makeAbdominalPhantom(options);
    checkClicks(phantom.ct->geometry());
}

TEST(SliceMapping, ClickGivesVoxelWithFlippedDirection) {
    const dmat3 flip(dvec3(-1, 0, 0), dvec3(0, -1, 0), dvec3(0, 0, 1));
    checkClicks(synthetic::centredGeometry(ivec3(24, 20, 10), dvec3(0.7, 0.9, 2.5), flip));
}

TEST(SliceMapping, ClickGivesVoxelWithPermutedAxes) {
    // A sagittal acquisition: index i along -y (A), j along -z (I), k along +x (L).
    const dmat3 d(dvec3(0, -1, 0), dvec3(0, 0, -1), dvec3(1, 0, 0));
    checkClicks(synthetic::centredGeometry(ivec3(16, 22, 9), dvec3(0.8, 0.8, 3.0), d));
}

// Radiological convention: in axial, patient left (+x in LPS) is on the screen's right and
// anterior (-y) on top, whatever the storage order.
TEST(SliceMapping, ScreenDirectionsFollowRadiologicalConvention) {
    const dmat3 flip(dvec3(-1, 0, 0), dvec3(0, -1, 0), dvec3(0, 0, 1));
    for (const dmat3& d : {dmat3(1.0), flip}) {
        const auto volume = synthetic::makeConstant(
            synthetic::centredGeometry(ivec3(20, 20, 8), dvec3(1.0), d), 0.0f);
        const ScreenRect panel{0, 0, 200, 200};
        struct Expect {
            SliceView view;
            dvec3 right;
            dvec3 down;
        };
        for (const Expect& e : {Expect{SliceView::Axial, {1, 0, 0}, {0, 1, 0}},
                                Expect{SliceView::Coronal, {1, 0, 0}, {0, 0, -1}},
                                Expect{SliceView::Sagittal, {0, 1, 0}, {0, 0, -1}}}) {
            const SliceAxes axes = sliceAxes(volume->geometry(), e.view);
            const SliceLayout layout = fitSlice(axes, panel);
            const int s = axes.sliceCount / 2;
            const dvec3 c = worldFromScreen(*volume, axes, layout, s, dvec2(100, 100));
            const dvec3 r = worldFromScreen(*volume, axes, layout, s, dvec2(150, 100));
            const dvec3 b = worldFromScreen(*volume, axes, layout, s, dvec2(100, 150));
            EXPECT_GT(glm::dot(r - c, e.right), 0.0) << toString(e.view);
            EXPECT_NEAR(glm::length(glm::cross(r - c, e.right)), 0.0, 1e-9);
            EXPECT_GT(glm::dot(b - c, e.down), 0.0) << toString(e.view);
            EXPECT_NEAR(glm::length(glm::cross(b - c, e.down)), 0.0, 1e-9);
        }
    }
}

TEST(OrientationLabels, IdentityAndFlippedGiveTheSameRadiologicalLabels) {
    const dmat3 flip(dvec3(-1, 0, 0), dvec3(0, -1, 0), dvec3(0, 0, 1));
    for (const dmat3& d : {dmat3(1.0), flip}) {
        const VolumeGeometry g = synthetic::centredGeometry(ivec3(8), dvec3(1.0), d);
        using L = std::array<std::string, 4>;  // left, right, top, bottom
        EXPECT_EQ(orientationLabels(g, SliceView::Axial), (L{"R", "L", "A", "P"}));
        EXPECT_EQ(orientationLabels(g, SliceView::Coronal), (L{"R", "L", "S", "I"}));
        EXPECT_EQ(orientationLabels(g, SliceView::Sagittal), (L{"A", "P", "S", "I"}));
    }
    // The flipped volume is shown mirrored in storage order: its index axis runs right-to-left.
    EXPECT_FALSE(sliceAxes(synthetic::centredGeometry(ivec3(8)), SliceView::Axial).uFlip);
    EXPECT_TRUE(
        sliceAxes(synthetic::centredGeometry(ivec3(8), dvec3(1.0), flip), SliceView::Axial).uFlip);
}

TEST(OrientationLabels, ObliqueDirectionNamesTwoLetters) {
    EXPECT_EQ(orientationLetters(dvec3(0, 0.948, -0.317)), "PI");
    EXPECT_EQ(orientationLetters(dvec3(0, -0.99, 0.1)), "A");
    EXPECT_EQ(orientationLetters(dvec3(-1, 0, 0)), "R");
    EXPECT_EQ(orientationLetters(dvec3(0.0)), "");
}

}  // namespace
}  // namespace focal::app
