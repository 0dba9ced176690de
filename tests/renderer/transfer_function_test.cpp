// TransferFunction tests: exact evaluation (anchor TF by hand), objects (hard/soft edges, enabled,
// disabled, labels, outside setting), the LUT's exact zeros and accuracy, positive ranges from the
// control points, the step correction and validation. METHOD §3.
#include "renderer/classify/transfer_function.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace focal {
namespace {

TransferFunction narrowBump() {
    // A bump 1 HU wide, far narrower than a LUT cell when baked with few cells.
    TransferFunction tf;
    tf.points = {{0.0f, vec3(0.0f), 0.0f},
                 {1000.0f, vec3(0.2f), 0.0f},
                 {1000.5f, vec3(0.8f), 0.5f},
                 {1001.0f, vec3(0.2f), 0.0f},
                 {3000.0f, vec3(1.0f), 0.0f}};
    return tf;
}

TransferFunction withObjects() {
    TransferFunction tf = tfPresetSoftTissue();
    TfObject vessel;
    vessel.name = "vessel";
    vessel.loHu = 180.0f;
    vessel.hiHu = 400.0f;
    vessel.softEdgeHu = 20.0f;
    vessel.colour = vec3(1.0f, 0.0f, 0.0f);
    vessel.opacity = 0.7f;
    TfObject bone;
    bone.name = "bone";
    bone.loHu = 400.0f;
    bone.hiHu = 3000.0f;
    bone.enabled = false;
    TfObject hard;
    hard.name = "hard";
    hard.loHu = -500.0f;
    hard.hiHu = -400.0f;
    hard.colour = vec3(0.0f, 1.0f, 0.0f);
    hard.opacity = 0.3f;
    tf.objects = {vessel, bone, hard};
    return tf;
}

// Values to probe: a grid, random values, and every control point / object edge with its float
// neighbours (where a LUT is most likely to leak a non-zero).
std::vector<float> probes(const TransferFunction& tf) {
    std::vector<float> v;
    for (float x = -1100.0f; x < 3200.0f; x += 0.37f) {
        v.push_back(x);
    }
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1200.0f, 3200.0f);
    for (int i = 0; i < 20000; ++i) {
        v.push_back(u(rng));
    }
    std::vector<float> edges;
    for (const TfPoint& p : tf.points) {
        edges.push_back(p.valueHu);
    }
    for (const TfObject& o : tf.objects) {
        edges.insert(edges.end(), {o.loHu, o.hiHu, o.loHu - o.softEdgeHu, o.hiHu + o.softEdgeHu});
    }
    for (float e : edges) {
        float lo = e;
        float hi = e;
        for (int k = 0; k < 40; ++k) {
            v.push_back(lo);
            v.push_back(hi);
            lo = std::nextafter(lo, -1e9f);
            hi = std::nextafter(hi, 1e9f);
        }
        for (float d : {1e-3f, 1e-2f, 0.1f, 0.5f}) {
            v.push_back(e - d);
            v.push_back(e + d);
        }
    }
    return v;
}

TEST(TransferFunction, AnchorTfByHand) {
    const TransferFunction tf = tfPresetAnchorVtk();
    EXPECT_TRUE(tf.validate().empty());
    EXPECT_EQ(tf.evaluate(-2000.0).w, 0.0);
    EXPECT_EQ(tf.evaluate(50.0).w, 0.0);
    EXPECT_EQ(tf.evaluate(100.0).w, 0.0);
    EXPECT_NEAR(tf.evaluate(150.0).w, 0.2, 1e-7);
    EXPECT_NEAR(tf.evaluate(250.0).w, 0.6, 1e-7);
    EXPECT_NEAR(tf.evaluate(300.0).w, 0.8, 1e-7);
    EXPECT_NEAR(tf.evaluate(5000.0).w, 0.8, 1e-7);
    // Colour at 150 HU: halfway between (0.55, 0.15, 0.10) and (0.90, 0.45, 0.30).
    const dvec4 c = tf.evaluate(150.0);
    EXPECT_NEAR(c.x, 0.725, 1e-6);
    EXPECT_NEAR(c.y, 0.30, 1e-6);
    EXPECT_NEAR(c.z, 0.20, 1e-6);
    // Colour at 500: halfway between (1, 0.85, 0.70) and (1, 1, 0.95).
    EXPECT_NEAR(tf.evaluate(500.0).y, 0.925, 1e-6);
    EXPECT_NEAR(tf.evaluate(500.0).z, 0.825, 1e-6);
    EXPECT_EQ(tf.hRefMm, 1.0f);
    EXPECT_EQ(tf.evaluate(std::nan("")).w, 0.0);
}

