// preset_io tests: every field (the session's label volume record included) survives a round trip,
// defaults fill what a file leaves out, unknown keys are warned, wrong types / enums / ranges /
// versions are refused naming the JSON path, --set overrides, built-in TFs, volume-centre frames.
#include "io/preset_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "io/io_error.h"
#include "tests/test_util.h"

namespace focal::io {
namespace {

Preset everyFieldChanged() {
    Preset p;
    p.name = "all";
    p.description = "every field off its default";
    p.image = {320, 240, vec3(0.1f, 0.2f, 0.3f)};
    p.cameraPlacement = CameraPlacement::Explicit;
    p.camera.projection = Projection::Orthographic;
    p.camera.eyeMm = dvec3(1.5, -400.25, 30.0);
    p.camera.targetMm = dvec3(-2.0, 3.0, 4.0);
    p.camera.up = dvec3(0.0, 0.1, 1.0);
    p.camera.fovYDeg = 42.0;
    p.camera.orthoHeightMm = 123.0;
    p.camera.nearMm = 7.0;
    RenderSettings& s = p.settings;
    s.sampling = {0.3715f, false, 0.01f, true, 4242u};
    s.context.mode = ContextMode::Dmip;
    s.context.front = FrontTreatment::Ghost;
    s.context.ghostFactor = 0.55f;
    s.context.shading = true;
    s.context.boundary = {0.4f, 2.5f, 3.0f, true};
    s.context.dmip = {0.25f, -50.0f, 250.0f, 0.75f, vec3(0.1f, 0.2f, 0.3f), vec3(0.9f, 0.8f, 0.7f)};
    s.context.iso = {222.0f, vec3(0.3f, 0.4f, 0.5f), 0.6f};
    s.focal.enabled = false;
    s.focal.mode = FocalMode::Mip;
    s.focal.shading = false;
    s.focal.iso = {333.0f, vec3(0.6f, 0.5f, 0.4f), 0.3f};
    s.focal.mip.opacityScale = 0.45f;
    s.focal.outlineWidthPx = 1.5f;
    s.focal.outlineColour = vec3(0.2f, 0.9f, 0.1f);
    s.skip = {false, 16};
    s.lighting = {0.2f, 0.6f, 0.4f, 64.0f};
    s.debug = DebugView::Mask;
    p.contextTf = tfPresetAnchorVtk();
    p.contextTf.hRefMm = 2.0f;
    p.contextTf.outside = OutsideObjects::Transparent;
    TfObject o;
    o.name = "vessel";
    o.loHu = 150.0f;
    o.hiHu = 400.0f;
    o.softEdgeHu = 25.0f;
    o.colour = vec3(1.0f, 0.1f, 0.05f);
    o.opacity = 0.65f;
    o.enabled = false;
    TfObject l;
    l.name = "tumour";
    l.kind = TfObjectKind::Label;
    l.label = 4;
    l.colour = vec3(0.0f, 1.0f, 0.0f);
    l.opacity = 0.9f;
    p.focalTf = tfPresetBone();
    p.focalTf.objects = {o, l};
    Pose pose;
    pose.centreMm = dvec3(10.0, -20.0, 5.0);
    pose.sizeMm = dvec3(30.0, 20.0, 10.0);
    pose.rotation = rotationFromEulerDeg(dvec3(10.0, 20.0, 30.0));
    p.focalShape = FocalShape(pose, Wedge{120.0, WedgeProfile::Prism});
    return p;
}

void expectTfEq(const TransferFunction& a, const TransferFunction& b) {
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.hRefMm, b.hRefMm);
    EXPECT_EQ(a.outside, b.outside);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) {
        EXPECT_EQ(a.points[i].valueHu, b.points[i].valueHu);
        EXPECT_EQ(a.points[i].colour, b.points[i].colour);
        EXPECT_EQ(a.points[i].alpha, b.points[i].alpha);
    }
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (std::size_t i = 0; i < a.objects.size(); ++i) {
        const TfObject& x = a.objects[i];
        const TfObject& y = b.objects[i];
        EXPECT_EQ(x.name, y.name);
        EXPECT_EQ(x.kind, y.kind);
        if (x.kind == TfObjectKind::HuInterval) {
            EXPECT_EQ(x.loHu, y.loHu);
            EXPECT_EQ(x.hiHu, y.hiHu);
            EXPECT_EQ(x.softEdgeHu, y.softEdgeHu);
        } else {
            EXPECT_EQ(x.label, y.label);
        }
        EXPECT_EQ(x.colour, y.colour);
        EXPECT_EQ(x.opacity, y.opacity);
        EXPECT_EQ(x.enabled, y.enabled);
    }
}

void expectIsoEq(const IsoSettings& a, const IsoSettings& b) {
    EXPECT_EQ(a.valueHu, b.valueHu);
    EXPECT_EQ(a.colour, b.colour);
    EXPECT_EQ(a.opacity, b.opacity);
}

