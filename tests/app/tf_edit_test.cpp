// TF editor math (docs/GUI.md): plot mapping both ways (linear and log opacity), hit test,
// add/remove/move keep the TF sorted and valid, the window/level-style shift+scale, log bars,
// label objects (labels present, make/add/remove, undo) and their pixels through RenderService.
#include "app/core/tf_edit.h"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>

#include "app/core/app_state.h"
#include "app/core/load_task.h"
#include "app/core/render_service.h"
#include "app/core/undo_history.h"
#include "io/volume_loader.h"
#include "renderer/synthetic/analytic_volumes.h"
#include "tests/app/full_frame.h"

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

TEST(TfLabels, LabelsPresentListsTheValuesAnObjectCanNameWithCounts) {
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(4, 2, 1), dvec3(1.0));
    const VolumePtr labels =
        Volume::fromInt16(g, {0, 0, 3, 3, 3, -2, 5000, TransferFunction::kMaxLabel});
    const std::vector<LabelCount> present = labelsPresent(*labels);
    ASSERT_EQ(present.size(), 3u);  // -2 and 5000 cannot be named by a label object
    EXPECT_EQ(present[0].label, 0);
    EXPECT_EQ(present[0].voxels, 2u);
    EXPECT_EQ(present[1].label, 3);
    EXPECT_EQ(present[1].voxels, 3u);
    EXPECT_EQ(present[2].label, TransferFunction::kMaxLabel);
    EXPECT_EQ(present[2].voxels, 1u);
    EXPECT_EQ(labelDisplayName(present[1]), "label 3");
    EXPECT_EQ(labelDisplayName(LabelCount{2, 1, "liver"}), "liver");
}

TEST(TfLabels, MakeAddRemoveAndClassifyALabelObject) {
    const TfObject o = makeLabelObject("tumour", 4, vec3(0.0f, 1.5f, 0.0f), 0.9f, true);
    EXPECT_EQ(o.kind, TfObjectKind::Label);
    EXPECT_EQ(o.label, 4);
    EXPECT_EQ(o.name, "tumour");
    EXPECT_EQ(o.colour, vec3(0.0f, 1.0f, 0.0f));  // clamped to [0, 1]
    EXPECT_FLOAT_EQ(o.opacity, 0.9f);
    EXPECT_THROW(makeLabelObject("x", -1, vec3(1.0f), 1.0f), std::invalid_argument);
    EXPECT_THROW(makeLabelObject("x", TransferFunction::kMaxLabel + 1, vec3(1.0f), 1.0f),
                 std::invalid_argument);

    TransferFunction tf = tfPresetSoftTissue();
    tf.objects.push_back(makeIntervalObject("bone", 300.0f, 2000.0f, vec3(1.0f), 0.5f));
    const dvec4 before = tf.evaluate(40.0, 4);
    const int at = addObject(tf, o);
    EXPECT_EQ(at, 1);
    EXPECT_EQ(findLabelObject(tf, 4), 1);
    EXPECT_EQ(findLabelObject(tf, 2), -1);
    EXPECT_TRUE(tf.validate().empty());
    // A voxel labelled 4 takes the object's colour and opacity whatever its value; other labels
    // keep what they had.
    const dvec4 lab = tf.evaluate(40.0, 4);
    EXPECT_DOUBLE_EQ(lab.y, 1.0);
    EXPECT_NEAR(lab.w, 0.9, 1e-6);
    EXPECT_EQ(tf.evaluate(40.0, 2), tfPresetSoftTissue().evaluate(40.0, 2));
    EXPECT_NE(lab, before);
    // Disabled: the label's voxels are transparent (METHOD §3).
    tf.objects[1].enabled = false;
    EXPECT_DOUBLE_EQ(tf.evaluate(40.0, 4).w, 0.0);
    EXPECT_FALSE(removeObject(tf, 2));
    EXPECT_FALSE(removeObject(tf, -1));
    EXPECT_TRUE(removeObject(tf, 1));
    EXPECT_EQ(findLabelObject(tf, 4), -1);
    EXPECT_EQ(tf.evaluate(40.0, 4), before);
}