TEST(TransferFunction, EmptyTfIsTransparent) {
    const TransferFunction tf;
    EXPECT_EQ(tf.evaluate(0.0).w, 0.0);
    EXPECT_TRUE(tf.positiveOpacityRanges().empty());
    const TfLut lut(tf);
    EXPECT_EQ(lut.lookup(123.0f).w, 0.0f);
    EXPECT_TRUE(lut.transparentOver(-1e9f, 1e9f));
}

TEST(TransferFunction, ObjectsFirstEnabledWinsDisabledIsZeroSoftEdgesBlend) {
    const TransferFunction tf = withObjects();
    ASSERT_TRUE(tf.validate().empty());
    // Inside the vessel object: its colour and opacity.
    const dvec4 v = tf.evaluate(300.0);
    EXPECT_NEAR(v.w, 0.7, 1e-7);
    EXPECT_NEAR(v.x, 1.0, 1e-7);
    EXPECT_NEAR(v.y, 0.0, 1e-7);
    // At 400 the vessel (first, enabled) wins over the disabled bone object.
    EXPECT_NEAR(tf.evaluate(400.0).w, 0.7, 1e-7);
    // Beyond the vessel's soft edge only the disabled bone object contains it: alpha 0.
    EXPECT_EQ(tf.evaluate(1000.0).w, 0.0);
    // Halfway down the soft edge: premultiplied 50/50 blend of the object and the base TF.
    const dvec4 base = tfPresetSoftTissue().evaluate(170.0);
    const dvec4 half = tf.evaluate(170.0);
    EXPECT_NEAR(half.w, 0.5 * 0.7 + 0.5 * base.w, 1e-7);
    EXPECT_NEAR(half.x * half.w, 0.5 * 0.7 * 1.0 + 0.5 * base.x * base.w, 1e-7);
    // Hard-edged object: exactly its values on [lo, hi], the base TF just outside.
    EXPECT_NEAR(tf.evaluate(-450.0).w, 0.3, 1e-7);
    EXPECT_NEAR(tf.evaluate(-400.0).w, 0.3, 1e-7);
    EXPECT_EQ(tf.evaluate(-399.0).w, tfPresetSoftTissue().evaluate(-399.0).w);
    // Outside every object: the base TF, or transparent with the setting.
    EXPECT_EQ(tf.evaluate(60.0).w, tfPresetSoftTissue().evaluate(60.0).w);
    TransferFunction t2 = tf;
    t2.outside = OutsideObjects::Transparent;
    EXPECT_EQ(t2.evaluate(60.0).w, 0.0);
    EXPECT_NEAR(t2.evaluate(300.0).w, 0.7, 1e-7);
    EXPECT_NEAR(t2.evaluate(170.0).w, 0.5 * 0.7, 1e-7);
}

TEST(TransferFunction, SoftEdgeOpacityIsContinuous) {
    const TransferFunction tf = withObjects();
    // The largest jump of alpha between values 0.01 HU apart across the soft edges is bounded by
    // the slope (at most ~0.7 / 20 HU per HU), far below a jump.
    double worst = 0.0;
    for (double x = 140.0; x < 440.0; x += 0.01) {
        worst = std::max(worst, std::abs(tf.evaluate(x + 0.01).w - tf.evaluate(x).w));
    }
    EXPECT_LT(worst, 0.01 * 0.7 / 20.0 + 1e-6);
}