void expectPresetEq(const Preset& a, const Preset& b) {
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.description, b.description);
    EXPECT_EQ(a.image.width, b.image.width);
    EXPECT_EQ(a.image.height, b.image.height);
    EXPECT_EQ(a.image.background, b.image.background);
    EXPECT_EQ(a.cameraPlacement, b.cameraPlacement);
    EXPECT_EQ(a.camera.projection, b.camera.projection);
    EXPECT_EQ(a.camera.eyeMm, b.camera.eyeMm);
    EXPECT_EQ(a.camera.targetMm, b.camera.targetMm);
    EXPECT_EQ(a.camera.up, b.camera.up);
    EXPECT_EQ(a.camera.fovYDeg, b.camera.fovYDeg);
    EXPECT_EQ(a.camera.orthoHeightMm, b.camera.orthoHeightMm);
    EXPECT_EQ(a.camera.nearMm, b.camera.nearMm);
    const RenderSettings& x = a.settings;
    const RenderSettings& y = b.settings;
    EXPECT_EQ(x.sampling.stepMm, y.sampling.stepMm);
    EXPECT_EQ(x.sampling.jitter, y.sampling.jitter);
    EXPECT_EQ(x.sampling.earlyTerminationEps, y.sampling.earlyTerminationEps);
    EXPECT_EQ(x.sampling.reference, y.sampling.reference);
    EXPECT_EQ(x.sampling.seed, y.sampling.seed);
    EXPECT_EQ(x.sampling.stepAuto, y.sampling.stepAuto);
    EXPECT_EQ(x.context.mode, y.context.mode);
    EXPECT_EQ(x.context.front, y.context.front);
    EXPECT_EQ(x.context.ghostFactor, y.context.ghostFactor);
    EXPECT_EQ(x.context.shading, y.context.shading);
    EXPECT_EQ(x.context.boundary.kn, y.context.boundary.kn);
    EXPECT_EQ(x.context.boundary.ks, y.context.boundary.ks);
    EXPECT_EQ(x.context.boundary.n, y.context.boundary.n);
    EXPECT_EQ(x.context.boundary.softMask, y.context.boundary.softMask);
    EXPECT_EQ(x.context.dmip.kd, y.context.dmip.kd);
    EXPECT_EQ(x.context.dmip.windowLoHu, y.context.dmip.windowLoHu);
    EXPECT_EQ(x.context.dmip.windowHiHu, y.context.dmip.windowHiHu);
    EXPECT_EQ(x.context.dmip.opacityScale, y.context.dmip.opacityScale);
    EXPECT_EQ(x.context.dmip.colourLo, y.context.dmip.colourLo);
    EXPECT_EQ(x.context.dmip.colourHi, y.context.dmip.colourHi);
    expectIsoEq(x.context.iso, y.context.iso);
    EXPECT_EQ(x.focal.enabled, y.focal.enabled);
    EXPECT_EQ(x.focal.mode, y.focal.mode);
    EXPECT_EQ(x.focal.shading, y.focal.shading);
    expectIsoEq(x.focal.iso, y.focal.iso);
    EXPECT_EQ(x.focal.mip.opacityScale, y.focal.mip.opacityScale);
    EXPECT_EQ(x.focal.outlineWidthPx, y.focal.outlineWidthPx);
    EXPECT_EQ(x.focal.outlineColour, y.focal.outlineColour);
    EXPECT_EQ(x.skip.bricks, y.skip.bricks);
    EXPECT_EQ(x.skip.brickSize, y.skip.brickSize);
    EXPECT_EQ(x.lighting.ambient, y.lighting.ambient);
    EXPECT_EQ(x.lighting.diffuse, y.lighting.diffuse);
    EXPECT_EQ(x.lighting.specular, y.lighting.specular);
    EXPECT_EQ(x.lighting.shininess, y.lighting.shininess);
    EXPECT_EQ(x.debug, y.debug);
    expectTfEq(a.contextTf, b.contextTf);
    expectTfEq(a.focalTf, b.focalTf);
    ASSERT_EQ(a.focalShape.has_value(), b.focalShape.has_value());
    if (a.focalShape) {
        EXPECT_EQ(a.focalShape->kind(), b.focalShape->kind());
        EXPECT_EQ(a.focalShape->pose().centreMm, b.focalShape->pose().centreMm);
        EXPECT_EQ(a.focalShape->pose().sizeMm, b.focalShape->pose().sizeMm);
        const glm::dquat qa = a.focalShape->pose().rotation;
        const glm::dquat qb = b.focalShape->pose().rotation;
        EXPECT_NEAR(std::abs(glm::dot(qa, qb)), 1.0, 1e-12);
        if (const auto* wa = std::get_if<Wedge>(&a.focalShape->params())) {
            const auto* wb = std::get_if<Wedge>(&b.focalShape->params());
            ASSERT_NE(wb, nullptr);
            EXPECT_EQ(wa->openingDeg, wb->openingDeg);
            EXPECT_EQ(wa->profile, wb->profile);
        }
    }
}

// The IoError message of parsing `text`, or "" when it parses.
std::string errorOf(const std::string& text, const std::vector<std::string>& overrides = {}) {
    try {
        parsePreset(text, "p.json", overrides);
    } catch (const IoError& e) {
        EXPECT_EQ(e.path(), "p.json");
        return e.problem();
    }
    return "";
}

// The full message of parsing a transfer function file `text` as t.json, or "".
std::string parseErrorOfTf(const std::string& text) {
    try {
        parseTransferFunction(text, "t.json");
    } catch (const IoError& e) {
        return e.what();
    }
    return "";
}

