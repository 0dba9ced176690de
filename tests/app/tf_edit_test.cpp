// TF editor math (issue 6 item 5): plot mapping both ways (linear and log opacity), hit test,
// add/remove/move keep the TF sorted and valid, the window/level-style shift+scale, log bars.
// Small hand-made TFs; exact float expectations where the arithmetic is exact.
#include "app/core/tf_edit.h"

#include <gtest/gtest.h>

namespace focal::app {
namespace {

TfPlot plot(OpacityScale s) {
    TfPlot p;
    p.loHu = -1000.0f;
    p.hiHu = 1000.0f;
    p.widthPx = 200.0f;
    p.heightPx = 100.0f;
    p.scale = s;
    return p;
}

TEST(TfEdit, PlotMappingRoundTrips) {
    const TfPlot lin = plot(OpacityScale::Linear);
    EXPECT_FLOAT_EQ(lin.xFromHu(0.0f), 100.0f);
    EXPECT_FLOAT_EQ(lin.huFromX(150.0f), 500.0f);
    EXPECT_FLOAT_EQ(lin.yFromAlpha(1.0f), 0.0f);
    EXPECT_FLOAT_EQ(lin.yFromAlpha(0.25f), 75.0f);
    EXPECT_FLOAT_EQ(lin.alphaFromY(75.0f), 0.25f);
    const TfPlot log = plot(OpacityScale::Log);
    // Three decades over the height: 0.01 sits a third of the way up, 0.1 two thirds.
    EXPECT_NEAR(log.yFromAlpha(0.01f), 100.0f * (2.0f / 3.0f), 1e-3);
    EXPECT_NEAR(log.yFromAlpha(0.1f), 100.0f / 3.0f, 1e-3);
    EXPECT_FLOAT_EQ(log.yFromAlpha(0.0f), 100.0f);
    for (float a : {0.002f, 0.05f, 0.3f, 1.0f}) {
        EXPECT_NEAR(log.alphaFromY(log.yFromAlpha(a)), a, a * 1e-4f);
    }
    EXPECT_FLOAT_EQ(log.alphaFromY(100.0f), 0.0f);
}

TEST(TfEdit, HitTestFindsTheNearestMarker) {
    TransferFunction tf;
    tf.points = {{-500.0f, vec3(1.0f), 0.0f}, {0.0f, vec3(1.0f), 0.5f}, {10.0f, vec3(1.0f), 0.5f}};
    const TfPlot p = plot(OpacityScale::Linear);
    EXPECT_EQ(hitTestPoint(tf, p, 50.0f, 100.0f), 0);
    EXPECT_EQ(hitTestPoint(tf, p, 100.2f, 50.0f), 1);  // 0 HU at x 100, 10 HU at x 101
    EXPECT_EQ(hitTestPoint(tf, p, 101.0f, 51.0f), 2);
    EXPECT_EQ(hitTestPoint(tf, p, 150.0f, 10.0f), -1);
}

TEST(TfEdit, AddRemoveMoveKeepTheTfSortedAndValid) {
    TransferFunction tf = tfPresetSoftTissue();
    const std::size_t n = tf.points.size();
    const int i = addPoint(tf, 100.0f, 0.2f);
    ASSERT_EQ(tf.points.size(), n + 1);
    EXPECT_EQ(tf.points[std::size_t(i)].valueHu, 100.0f);
    EXPECT_LT(tf.points[std::size_t(i) - 1].valueHu, 100.0f);
    EXPECT_GT(tf.points[std::size_t(i) + 1].valueHu, 100.0f);
    // The new point takes the colour the TF had there.
    const dvec4 before = tfPresetSoftTissue().evaluate(100.0);
    EXPECT_NEAR(tf.points[std::size_t(i)].colour.x, before.x, 1e-6);
    EXPECT_TRUE(tf.validate().empty());
    // Moving past a neighbour clamps at it; alpha clamps to [0, 1].
    EXPECT_TRUE(movePoint(tf, i, 5000.0f, 3.0f));
    EXPECT_EQ(tf.points[std::size_t(i)].valueHu, tf.points[std::size_t(i) + 1].valueHu);
    EXPECT_EQ(tf.points[std::size_t(i)].alpha, 1.0f);
    EXPECT_TRUE(tf.validate().empty());
    EXPECT_FALSE(movePoint(tf, 99, 0.0f, 0.0f));
    EXPECT_TRUE(removePoint(tf, i));
    EXPECT_EQ(tf.points.size(), n);
    EXPECT_FALSE(removePoint(tf, -1));
    TransferFunction two;
    two.points = {{0.0f, vec3(1.0f), 0.0f}, {1.0f, vec3(1.0f), 1.0f}};
    EXPECT_FALSE(removePoint(two, 0));  // an editor TF keeps two points
    // Adding to an empty TF works and gives white.
    TransferFunction empty;
    EXPECT_EQ(addPoint(empty, 5.0f, 0.5f), 0);
    EXPECT_EQ(empty.points[0].colour, vec3(1.0f));
}

TEST(TfEdit, ShiftScaleMovesPointsAndObjects) {
    TransferFunction tf;
    tf.points = {{0.0f, vec3(1.0f), 0.0f}, {100.0f, vec3(1.0f), 1.0f}};
    tf.objects = {makeIntervalObject("vessel", 200.0f, 100.0f, vec3(1.0f, 0.0f, 0.0f), 0.5f)};
    EXPECT_EQ(tf.objects[0].loHu, 100.0f);  // ordered
    tf.objects[0].softEdgeHu = 10.0f;
    const TransferFunction original = tf;
    shiftScale(tf, 50.0f, 2.0f, 50.0f);
    EXPECT_EQ(tf.points[0].valueHu, 0.0f);  // 50 + 2 * (0 - 50) + 50
    EXPECT_EQ(tf.points[1].valueHu, 200.0f);
    EXPECT_EQ(tf.objects[0].loHu, 200.0f);
    EXPECT_EQ(tf.objects[0].hiHu, 400.0f);
    EXPECT_EQ(tf.objects[0].softEdgeHu, 20.0f);
    // The TF moved: what was at 50 HU is now at 100 HU.
    EXPECT_NEAR(tf.evaluate(100.0).w, original.evaluate(50.0).w, 1e-6);
    shiftScale(tf, 0.0f, -1.0f, 0.0f);  // refused
    EXPECT_EQ(tf.points[1].valueHu, 200.0f);
    const ShiftScale d = shiftScaleFromDrag(plot(OpacityScale::Linear), 20.0f, -10.0f);
    EXPECT_FLOAT_EQ(d.shiftHu, 200.0f);  // 2000 HU over 200 px
    EXPECT_GT(d.scale, 1.0f);            // dragging up widens
}

TEST(TfEdit, LogHistogramHeights) {
    const std::vector<float> h = logHistogramHeights({0, 1, 9, 99});
    EXPECT_EQ(h[0], 0.0f);
    EXPECT_NEAR(h[3], 1.0f, 1e-6);
    EXPECT_NEAR(h[2], 0.5f, 1e-6);  // log 10 / log 100
    EXPECT_TRUE(logHistogramHeights({}).empty());
    EXPECT_EQ(logHistogramHeights({0, 0})[1], 0.0f);
}

}  // namespace
}  // namespace focal::app