TEST(TransferFunction, LabelObjects) {
    TransferFunction tf = tfPresetSoftTissue();
    TfObject vessel;
    vessel.kind = TfObjectKind::Label;
    vessel.label = 3;
    vessel.colour = vec3(1.0f, 0.0f, 0.0f);
    vessel.opacity = 0.9f;
    TfObject boneOff;
    boneOff.kind = TfObjectKind::Label;
    boneOff.label = 5;
    boneOff.enabled = false;
    TfObject vesselLater = vessel;
    vesselLater.colour = vec3(0.0f, 0.0f, 1.0f);
    tf.objects = {vessel, boneOff, vesselLater};
    ASSERT_TRUE(tf.validate().empty());
    EXPECT_NEAR(tf.evaluate(-1000.0, 3).w, 0.9, 1e-7);
    EXPECT_NEAR(tf.evaluate(-1000.0, 3).x, 1.0, 1e-7);  // the first enabled one
    EXPECT_EQ(tf.evaluate(500.0, 5).w, 0.0);            // disabled
    EXPECT_EQ(tf.evaluate(60.0, 2).w, tfPresetSoftTissue().evaluate(60.0).w);  // no object
    EXPECT_EQ(tf.evaluate(60.0, -1).w, tfPresetSoftTissue().evaluate(60.0).w);
    const TfLut lut(tf);
    EXPECT_TRUE(lut.hasLabelObjects());
    EXPECT_NEAR(lut.lookup(-1000.0f, 3).w, 0.9f, 1e-6f);
    EXPECT_EQ(lut.lookup(500.0f, 5).w, 0.0f);
    EXPECT_EQ(lut.lookup(60.0f, 2), lut.lookup(60.0f));
    EXPECT_EQ(lut.lookup(60.0f, 4000), lut.lookup(60.0f));
    // An enabled label object can make any value visible: no skipping by value range.
    ASSERT_EQ(tf.positiveOpacityRanges(true).size(), 1u);
    EXPECT_TRUE(std::isinf(tf.positiveOpacityRanges(true)[0].lo));
    EXPECT_FALSE(lut.transparentOver(-1024.0f, -1000.0f));
}

// The largest |lookup - evaluate| over the probes: alpha everywhere, colour where alpha > 0.
double worstError(const TransferFunction& tf, const TfLut& lut) {
    double worst = 0.0;
    for (float v : probes(tf)) {
        const dvec4 e = tf.evaluate(static_cast<double>(v));
        const vec4 l = lut.lookup(v);
        worst = std::max(worst, std::abs(static_cast<double>(l.w) - e.w));
        if (e.w > 0.0) {
            for (int c = 0; c < 3; ++c) {
                worst = std::max(worst, std::abs(static_cast<double>(l[c]) - e[c]));
            }
        }
    }
    return worst;
}

TEST(TransferFunction, LutIsExactlyZeroWhereTheTfIs) {
    for (const TransferFunction& tf :
         {tfPresetAnchorVtk(), tfPresetContrastVessels(), tfPresetBone(), tfPresetSoftTissue(),
          narrowBump(), withObjects()}) {
        for (int cells : {16, 100, 4096}) {
            // Pieces (when the TF has them) and cells alike.
            for (const bool pieces : {true, false}) {
                const TfLut lut(tf, cells, pieces);
                std::size_t zeros = 0;
                for (float v : probes(tf)) {
                    const double exact = tf.evaluate(static_cast<double>(v)).w;
                    const float got = lut.lookup(v).w;
                    if (exact == 0.0) {
                        ++zeros;
                        ASSERT_EQ(got, 0.0f)
                            << tf.name << " cells " << cells << " pieces " << pieces << " v " << v;
                    } else {
                        ASSERT_GE(got, 0.0f);
                    }
                }
                EXPECT_GT(zeros, 100u);
            }
        }
    }
    // The probes can catch a leak: plain interpolation between the grid entries (what a naive
    // LUT returns) is non-zero at probes where the exact alpha is zero.
    const TransferFunction tf = tfPresetAnchorVtk();
    const TfLut lut(tf, 16, false);
    const double step = (static_cast<double>(lut.hi()) - lut.lo()) / lut.cells();
    std::size_t leaks = 0;
    for (float v : probes(tf)) {
        const double t = (static_cast<double>(v) - lut.lo()) / step;
        if (t <= 0.0 || t >= lut.cells()) {
            continue;
        }
        const double i = std::floor(t);
        const double a0 = tf.evaluate(lut.lo() + i * step).w;
        const double a1 = tf.evaluate(lut.lo() + (i + 1.0) * step).w;
        if (tf.evaluate(static_cast<double>(v)).w == 0.0 && a0 + (t - i) * (a1 - a0) > 0.0) {
            ++leaks;
        }
    }
    EXPECT_GT(leaks, 10u);
}