TEST(PresetIo, RoundTripEveryField) {
    const Preset p = everyFieldChanged();
    const std::string text = presetToJson(p);
    const PresetLoad back = parsePreset(text, "mem.json");
    EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();
    expectPresetEq(p, back.preset);
    EXPECT_EQ(presetToJson(back.preset), text);
    // And through a file.
    test::TempDir dir;
    savePreset(dir / "p.json", p);
    expectPresetEq(p, loadPreset(dir / "p.json").preset);
    // No shape: stays none.
    Preset q = p;
    q.focalShape.reset();
    EXPECT_FALSE(parsePreset(presetToJson(q), "q.json").preset.focalShape.has_value());
}

// Stress random/20261214/5085: a dmip window beyond the clamp (lo = hi = 2e38) was validated to
// lo = hi = 1e30 (lo + 1 does not move 1e30), which renders a zero-width window and which presets
// refuse, so the stress reproducer could not be written. validate() now leaves hi > lo, both in
// range, and the preset round-trips.
TEST(PresetIo, ValidatedDmipWindowAtTheClampLimitRoundTrips) {
    for (const float x : {2e38f, 1e30f, -1e30f, 16777216.0f}) {
        Preset p;
        p.settings.context.dmip.windowLoHu = x;
        p.settings.context.dmip.windowHiHu = x;
        const std::vector<std::string> warnings = p.settings.validate();
        const DmipSettings& d = p.settings.context.dmip;
        EXPECT_GT(d.windowHiHu, d.windowLoHu) << x;
        EXPECT_LE(d.windowHiHu, 1e30f) << x;
        EXPECT_GE(d.windowLoHu, -1e30f) << x;
        EXPECT_FALSE(warnings.empty()) << x;
        const PresetLoad back = parsePreset(presetToJson(p), "w.json");
        EXPECT_EQ(back.preset.settings.context.dmip.windowLoHu, d.windowLoHu) << x;
        EXPECT_EQ(back.preset.settings.context.dmip.windowHiHu, d.windowHiHu) << x;
    }
}

TEST(PresetIo, MissingFieldsKeepTheirDefaults) {
    const PresetLoad l = parsePreset(R"({"version": 1})", "min.json");
    EXPECT_TRUE(l.warnings.empty());
    expectPresetEq(Preset{}, l.preset);
    const PresetLoad m =
        parsePreset(R"({"version": 1, "context": {"boundary": {"ks": 3}}})", "m.json");
    EXPECT_EQ(m.preset.settings.context.boundary.ks, 3.0f);
    EXPECT_EQ(m.preset.settings.context.boundary.kn, BoundarySettings{}.kn);
}

TEST(PresetIo, UnknownKeysAreWarnedWithTheirPath) {
    const PresetLoad l = parsePreset(
        R"({"version": 1, "colour": 1, "context": {"boundry": {"ks": 2}, "tf": {"points": [{"value_hu": 0, "alfa": 1}]}}})",
        "w.json");
    ASSERT_EQ(l.warnings.size(), 3u);
    EXPECT_EQ(l.warnings[0], "w.json: unknown key colour (ignored)");
    EXPECT_EQ(l.warnings[1],
              "w.json: unknown key context.boundry (ignored), did you mean context.boundary?");
    EXPECT_EQ(l.warnings[2],
              "w.json: unknown key context.tf.points[0].alfa (ignored), did you mean "
              "context.tf.points[0].alpha?");
}

TEST(PresetIo, UnknownKeySuggestsTheNearestValidNameAtItsLevel) {
    const PresetLoad l =
        parsePreset(R"({"version": 1, "context": {"boundry": {"ks": 2}}})", "w.json");
    ASSERT_EQ(l.warnings.size(), 1u);
    EXPECT_EQ(l.warnings[0],
              "w.json: unknown key context.boundry (ignored), did you mean context.boundary?");
}

TEST(PresetIo, FarOffUnknownKeyHasNoSuggestion) {
    const PresetLoad l =
        parsePreset(R"({"version": 1, "context": {"brightness": 2}, "xyz": 1})", "w.json");
    ASSERT_EQ(l.warnings.size(), 2u);
    EXPECT_EQ(l.warnings[0], "w.json: unknown key xyz (ignored)");  // the top level is read first
    EXPECT_EQ(l.warnings[1], "w.json: unknown key context.brightness (ignored)");
}

TEST(PresetIo, NestedUnknownKeySuggestsItsFullPath) {
    const PresetLoad l = parsePreset(
        R"({"version": 1, "focal": {"shape": {"kind": "sphere", "centre_m": [0, 0, 0]}},
            "context": {"boundary": {"sotf_mask": true}}})",
        "w.json");
    ASSERT_EQ(l.warnings.size(), 2u);  // context is read before focal
    EXPECT_EQ(l.warnings[0],
              "w.json: unknown key context.boundary.sotf_mask (ignored), did you "
              "mean context.boundary.soft_mask?");
    EXPECT_EQ(l.warnings[1],
              "w.json: unknown key focal.shape.centre_m (ignored), did you mean "
              "focal.shape.centre_mm?");
}