TEST(TfLabels, PhantomLabelsAreNamedAndAnAddedObjectUndoesAndRedoes) {
    const VolumePtr ct = io::loadVolume("phantom:32x32x8");
    const LoadedLabels labels = builtInLabels("phantom:32x32x8", ct);
    ASSERT_TRUE(labels.volume);
    int tumour = -1;
    for (const LabelCount& l : labels.present) {
        if (l.name == "tumour") {
            tumour = l.label;
        }
    }
    ASSERT_EQ(tumour, 4);

    // The editor's path: the TF is edited in EditableState, UndoHistory records the settled edit.
    EditableState edit;
    UndoHistory<EditableState> undo;
    undo.reset(edit);
    const std::size_t n0 = edit.scene.focalTf.objects.size();
    addObject(edit.scene.focalTf,
              makeLabelObject("tumour", tumour, defaultLabelColour(tumour), 0.8f, true));
    undo.update(edit, true, true);
    ASSERT_EQ(edit.scene.focalTf.objects.size(), n0 + 1);
    ASSERT_TRUE(undo.undo(edit));
    EXPECT_EQ(edit.scene.focalTf.objects.size(), n0);
    ASSERT_TRUE(undo.redo(edit));
    ASSERT_EQ(edit.scene.focalTf.objects.size(), n0 + 1);
    EXPECT_EQ(edit.scene.focalTf.objects.back().label, tumour);
    // Removing it is one more undoable edit.
    ASSERT_TRUE(removeObject(edit.scene.focalTf, int(n0)));
    undo.update(edit, true, true);
    ASSERT_TRUE(undo.undo(edit));
    EXPECT_EQ(findLabelObject(edit.scene.focalTf, tumour), int(n0));
}

// The full-quality frame of `r` from a RenderService.
RenderedFrame renderFull(RenderRequest r) {
    RenderService service;
    return test::waitForFullFrame(service, std::move(r));
}

TEST(TfLabels, TheWorkbenchRendersLabelObjectsOnlyWithTheLabelVolume) {
    AppState state;
    LoadedVolume loaded;
    loaded.volume = io::loadVolume("phantom:32x32x8");
    loaded.labels = builtInLabels("phantom", loaded.volume);
    installVolume(state, std::move(loaded));
    // Context DVR with a transparent base TF and one opaque green label object for the liver;
    // no focal region: only the liver's voxels can light a pixel.
    RenderScene& scene = state.edit.scene;
    scene.settings.context.mode = ContextMode::Dvr;
    scene.settings.focal.enabled = false;
    scene.contextTf.objects.clear();
    scene.contextTf.outside = OutsideObjects::Transparent;
    addObject(scene.contextTf, makeLabelObject("liver", 2, vec3(0.0f, 1.0f, 0.0f), 1.0f, true));
    RenderRequest r;
    r.volume = state.data.volume;
    r.labels = state.data.labels.volume;
    r.scene = scene;
    r.camera = state.orbit.pose().toCamera();
    r.width = 48;
    r.height = 48;
    // Lit pixels (over the black background) and how many of them are mostly green.
    auto count = [](const RenderedFrame& f, int& lit, int& green) {
        lit = green = 0;
        for (std::size_t i = 0; i + 3 < f.rgba.size(); i += 4) {
            const int red = f.rgba[i], g = f.rgba[i + 1], blue = f.rgba[i + 2];
            lit += red + g + blue > 30 ? 1 : 0;
            green += g > 40 && g > 2 * red && g > 2 * blue ? 1 : 0;
        }
    };
    int lit = 0, green = 0;
    count(renderFull(r), lit, green);
    EXPECT_GT(lit, 50);
    EXPECT_GT(green, lit * 9 / 10);
    r.labels.reset();  // "clear labels": the object matches nothing
    count(renderFull(r), lit, green);
    EXPECT_EQ(lit, 0);
}

}  // namespace
}  // namespace focal::app