TEST(TransferFunction, PiecesAreTheExactTfToFloatRounding) {
    for (const TransferFunction& tf : {tfPresetAnchorVtk(), tfPresetContrastVessels(),
                                       tfPresetBone(), tfPresetSoftTissue(), narrowBump()}) {
        const TfLut lut(tf);
        ASSERT_NE(lut.segments(), nullptr) << tf.name;
        const double worst = worstError(tf, lut);
        // No table: the error is float rounding of (v - x) * slope, < 1e-3 for the cells.
        EXPECT_LT(worst, 2e-6) << tf.name;
        EXPECT_EQ(lut.lookup(std::numeric_limits<float>::quiet_NaN()), vec4(0.0f));
        EXPECT_EQ(lut.lookup(std::numeric_limits<float>::infinity()), lut.lookup(1e6f));
        EXPECT_EQ(lut.lookup(-std::numeric_limits<float>::infinity()), lut.lookup(-1e6f));
    }
    // Objects, more than 15 points or values beyond 1e6 keep the cells.
    EXPECT_EQ(TfLut(withObjects()).segments(), nullptr);
    TransferFunction many;
    for (int i = 0; i < 16; ++i) {
        many.points.push_back({100.0f * static_cast<float>(i), vec3(0.5f), 0.01f * i});
    }
    EXPECT_EQ(TfLut(many).segments(), nullptr);
    many.points.pop_back();
    EXPECT_NE(TfLut(many).segments(), nullptr);
    TransferFunction huge = tfPresetBone();
    huge.points.push_back({2e6f, vec3(1.0f), 0.5f});
    EXPECT_EQ(TfLut(huge).segments(), nullptr);
    EXPECT_EQ(TfLut().segments(), nullptr);
    // A step (two points at one value) takes the upper side at the value, as evaluate().
    TransferFunction step;
    step.points = {{100.0f, vec3(1.0f), 0.0f}, {100.0f, vec3(1.0f), 0.5f}};
    const TfLut stepLut(step);
    ASSERT_NE(stepLut.segments(), nullptr);
    EXPECT_EQ(stepLut.lookup(100.0f).w, 0.5f);
    EXPECT_EQ(stepLut.lookup(std::nextafter(100.0f, 0.0f)).w, 0.0f);
    EXPECT_EQ(step.evaluate(100.0).w, 0.5);
}

TEST(TransferFunction, LutIsCloseToTheExactTf) {
    const TransferFunction tf = tfPresetAnchorVtk();
    const TfLut lut(tf, TfLut::kDefaultCells, false);
    const double worst = worstError(tf, lut);
    // Piecewise linear with knots the grid does not hit: error <= slope * cell; here < 1e-3.
    EXPECT_LT(worst, 1e-3);
    // The narrow bump survives through the Mixed cells even on a coarse LUT.
    const TfLut coarse(narrowBump(), 16, false);
    EXPECT_NEAR(coarse.lookup(1000.5f).w, 0.5f, 1e-6f);
    EXPECT_NEAR(coarse.lookup(1000.25f).w, 0.25f, 1e-6f);
    // Outside the control points the end values hold; NaN is transparent.
    EXPECT_NEAR(lut.lookup(1e6f).w, 0.8f, 1e-6f);
    EXPECT_EQ(lut.lookup(-1e6f).w, 0.0f);
    EXPECT_EQ(lut.lookup(std::numeric_limits<float>::quiet_NaN()).w, 0.0f);
    EXPECT_NEAR(lut.lookup(std::numeric_limits<float>::infinity()).w, 0.8f, 1e-6f);
}

TEST(TransferFunction, PositiveRangesComeFromTheControlPoints) {
    const auto anchor = tfPresetAnchorVtk().positiveOpacityRanges();
    ASSERT_EQ(anchor.size(), 1u);
    EXPECT_EQ(anchor[0].lo, 100.0f);
    EXPECT_TRUE(std::isinf(anchor[0].hi));
    const auto bump = narrowBump().positiveOpacityRanges();
    ASSERT_EQ(bump.size(), 1u);
    EXPECT_EQ(bump[0].lo, 1000.0f);
    EXPECT_EQ(bump[0].hi, 1001.0f);
    // Every value with alpha > 0 lies in a range, for each TF.
    for (const TransferFunction& tf : {tfPresetContrastVessels(), narrowBump(), withObjects()}) {
        const auto ranges = tf.positiveOpacityRanges();
        for (float v : probes(tf)) {
            if (tf.evaluate(static_cast<double>(v)).w > 0.0) {
                bool in = false;
                for (const ValueRange& r : ranges) {
                    in = in || (v >= r.lo && v <= r.hi);
                }
                ASSERT_TRUE(in) << v;
            }
        }
    }
    // Bricks: transparent over [lo, hi] exactly when no range meets it.
    const TfLut lut(tfPresetContrastVessels());
    EXPECT_TRUE(lut.transparentOver(-1024.0f, 119.0f));
    EXPECT_FALSE(lut.transparentOver(-1024.0f, 121.0f));
    EXPECT_TRUE(lut.transparentOver(451.0f, 3000.0f));
    EXPECT_FALSE(lut.transparentOver(std::nanf(""), 0.0f));
}