TEST(PresetIo, SetOfAnUnknownKeyIsAnErrorWithTheSuggestion) {
    EXPECT_EQ(errorOf(R"({"version": 1})", {"context.boundary.sk=1"}),
              "--set context.boundary.sk=1: unknown key context.boundary.sk, did you mean "
              "context.boundary.ks?");
    // Under a mistyped parent the parent is what is unknown.
    EXPECT_EQ(errorOf(R"({"version": 1})", {"context.boundry.ks=1"}),
              "--set context.boundry.ks=1: unknown key context.boundry, did you mean "
              "context.boundary?");
    EXPECT_EQ(errorOf(R"({"version": 1})", {"context.brightness=1"}),
              "--set context.brightness=1: unknown key context.brightness");
}

TEST(PresetIo, FutureVersionIsAnErrorNamingFileAndVersion) {
    try {
        parsePreset(R"({"version": 2, "name": "new"})", "new.json");
        FAIL() << "a version-2 file parsed";
    } catch (const IoError& e) {
        EXPECT_STREQ(e.what(),
                     "new.json: version: 2 is newer than this build reads (up to 1); "
                     "open it with a newer focal");
    }
    EXPECT_NE(std::string(parseErrorOfTf(R"({"version": 7, "transfer_function": {}})"))
                  .find("t.json: version: 7 is newer than this build reads"),
              std::string::npos);
}

TEST(PresetIo, WrongTypesAreRefusedNamingTheField) {
    EXPECT_EQ(errorOf(R"({"version": 1, "context": {"boundary": {"ks": "abc"}}})"),
              R"(context.boundary.ks: expected a number in [0, 100], got "abc")");
    EXPECT_EQ(errorOf(R"({"version": 1, "sampling": {"jitter": 1}})"),
              "sampling.jitter: expected true or false, got 1");
    EXPECT_EQ(errorOf(R"({"version": 1, "camera": {"eye_mm": [1, 2]}})"),
              "camera.eye_mm: expected an array of 3 numbers, got [1,2]");
    EXPECT_EQ(errorOf(R"({"version": 1, "context": []})"), "context: expected an object, got []");
    EXPECT_EQ(errorOf(R"({"version": 1, "skip": {"brick_size": 8.5}})"),
              "skip.brick_size: expected an integer in [2, 64], got 8.5");
}

TEST(PresetIo, StepAutoRoundTripsAndOtherStringsAreRefused) {
    const PresetLoad a =
        parsePreset(R"({"version": 1, "sampling": {"step_mm": "auto"}})", "auto.json");
    EXPECT_TRUE(a.preset.settings.sampling.stepAuto);
    const PresetLoad back = parsePreset(presetToJson(a.preset), "back.json");
    EXPECT_TRUE(back.preset.settings.sampling.stepAuto);
    const PresetLoad mm =
        parsePreset(R"({"version": 1, "sampling": {"step_mm": 0.25}})", "mm.json");
    EXPECT_FALSE(mm.preset.settings.sampling.stepAuto);
    EXPECT_EQ(mm.preset.settings.sampling.stepMm, 0.25f);
    EXPECT_EQ(
        errorOf(R"({"version": 1, "sampling": {"step_mm": "fine"}})"),
        R"(sampling.step_mm: expected a number in [1e-06, 10000] (mm) or "auto", got "fine")");
    // --set overrides reach it too.
    EXPECT_TRUE(parsePreset(R"({"version": 1})", "o.json", {"sampling.step_mm=auto"})
                    .preset.settings.sampling.stepAuto);
}

TEST(PresetIo, UnknownEnumsListTheValidNames) {
    EXPECT_EQ(errorOf(R"({"version": 1, "context": {"mode": "mip"}})"),
              R"(context.mode: expected one of boundary, dmip, iso, dvr, off; got "mip")");
    EXPECT_NE(
        errorOf(R"({"version": 1, "focal": {"shape": {"kind": "cone"}}})")
            .find("focal.shape.kind: expected one of sphere, ellipsoid, box, cylinder, wedge"),
        std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "camera": {"projection": "fisheye"}})")
                  .find("perspective, orthographic"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "context": {"tf": "ct-lungs"}})").find("anchor-vtk"),
              std::string::npos);
}

TEST(PresetIo, OutOfRangeValuesAreRefusedNamingTheField) {
    EXPECT_EQ(errorOf(R"({"version": 1, "sampling": {"step_mm": -1}})"),
              "sampling.step_mm: expected a number in [1e-06, 10000], got -1");
    EXPECT_EQ(
        errorOf(
            R"({"version": 1, "context": {"tf": {"points": [{"value_hu": 0}, {"value_hu": 5, "alpha": 2}]}}})"),
        "context.tf.points[1].alpha: expected a number in [0, 1], got 2");
    EXPECT_EQ(
        errorOf(
            R"({"version": 1, "focal": {"tf": {"points": [{"value_hu": 10}, {"value_hu": 5}]}}})"),
        "focal.tf.points[1].value_hu: expected a number >= 10 (points are sorted by value), got 5");
    EXPECT_EQ(
        errorOf(R"({"version": 1, "context": {"tf": {"objects": [{"lo_hu": 5, "hi_hu": 1}]}}})"),
        "context.tf.objects[0].hi_hu: expected a number >= lo_hu (5), got 1");
    EXPECT_EQ(errorOf(R"({"version": 1, "focal": {"outline_colour": [0, 2, 0]}})"),
              "focal.outline_colour[1]: expected a number in [0, 1], got 2");
    EXPECT_EQ(errorOf(R"({"version": 1, "camera": {"fov_y_deg": 180}})"),
              "camera.fov_y_deg: expected a number in (0, 180), got 180");
    EXPECT_EQ(
        errorOf(
            R"({"version": 1, "camera": {"placement": "explicit", "eye_mm": [0, 0, 0], "target_mm": [0, 0, 0]}})"),
        "camera: eye and target coincide: no view direction");
    EXPECT_EQ(errorOf(R"({"version": 1, "context": {"dmip": {"window_lo": 10, "window_hi": 10}}})"),
              "context.dmip.window_hi: expected a number > window_lo (10), got 10");
    EXPECT_EQ(errorOf(R"({"version": 1, "focal": {"shape": {"size_mm": [1, -1, 1]}}})"),
              "focal.shape.size_mm[1]: expected a number >= 0, got -1");
}

TEST(PresetIo, VersionMismatchIsRefused) {
    EXPECT_EQ(errorOf(R"({"name": "x"})"), "version: missing (expected an integer from 1 to 1)");
    EXPECT_EQ(errorOf(R"({"version": 0})"), "version: expected an integer from 1 to 1, got 0");
    EXPECT_EQ(errorOf(R"({"version": "1"})"),
              R"(version: expected an integer from 1 to 1, got "1")");
    EXPECT_EQ(errorOf(R"({"version": 1})", {"version=3"}),
              "version: expected 1 (the schema this build reads), got 3");
    EXPECT_NE(errorOf("{\"version\": 1,").find("malformed JSON"), std::string::npos);
    EXPECT_EQ(errorOf("[1, 2]"), "(top level): expected a JSON object, got [1,2]");
    EXPECT_THROW(loadPreset("/nonexistent/focal/p.json"), IoError);
}

TEST(PresetIo, OverridesSetFieldsByPath) {
    const PresetLoad l =
        parsePreset(R"({"version": 1})", "o.json",
                    {"context.boundary.ks=2.5", "context.mode=dmip", "sampling.jitter=false",
                     "camera.eye_mm=[1,2,3]", "context.tf=ct-bone"});
    EXPECT_EQ(l.preset.settings.context.boundary.ks, 2.5f);
    EXPECT_EQ(l.preset.settings.context.mode, ContextMode::Dmip);
    EXPECT_FALSE(l.preset.settings.sampling.jitter);
    EXPECT_EQ(l.preset.camera.eyeMm, dvec3(1.0, 2.0, 3.0));
    EXPECT_EQ(l.preset.contextTf.name, "ct-bone");
    EXPECT_EQ(errorOf(R"({"version": 1})", {"context.boundary.kx=1"}),
              "--set context.boundary.kx=1: unknown key context.boundary.kx, did you mean "
              "context.boundary.kn?");
    EXPECT_EQ(errorOf(R"({"version": 1})", {"context.boundary.ks=abc"}),
              R"(context.boundary.ks: expected a number in [0, 100], got "abc")");
    EXPECT_NE(errorOf(R"({"version": 1})", {"novalue"}).find("expected key=value"),
              std::string::npos);
}

TEST(PresetIo, TransferFunctionFileRoundTrip) {
    TransferFunction tf = everyFieldChanged().focalTf;
    const std::string text = transferFunctionToJson(tf);
    expectTfEq(tf, parseTransferFunction(text, "tf.json"));
    for (const std::string& name : builtinTransferFunctionNames()) {
        const auto b = builtinTransferFunction(name);
        ASSERT_TRUE(b.has_value());
        expectTfEq(*b, parseTransferFunction(transferFunctionToJson(*b), name));
    }
    EXPECT_FALSE(builtinTransferFunction("nope").has_value());
    EXPECT_THROW(parseTransferFunction(R"({"version": 1})", "t.json"), IoError);
}

TEST(PresetIo, PositionsAreRelativeToTheVolumeCentre) {
    VolumeGeometry g;
    g.dims = ivec3(10, 20, 5);
    g.spacingMm = dvec3(1.0, 0.5, 2.0);
    g.originMm = dvec3(100.0, 200.0, 300.0);
    const auto vol = Volume::fromFloat(g, std::vector<float>(1000, 0.0f));
    const dvec3 c = vol->centreWorld();
    Preset p = everyFieldChanged();
    const Camera cam = resolveCamera(p, *vol, 4.0 / 3.0);
    EXPECT_EQ(cam.eyeMm, p.camera.eyeMm + c);
    EXPECT_EQ(cam.targetMm, p.camera.targetMm + c);
    const FocalShape s = resolveFocalShape(*p.focalShape, *vol);
    EXPECT_EQ(s.pose().centreMm, p.focalShape->pose().centreMm + c);
    p.cameraPlacement = CameraPlacement::Anchor;
    const Camera a = resolveCamera(p, *vol, 1.0);
    EXPECT_EQ(a.targetMm, c);
    EXPECT_NEAR(a.distanceMm(),
                vol->boundingRadiusMm() / std::sin(15.0 * 3.14159265358979 / 180.0) * 1.02, 1e-9);
}