TEST(TransferFunction, OpacityCorrection) {
    // Delta = h_ref leaves alpha unchanged; two half cells compose to one full cell.
    for (float a : {0.0f, 0.01f, 0.3f, 0.8f, 0.999f}) {
        EXPECT_NEAR(correctOpacity(a, 1.0f), a, 1e-6f);
        const double half = correctOpacity(static_cast<double>(a), 0.5);
        EXPECT_NEAR(1.0 - (1.0 - half) * (1.0 - half), static_cast<double>(a), 1e-12);
        EXPECT_NEAR(correctOpacity(static_cast<double>(a), 3.0),
                    1.0 - std::pow(1.0 - static_cast<double>(a), 3.0), 1e-12);
    }
    // alpha' = 1 is clamped to 1 - 2^-24: finite, < 1 for short cells, monotone in the length.
    const double one = correctOpacity(1.0, 0.25);
    EXPECT_TRUE(std::isfinite(one));
    EXPECT_LT(one, 1.0);
    EXPECT_GT(one, 0.98);
    EXPECT_LT(correctOpacity(1.0, 0.1), one);
    EXPECT_EQ(correctOpacity(std::nanf(""), 1.0f), 0.0f);
    EXPECT_EQ(correctOpacity(0.5f, 0.0f), 0.0f);
    EXPECT_EQ(correctOpacity(-0.5f, 1.0f), 0.0f);
    EXPECT_TRUE(std::isfinite(correctOpacity(2.0f, 1e6f)));
    EXPECT_LE(correctOpacity(2.0f, 1e6f), 1.0f);
}

TEST(TransferFunction, ValidateNamesEachBadField) {
    TransferFunction tf = tfPresetAnchorVtk();
    tf.hRefMm = 0.0f;
    tf.points[2].alpha = 1.5f;
    tf.points[3].valueHu = 150.0f;  // below points[2] (200)
    tf.points[4].colour.y = -0.1f;
    TfObject o;
    o.loHu = 10.0f;
    o.hiHu = 5.0f;
    o.softEdgeHu = -1.0f;
    o.opacity = 2.0f;
    TfObject l;
    l.kind = TfObjectKind::Label;
    l.label = 99999;
    tf.objects = {o, l};
    const auto errs = tf.validate();
    auto has = [&](const std::string& s) {
        return std::any_of(errs.begin(), errs.end(),
                           [&](const std::string& e) { return e.rfind(s, 0) == 0; });
    };
    EXPECT_TRUE(has("hRefMm:"));
    EXPECT_TRUE(has("points[2].alpha:"));
    EXPECT_TRUE(has("points[3].valueHu:"));
    EXPECT_TRUE(has("points[4].colour[1]:"));
    EXPECT_TRUE(has("objects[0].hiHu:"));
    EXPECT_TRUE(has("objects[0].softEdgeHu:"));
    EXPECT_TRUE(has("objects[0].opacity:"));
    EXPECT_TRUE(has("objects[1].label:"));
    EXPECT_EQ(errs.size(), 8u);
    for (const TransferFunction& p :
         {tfPresetSoftTissue(), tfPresetContrastVessels(), tfPresetBone(), tfPresetAnchorVtk()}) {
        EXPECT_TRUE(p.validate().empty()) << p.name;
    }
}

TEST(TransferFunction, LutOfAnInvalidTfStillHasExactZeros) {
    // Negative alphas and unsorted points are sanitised by the LUT: zeros stay exact.
    TransferFunction tf;
    tf.points = {
        {500.0f, vec3(1.0f), 0.5f}, {0.0f, vec3(1.0f), -0.5f}, {1000.0f, vec3(1.0f), 0.0f}};
    const TfLut lut(tf, 64);
    for (float v = -100.0f; v < 1100.0f; v += 0.13f) {
        const double exact = lut.transferFunction().evaluate(static_cast<double>(v)).w;
        if (exact == 0.0) {
            ASSERT_EQ(lut.lookup(v).w, 0.0f) << v;
        }
    }
    EXPECT_EQ(lut.lookup(-50.0f).w, 0.0f);
}

}  // namespace
}  // namespace focal