// The shipped presets (presets/ beside the source tree) load without warnings; presets/tf/ holds
// transfer function files. anchor-vtk.json is the VTK-parity anchor frame.
TEST(PresetIo, ShippedPresetsLoadCleanly) {
    const std::filesystem::path root =
        std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "presets";
    ASSERT_TRUE(std::filesystem::exists(root / "anchor-vtk.json")) << root;
    int count = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
        if (e.path().extension() != ".json") {
            continue;
        }
        ++count;
        std::ifstream f(e.path());
        const std::string text((std::istreambuf_iterator<char>(f)),
                               std::istreambuf_iterator<char>());
        std::vector<std::string> warnings;
        if (e.path().parent_path().filename() == "tf") {
            EXPECT_TRUE(
                parseTransferFunction(text, e.path().string(), &warnings).validate().empty());
        } else {
            warnings = loadPreset(e.path()).warnings;
        }
        EXPECT_TRUE(warnings.empty()) << e.path() << ": " << warnings.front();
    }
    EXPECT_GE(count, 5);
    const Preset a = loadPreset(root / "anchor-vtk.json").preset;
    EXPECT_EQ(a.settings.context.mode, ContextMode::Dvr);
    EXPECT_FALSE(a.settings.context.shading);
    EXPECT_FALSE(a.settings.focal.enabled);
    EXPECT_FALSE(a.focalShape.has_value());
    EXPECT_EQ(a.image.width, 512);
    EXPECT_EQ(a.image.height, 512);
    EXPECT_EQ(a.image.background, vec3(0.0f));
    EXPECT_EQ(a.cameraPlacement, CameraPlacement::Anchor);
    EXPECT_EQ(a.settings.sampling.stepMm, 0.3715f);
    expectTfEq(a.contextTf, tfPresetAnchorVtk());
}

// ---- Sessions: features, world positions, exact rotation, session facts ----

TEST(PresetIo, FeaturesPositionsAndSessionRoundTrip) {
    Preset p = everyFieldChanged();
    p.features.gradientOperator = GradientOperator::Sobel;
    p.features.sigmaMm = 0.75;
    p.features.tauMode = TauMode::Percentile;
    p.features.tau = 62.5;
    p.features.hysteresis = true;
    p.features.tauLow = 30.0;
    p.features.contourSource = ContourSource::GradientMagnitude;
    p.positions = PositionFrame::World;
    SessionInfo info;
    info.program = "focal 9.9.9";
    info.volumeHash = 0xfedcba9876543210ull;
    info.volumeDims = {64, 32, 16};
    info.volumeSpacingMm = dvec3(0.7, 0.7, 2.5);
    p.session = info;
    const std::string text = presetToJson(p);
    const PresetLoad back = parsePreset(text, "s.json");
    EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();
    expectPresetEq(p, back.preset);
    EXPECT_TRUE(back.preset.features == p.features);
    EXPECT_EQ(back.preset.positions, PositionFrame::World);
    ASSERT_TRUE(back.preset.session.has_value());
    EXPECT_EQ(back.preset.session->program, "focal 9.9.9");
    EXPECT_EQ(back.preset.session->volumeHash, 0xfedcba9876543210ull);
    EXPECT_EQ(back.preset.session->volumeDims[2], 16);
    EXPECT_EQ(back.preset.session->volumeSpacingMm, info.volumeSpacingMm);
    // The quaternion comes back bit for bit (Euler degrees alone would not).
    EXPECT_EQ(back.preset.focalShape->pose().rotation, p.focalShape->pose().rotation);
    EXPECT_EQ(presetToJson(back.preset), text);
}

TEST(PresetIo, SessionLabelVolumeRoundTripsEverySource) {
    SessionInfo info;
    info.program = "focal 9.9.9";
    info.volumeHash = 0x0123456789abcdefull;
    info.volumeDims = {8, 8, 4};
    info.volumeSpacingMm = dvec3(1.0);
    SessionLabels file;
    file.source = SessionLabels::Source::File;
    file.path = "/data/a \"quoted\" \\ back\tslash/\xc3\xa9t\xc3\xa9/labels.nrrd";
    file.contentHash = 0xfedcba9876543210ull;
    for (const SessionLabels& labels : {file, SessionLabels{SessionLabels::Source::Phantom, "", 0},
                                        SessionLabels{SessionLabels::Source::None, "", 0}}) {
        Preset p;
        info.labels = labels;
        p.session = info;
        const std::string text = presetToJson(p);
        const PresetLoad back = parsePreset(text, "s.json");
        EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();
        ASSERT_TRUE(back.preset.session && back.preset.session->labels) << text;
        const SessionLabels& l = *back.preset.session->labels;
        EXPECT_EQ(l.source, labels.source);
        EXPECT_EQ(l.path, labels.path);
        EXPECT_EQ(l.contentHash, labels.contentHash);
        EXPECT_EQ(presetToJson(back.preset), text);
        // Inside the session block, where io's schema keeps it.
        EXPECT_NE(text.find("\"session\": {"), std::string::npos);
        EXPECT_LT(text.find("\"session\": {"), text.find("\"label_volume\": {"));
        EXPECT_LT(text.find("\"label_volume\": {"), text.find("\"positions\""));
    }
    // Only a file has a path and a hash.
    info.labels = SessionLabels{SessionLabels::Source::Phantom, "", 0};
    Preset p;
    p.session = info;
    EXPECT_EQ(presetToJson(p).find("content_hash"), std::string::npos);
    // Not recorded (presets, older sidecars): stays not recorded.
    p.session->labels.reset();
    const std::string text = presetToJson(p);
    EXPECT_EQ(text.find("label_volume"), std::string::npos);
    EXPECT_FALSE(parsePreset(text, "p.json").preset.session->labels.has_value());
    // A relative path (hand-written) is taken from the sidecar's folder; an absolute one as is.
    EXPECT_EQ(sessionLabelFile("/s/shot.session.json", {SessionLabels::Source::File, "l.nrrd", 0}),
              std::filesystem::path("/s/l.nrrd"));
    EXPECT_EQ(sessionLabelFile("/s/shot.session.json", {SessionLabels::Source::File, "/l.nrrd", 0}),
              std::filesystem::path("/l.nrrd"));
}

TEST(PresetIo, SessionLabelVolumeFieldsAreRefusedNamingTheField) {
    auto with = [](const std::string& block) {
        return R"({"version": 1, "session": {"label_volume": )" + block + "}}";
    };
    EXPECT_EQ(errorOf(with("3")), "session.label_volume: expected an object, got 3");
    EXPECT_EQ(errorOf(with(R"({"source": "disk"})")),
              R"(session.label_volume.source: expected one of none, phantom, file; got "disk")");
    EXPECT_EQ(errorOf(with(R"({"source": 1})")),
              "session.label_volume.source: expected one of none, phantom, file; got 1");
    EXPECT_EQ(errorOf(with(R"({"path": "/x"})")),
              "session.label_volume.source: missing (expected one of none, phantom, file)");
    EXPECT_EQ(errorOf(with(R"({"source": "file"})")),
              "session.label_volume.content_hash: missing (a file source needs the label file's "
              "content_hash or path)");
    EXPECT_EQ(errorOf(with(R"({"source": "file", "path": ""})")),
              "session.label_volume.path: expected a non-empty string");
    // What the workbench writes: the hash alone (sessions record no paths).
    EXPECT_EQ(errorOf(with(R"({"source": "file", "content_hash": "00000000000000ab"})")), "");
    EXPECT_EQ(errorOf(with(R"({"source": "file", "path": 7})")),
              "session.label_volume.path: expected a string, got 7");
    EXPECT_EQ(errorOf(with(R"({"source": "file", "path": "/x", "content_hash": "12"})")),
              R"(session.label_volume.content_hash: expected 16 hex digits, got "12")");
    EXPECT_EQ(
        errorOf(with(R"({"source": "file", "path": "/x", "content_hash": "0123456789abcdeg"})")),
        R"(session.label_volume.content_hash: expected 16 hex digits, got "0123456789abcdeg")");
    EXPECT_EQ(errorOf(with(R"({"source": "file", "path": "/x", "content_hash": 12})")),
              "session.label_volume.content_hash: expected a string, got 12");
    // Unknown keys are warned with their path; a path beside another source is ignored, said so.
    const PresetLoad extra =
        parsePreset(with(R"({"source": "none", "colour": [1, {"a": "}"}]})"), "w.json");
    ASSERT_EQ(extra.warnings.size(), 1u);
    EXPECT_EQ(extra.warnings[0], "w.json: unknown key session.label_volume.colour (ignored)");
    EXPECT_EQ(extra.preset.session->labels->source, SessionLabels::Source::None);
    const PresetLoad stray = parsePreset(with(R"({"source": "phantom", "path": "/x"})"), "w.json");
    ASSERT_EQ(stray.warnings.size(), 1u);
    EXPECT_EQ(stray.warnings[0],
              "w.json: session.label_volume.path / content_hash apply to source file only "
              "(ignored)");
    EXPECT_EQ(stray.preset.session->labels->source, SessionLabels::Source::Phantom);
    EXPECT_EQ(stray.preset.session->labels->path, "");
    // The record's one home is the session block: a top-level one is an unknown key.
    const PresetLoad top =
        parsePreset(R"({"version": 1, "label_volume": {"source": "none"}})", "t.json");
    ASSERT_EQ(top.warnings.size(), 1u);
    EXPECT_EQ(top.warnings[0], "t.json: unknown key label_volume (ignored)");
    EXPECT_FALSE(top.preset.session.has_value());
    // --set reaches its fields; an unknown one is refused.
    const PresetLoad set =
        parsePreset(with(R"({"source": "phantom"})"), "o.json",
                    {"session.label_volume.source=file", "session.label_volume.path=/l.nrrd"});
    EXPECT_EQ(set.preset.session->labels->source, SessionLabels::Source::File);
    EXPECT_EQ(set.preset.session->labels->path, "/l.nrrd");
    EXPECT_EQ(errorOf(with(R"({"source": "none"})"), {"session.label_volume.sorce=file"}),
              "--set session.label_volume.sorce=file: unknown key session.label_volume.sorce, did "
              "you mean session.label_volume.source?");
}

TEST(PresetIo, FeatureFieldsAreValidatedByPath) {
    EXPECT_NE(errorOf(R"({"version": 1, "features": {"operator": "roberts"}})")
                  .find("features.operator: expected one of zh, central, sobel"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "features": {"sigma_mm": -1}})").find("features.sigma_mm"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "features": {"tau_mode": "percentile", "tau": 150}})")
                  .find("features.tau: expected a number in [0, 100]"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "features": {"tau": 5, "hysteresis": true,
                          "tau_low": 9}})")
                  .find("features.tau_low: expected a number <= tau"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "positions": "origin"})")
                  .find("positions: expected one of volume-centre, world"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "session": {"volume_hash": "12g"}})")
                  .find("session.volume_hash: expected 16 hex digits"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "session": {"volume_dims": [1, 2.5, 3]}})")
                  .find("session.volume_dims[1]"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "focal": {"shape": {"kind": "sphere",
                          "rotation_quat": [2, 0, 0, 0]}}})")
                  .find("focal.shape.rotation_quat"),
              std::string::npos);
    EXPECT_NE(errorOf(R"({"version": 1, "focal": {"shape": {"kind": "sphere",
                          "rotation_deg": [0, 0, 90], "rotation_quat": [1, 0, 0, 0]}}})")
                  .find("focal.shape.rotation_deg: disagrees with rotation_quat"),
              std::string::npos);
    // Defaults when absent: the paper's features.
    const Preset d = parsePreset(R"({"version": 1})", "d.json").preset;
    EXPECT_TRUE(d.features == FeatureSettings{});
    EXPECT_EQ(d.positions, PositionFrame::VolumeCentre);
    EXPECT_FALSE(d.session.has_value());
}

TEST(PresetIo, WorldPositionsAreUsedAsWritten) {
    const VolumePtr v = Volume::fromInt16(
        VolumeGeometry{ivec3(4, 4, 4), dvec3(1.0), dvec3(100.0, 50.0, -20.0), dmat3(1.0)},
        std::vector<std::int16_t>(64, 0));
    Preset p;
    p.cameraPlacement = CameraPlacement::Explicit;
    p.camera.eyeMm = dvec3(0.1, -300.3, 0.7);
    p.camera.targetMm = dvec3(0.2, 0.3, 0.4);
    Pose pose;
    pose.centreMm = dvec3(1.1, 2.2, 3.3);
    p.focalShape = FocalShape(pose, Sphere{});
    p.positions = PositionFrame::World;
    EXPECT_EQ(resolveCamera(p, *v, 1.0).eyeMm, p.camera.eyeMm);
    EXPECT_EQ(resolveFocalShape(p, *v)->pose().centreMm, pose.centreMm);
    p.positions = PositionFrame::VolumeCentre;
    EXPECT_EQ(resolveCamera(p, *v, 1.0).eyeMm, p.camera.eyeMm + v->centreWorld());
    EXPECT_EQ(resolveFocalShape(p, *v)->pose().centreMm, pose.centreMm + v->centreWorld());
    p.session = SessionInfo{};
    p.session->program = "focal";
    p.session->volumeHash = v->contentHash() ^ 1u;
    p.session->volumeDims = {4, 4, 4};
    p.session->volumeSpacingMm = dvec3(1.0);
    EXPECT_NE(checkSessionVolume(p, *v).find("session.volume_hash"), std::string::npos);
    p.session->volumeHash = v->contentHash();
    EXPECT_EQ(checkSessionVolume(p, *v), "");
}

// ---- The workbench's settings file: lenient, never throws on a field ----

TEST(UserSettingsIo, RoundTripAndLenientFields) {
    UserSettings u;
    u.windowWidth = 1600;
    u.windowHeight = 900;
    u.recentFiles = {"/a/b.nrrd", "phantom"};
    u.panelsOpen = {{"Context", true}, {"Rendering", false}};
    u.windowPreset = "liver";
    u.lastSessionDir = "/tmp/s";
    std::vector<std::string> warnings;
    const UserSettings back = parseUserSettings(userSettingsToJson(u), "u.json", warnings);
    EXPECT_TRUE(warnings.empty());
    EXPECT_EQ(back.windowWidth, 1600);
    EXPECT_EQ(back.windowHeight, 900);
    EXPECT_EQ(back.recentFiles, u.recentFiles);
    EXPECT_EQ(back.panelsOpen, u.panelsOpen);
    EXPECT_EQ(back.windowPreset, "liver");
    EXPECT_EQ(back.lastSessionDir, "/tmp/s");

    warnings.clear();
    const UserSettings bad = parseUserSettings(
        R"({"window_width": "wide", "window_height": 700, "recent_files": [1, 2],
            "panels_open": {"Context": 3}, "window_preset": 5, "zoom": 2})",
        "u.json", warnings);
    EXPECT_EQ(bad.windowWidth, 1280);  // default kept
    EXPECT_EQ(bad.windowHeight, 700);
    EXPECT_TRUE(bad.recentFiles.empty());
    EXPECT_TRUE(bad.panelsOpen.empty());
    EXPECT_EQ(bad.windowPreset, "");
    EXPECT_EQ(warnings.size(), 5u);  // four bad fields and one unknown key
    EXPECT_THROW(parseUserSettings("{not json", "u.json", warnings), IoError);
    EXPECT_THROW(parseUserSettings("[1, 2]", "u.json", warnings), IoError);
}

}  // namespace
}  // namespace focal::io
