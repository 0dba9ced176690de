// Preset JSON reader/writer: every field by name, strict types and ranges, unknown keys warned,
// unknown enum strings refused with the valid names, --set overrides by JSON path. METHOD §0, §3,
// §5-§6. Choices: field names follow RenderSettings::validate() ("context.boundary.ks").
#include "io/preset_io.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/io_error.h"
#include "io/nearest_name.h"
#include "io/preset_upgrade.h"

namespace focal::io {

namespace {

using json = nlohmann::ordered_json;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A key the schema does not know, and the valid key at its level nearest to it ("" if none is).
struct UnknownKey {
    std::string path;
    std::string suggestion;
};

struct Ctx {
    std::string file;
    std::vector<std::string>* warnings;
    std::vector<UnknownKey>* unknownKeys = nullptr;  // what --set is checked against
};

[[noreturn]] void fail(const Ctx& c, const std::string& path, const std::string& msg) {
    throw IoError(c.file, (path.empty() ? std::string("(top level)") : path) + ": " + msg);
}

std::string got(const json& v) {
    std::string s = v.dump();
    if (s.size() > 60) {
        s = s.substr(0, 57) + "...";
    }
    return s;
}

std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
}

std::string num2s(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
}

struct Range {
    double lo = -kInf;
    double hi = kInf;
    bool loOpen = false;
    bool hiOpen = false;
    bool ok(double x) const {
        return std::isfinite(x) && (loOpen ? x > lo : x >= lo) && (hiOpen ? x < hi : x <= hi);
    }
    std::string text() const {
        if (std::isinf(lo) && std::isinf(hi)) {
            return "a finite number";
        }
        if (std::isinf(hi)) {
            return std::string("a number ") + (loOpen ? "> " : ">= ") + num2s(lo);
        }
        if (std::isinf(lo)) {
            return std::string("a number ") + (hiOpen ? "< " : "<= ") + num2s(hi);
        }
        return std::string("a number in ") + (loOpen ? "(" : "[") + num2s(lo) + ", " + num2s(hi) +
               (hiOpen ? ")" : "]");
    }
};
const Range kAny{};
const Range kUnit{0.0, 1.0};
Range atLeast(double lo) {
    return Range{lo, kInf, false, false};
}
Range above(double lo) {
    return Range{lo, kInf, true, false};
}
Range between(double lo, double hi) {
    return Range{lo, hi, false, false};
}

std::string suggestionText(const UnknownKey& k) {
    return k.suggestion.empty() ? std::string() : ", did you mean " + k.suggestion + "?";
}

// An object being read: the JSON value, its path, and the keys it may hold.
class Obj {
public:
    Obj(const Ctx& ctx, const json& j, std::string path, std::vector<std::string> known)
        : m_ctx(ctx), m_j(j), m_path(std::move(path)) {
        if (!j.is_object()) {
            fail(ctx, m_path, "expected an object, got " + got(j));
        }
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (std::find(known.begin(), known.end(), it.key()) != known.end()) {
                continue;
            }
            const std::optional<std::string> near = nearestName(it.key(), known);
            const UnknownKey unknown{join(m_path, it.key()), near ? join(m_path, *near) : ""};
            if (ctx.warnings) {
                ctx.warnings->push_back(ctx.file + ": unknown key " + unknown.path + " (ignored)" +
                                        suggestionText(unknown));
            }
            if (ctx.unknownKeys) {
                ctx.unknownKeys->push_back(unknown);
            }
        }
    }
    const json* get(const char* key) const {
        const auto it = m_j.find(key);
        return it == m_j.end() ? nullptr : &*it;
    }
    std::string at(const char* key) const { return join(m_path, key); }
    const Ctx& ctx() const { return m_ctx; }
    const std::string& path() const { return m_path; }

    template <typename T>
    void number(const char* key, T& out, const Range& r) const {
        if (const json* v = get(key)) {
            if (!v->is_number() || !r.ok(v->get<double>())) {
                fail(m_ctx, at(key), "expected " + r.text() + ", got " + got(*v));
            }
            out = static_cast<T>(v->get<double>());
        }
    }
    void integer(const char* key, int& out, long long lo, long long hi) const {
        long long x = out;
        integer64(key, x, lo, hi);
        out = static_cast<int>(x);
    }
    void integer64(const char* key, long long& out, long long lo, long long hi) const {
        if (const json* v = get(key)) {
            const bool isInt = v->is_number_integer() ||
                               (v->is_number_float() && std::isfinite(v->get<double>()) &&
                                std::floor(v->get<double>()) == v->get<double>() &&
                                std::abs(v->get<double>()) < 9e15);
            const long long x =
                isInt ? (v->is_number_integer() ? v->get<long long>()
                                                : static_cast<long long>(v->get<double>()))
                      : 0;
            if (!isInt || x < lo || x > hi) {
                fail(m_ctx, at(key),
                     "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                         "], got " + got(*v));
            }
            out = x;
        }
    }
    void boolean(const char* key, bool& out) const {
        if (const json* v = get(key)) {
            if (!v->is_boolean()) {
                fail(m_ctx, at(key), "expected true or false, got " + got(*v));
            }
            out = v->get<bool>();
        }
    }
    void string(const char* key, std::string& out) const {
        if (const json* v = get(key)) {
            if (!v->is_string()) {
                fail(m_ctx, at(key), "expected a string, got " + got(*v));
            }
            out = v->get<std::string>();
        }
    }
    template <typename V>
    void vec(const char* key, V& out, const Range& r) const {
        if (const json* v = get(key)) {
            constexpr int n = V::length();
            const std::string want = "expected an array of " + std::to_string(n) + " numbers";
            if (!v->is_array() || v->size() != static_cast<std::size_t>(n)) {
                fail(m_ctx, at(key), want + ", got " + got(*v));
            }
            for (int i = 0; i < n; ++i) {
                const json& e = (*v)[static_cast<std::size_t>(i)];
                if (!e.is_number() || !r.ok(e.get<double>())) {
                    fail(m_ctx, at(key) + "[" + std::to_string(i) + "]",
                         "expected " + r.text() + ", got " + got(e));
                }
                out[i] = static_cast<typename V::value_type>(e.get<double>());
            }
        }
    }
    template <typename E>
    void enumeration(const char* key, E& out,
                     const std::function<std::optional<E>(std::string_view)>& parse,
                     const std::string& names) const {
        if (const json* v = get(key)) {
            std::optional<E> e;
            if (v->is_string()) {
                e = parse(v->get<std::string>());
            }
            if (!e) {
                fail(m_ctx, at(key), "expected one of " + names + "; got " + got(*v));
            }
            out = *e;
        }
    }

private:
    const Ctx& m_ctx;
    const json& m_j;
    std::string m_path;
};

template <typename E>
std::string namesOf(std::initializer_list<E> values) {
    std::string s;
    for (E e : values) {
        if (!s.empty()) {
            s += ", ";
        }
        s += std::string(toString(e));
    }
    return s;
}

// A float as the double of its shortest decimal form, so files say 0.55 rather than
// 0.550000011920929; reading that back as double and narrowing gives the same float.
json jf(float f) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof(buf), f);
    return std::strtod(std::string(buf, r.ptr).c_str(), nullptr);
}

json vec2j(const vec3& v) {
    return json::array({jf(v.x), jf(v.y), jf(v.z)});
}
json vec2j(const dvec3& v) {
    return json::array({v.x, v.y, v.z});
}

// ---- Transfer functions ----

json tfToJ(const TransferFunction& tf) {
    json j;
    j["name"] = tf.name;
    j["h_ref_mm"] = jf(tf.hRefMm);
    j["outside_objects"] = std::string(toString(tf.outside));
    json pts = json::array();
    for (const TfPoint& p : tf.points) {
        pts.push_back(
            {{"value_hu", jf(p.valueHu)}, {"colour", vec2j(p.colour)}, {"alpha", jf(p.alpha)}});
    }
    j["points"] = pts;
    json objs = json::array();
    for (const TfObject& o : tf.objects) {
        json oj;
        oj["name"] = o.name;
        oj["kind"] = std::string(toString(o.kind));
        if (o.kind == TfObjectKind::HuInterval) {
            oj["lo_hu"] = jf(o.loHu);
            oj["hi_hu"] = jf(o.hiHu);
            oj["soft_edge_hu"] = jf(o.softEdgeHu);
        } else {
            oj["label"] = o.label;
        }
        oj["colour"] = vec2j(o.colour);
        oj["opacity"] = jf(o.opacity);
        oj["enabled"] = o.enabled;
        objs.push_back(oj);
    }
    j["objects"] = objs;
    return j;
}

TransferFunction tfFromJ(const Ctx& c, const json& j, const std::string& path) {
    if (j.is_string()) {
        if (auto tf = builtinTransferFunction(j.get<std::string>())) {
            return *tf;
        }
        std::string names;
        for (const auto& n : builtinTransferFunctionNames()) {
            names += (names.empty() ? "" : ", ") + n;
        }
        fail(c, path, "expected a transfer function object or one of " + names + "; got " + got(j));
    }
    const Obj o(c, j, path, {"name", "h_ref_mm", "outside_objects", "points", "objects"});
    TransferFunction tf;
    o.string("name", tf.name);
    o.number("h_ref_mm", tf.hRefMm, above(0.0));
    o.enumeration<OutsideObjects>("outside_objects", tf.outside, outsideObjectsFromString,
                                  namesOf({OutsideObjects::BaseTf, OutsideObjects::Transparent}));
    if (const json* pts = o.get("points")) {
        if (!pts->is_array()) {
            fail(c, o.at("points"), "expected an array of control points, got " + got(*pts));
        }
        for (std::size_t i = 0; i < pts->size(); ++i) {
            const std::string at = o.at("points") + "[" + std::to_string(i) + "]";
            const Obj p(c, (*pts)[i], at, {"value_hu", "colour", "alpha"});
            TfPoint tp;
            if (!p.get("value_hu")) {
                fail(c, p.at("value_hu"), "missing (every control point needs a value)");
            }
            p.number("value_hu", tp.valueHu, kAny);
            p.vec("colour", tp.colour, kUnit);
            p.number("alpha", tp.alpha, kUnit);
            if (!tf.points.empty() && tp.valueHu < tf.points.back().valueHu) {
                fail(c, p.at("value_hu"),
                     "expected a number >= " + num2s(tf.points.back().valueHu) +
                         " (points are sorted by value), got " + num2s(tp.valueHu));
            }
            tf.points.push_back(tp);
        }
    }
    if (const json* objs = o.get("objects")) {
        if (!objs->is_array()) {
            fail(c, o.at("objects"), "expected an array of objects, got " + got(*objs));
        }
        for (std::size_t i = 0; i < objs->size(); ++i) {
            const std::string at = o.at("objects") + "[" + std::to_string(i) + "]";
            const Obj p(c, (*objs)[i], at,
                        {"name", "kind", "lo_hu", "hi_hu", "soft_edge_hu", "label", "colour",
                         "opacity", "enabled"});
            TfObject to;
            p.string("name", to.name);
            p.enumeration<TfObjectKind>("kind", to.kind, tfObjectKindFromString,
                                        namesOf({TfObjectKind::HuInterval, TfObjectKind::Label}));
            p.number("lo_hu", to.loHu, kAny);
            p.number("hi_hu", to.hiHu, kAny);
            p.number("soft_edge_hu", to.softEdgeHu, atLeast(0.0));
            p.integer("label", to.label, 0, TransferFunction::kMaxLabel);
            p.vec("colour", to.colour, kUnit);
            p.number("opacity", to.opacity, kUnit);
            p.boolean("enabled", to.enabled);
            if (to.kind == TfObjectKind::HuInterval && to.hiHu < to.loHu) {
                fail(c, p.at("hi_hu"),
                     "expected a number >= lo_hu (" + num2s(to.loHu) + "), got " + num2s(to.hiHu));
            }
            tf.objects.push_back(to);
        }
    }
    const auto errors = tf.validate();  // a last guard: the checks above should catch all
    if (!errors.empty()) {
        fail(c, path, errors.front());
    }
    return tf;
}

// ---- Camera ----

json cameraToJ(CameraPlacement placement, const Camera& cam) {
    json j;
    j["placement"] = std::string(toString(placement));
    j["projection"] = std::string(toString(cam.projection));
    j["eye_mm"] = vec2j(cam.eyeMm);
    j["target_mm"] = vec2j(cam.targetMm);
    j["up"] = vec2j(cam.up);
    j["fov_y_deg"] = cam.fovYDeg;
    j["ortho_height_mm"] = cam.orthoHeightMm;
    j["near_mm"] = cam.nearMm;
    return j;
}

void cameraFromJ(const Ctx& c, const json& j, CameraPlacement& placement, Camera& cam) {
    const Obj o(c, j, "camera",
                {"placement", "projection", "eye_mm", "target_mm", "up", "fov_y_deg",
                 "ortho_height_mm", "near_mm"});
    o.enumeration<CameraPlacement>(
        "placement", placement, cameraPlacementFromString,
        namesOf({CameraPlacement::Explicit, CameraPlacement::Anchor, CameraPlacement::Fit}));
    o.enumeration<Projection>("projection", cam.projection, projectionFromString,
                              namesOf({Projection::Perspective, Projection::Orthographic}));
    o.vec("eye_mm", cam.eyeMm, kAny);
    o.vec("target_mm", cam.targetMm, kAny);
    o.vec("up", cam.up, kAny);
    o.number("fov_y_deg", cam.fovYDeg, Range{0.0, 180.0, true, true});
    o.number("ortho_height_mm", cam.orthoHeightMm, above(0.0));
    o.number("near_mm", cam.nearMm, kAny);
    if (placement != CameraPlacement::Anchor) {
        if (auto why = cam.validate()) {
            fail(c, "camera", *why);
        }
    }
}

// ---- Focal shape ----

json shapeToJ(const FocalShape& s) {
    json j;
    j["kind"] = std::string(toString(s.kind()));
    j["centre_mm"] = vec2j(s.pose().centreMm);
    j["size_mm"] = vec2j(s.pose().sizeMm);
    j["rotation_deg"] = vec2j(eulerDegFromRotation(s.pose().rotation));
    const glm::dquat& q = s.pose().rotation;
    j["rotation_quat"] = json::array({q.w, q.x, q.y, q.z});
    if (const auto* w = std::get_if<Wedge>(&s.params())) {
        j["opening_deg"] = w->openingDeg;
        j["profile"] = std::string(toString(w->profile));
    }
    return j;
}

FocalShape shapeFromJ(const Ctx& c, const json& j, const std::string& path) {
    const Obj o(c, j, path,
                {"kind", "centre_mm", "size_mm", "rotation_deg", "rotation_quat", "opening_deg",
                 "profile"});
    ShapeKind kind = ShapeKind::Sphere;
    o.enumeration<ShapeKind>("kind", kind, shapeKindFromString,
                             namesOf({ShapeKind::Sphere, ShapeKind::Ellipsoid, ShapeKind::Box,
                                      ShapeKind::Cylinder, ShapeKind::Wedge}));
    Pose pose;
    dvec3 rotDeg(0.0);
    o.vec("centre_mm", pose.centreMm, kAny);
    o.vec("size_mm", pose.sizeMm, atLeast(0.0));
    o.vec("rotation_deg", rotDeg, kAny);
    pose.rotation = rotationFromEulerDeg(rotDeg);
    // The exact quaternion (sessions): Euler degrees in decimal do not give the same bits back.
    if (o.get("rotation_quat")) {
        glm::dvec4 q(1.0, 0.0, 0.0, 0.0);
        o.vec("rotation_quat", q, between(-1.0, 1.0));
        const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
        if (!(std::abs(norm - 1.0) <= 1e-6)) {
            fail(c, o.at("rotation_quat"),
                 "expected a unit quaternion [w, x, y, z], got one of length " + num2s(norm));
        }
        const glm::dquat fromQuat(q.x, q.y, q.z, q.w);
        if (o.get("rotation_deg") && !(std::abs(glm::dot(fromQuat, pose.rotation)) >= 1.0 - 1e-9)) {
            fail(c, o.at("rotation_deg"),
                 "disagrees with rotation_quat (edit one and delete the other)");
        }
        pose.rotation = fromQuat;
    }
    Wedge wedge;
    o.number("opening_deg", wedge.openingDeg, between(0.0, 180.0));
    o.enumeration<WedgeProfile>("profile", wedge.profile, wedgeProfileFromString,
                                namesOf({WedgeProfile::Sector, WedgeProfile::Prism}));
    if (kind != ShapeKind::Wedge && (o.get("opening_deg") || o.get("profile")) && c.warnings) {
        c.warnings->push_back(c.file + ": " + path +
                              ".opening_deg / profile apply to a wedge only (ignored)");
    }
    ShapeParams params = shapeParamsFor(kind, wedge);
    return FocalShape(pose, params);
}

// ---- Settings ----

json isoToJ(const IsoSettings& s) {
    return {{"value", jf(s.valueHu)}, {"colour", vec2j(s.colour)}, {"opacity", jf(s.opacity)}};
}

void isoFromJ(const Ctx& c, const json& j, const std::string& path, IsoSettings& s) {
    const Obj o(c, j, path, {"value", "colour", "opacity"});
    o.number("value", s.valueHu, kAny);
    o.vec("colour", s.colour, kUnit);
    o.number("opacity", s.opacity, kUnit);
}

// ---- Features (METHOD §2) ----

json featuresToJ(const FeatureSettings& f) {
    return {{"operator", toString(f.gradientOperator)},
            {"sigma_mm", f.sigmaMm},
            {"tau_mode", toString(f.tauMode)},
            {"tau", f.tau},
            {"hysteresis", f.hysteresis},
            {"tau_low", f.tauLow},
            {"contour_source", toString(f.contourSource)}};
}

void featuresFromJ(const Ctx& c, const json& j, FeatureSettings& f) {
    const Obj o(
        c, j, "features",
        {"operator", "sigma_mm", "tau_mode", "tau", "hysteresis", "tau_low", "contour_source"});
    o.enumeration<GradientOperator>("operator", f.gradientOperator, gradientOperatorFromString,
                                    namesOf({GradientOperator::ZuckerHummel,
                                             GradientOperator::Central, GradientOperator::Sobel}));
    o.number("sigma_mm", f.sigmaMm, between(0.0, 100.0));
    o.enumeration<TauMode>("tau_mode", f.tauMode, tauModeFromString,
                           namesOf({TauMode::Absolute, TauMode::Percentile, TauMode::Auto}));
    const Range tauRange = f.tauMode == TauMode::Percentile ? between(0.0, 100.0) : atLeast(0.0);
    o.number("tau", f.tau, tauRange);
    o.boolean("hysteresis", f.hysteresis);
    o.number("tau_low", f.tauLow, tauRange);
    // Auto with tau 0 means the default k; autoTau keeps the low tau at or below the high one.
    const bool defaultAutoK = f.tauMode == TauMode::Auto && f.tau == 0.0;
    if (f.hysteresis && f.tauLow > f.tau && !defaultAutoK) {
        fail(c, o.at("tau_low"),
             "expected a number <= tau (" + num2s(f.tau) + ") with hysteresis, got " +
                 num2s(f.tauLow));
    }
    o.enumeration<ContourSource>("contour_source", f.contourSource, contourSourceFromString,
                                 namesOf({ContourSource::Value, ContourSource::GradientMagnitude}));
}

// ---- Session facts ----

json labelsToJ(const SessionLabels& l) {
    json j;
    j["source"] = std::string(toString(l.source));
    if (l.source == SessionLabels::Source::File) {  // none and phantom have no file
        if (!l.path.empty()) {  // hand-written sessions only: the workbench records no paths
            j["path"] = l.path;
        }
        j["content_hash"] = hashToHex(l.contentHash);
    }
    return j;
}

// A 64-bit hash written as 16 hex digits (a JSON number would lose bits above 2^53).
void hexHash(const Obj& o, const char* key, std::uint64_t& out) {
    std::string hex;
    o.string(key, hex);
    if (o.get(key)) {
        const auto r = std::from_chars(hex.data(), hex.data() + hex.size(), out, 16);
        if (hex.size() != 16 || r.ec != std::errc() || r.ptr != hex.data() + hex.size()) {
            fail(o.ctx(), o.at(key), "expected 16 hex digits, got \"" + hex + "\"");
        }
    }
}

SessionLabels labelsFromJ(const Ctx& c, const json& j, const std::string& path) {
    const Obj o(c, j, path, {"source", "path", "content_hash"});
    SessionLabels l;
    if (!o.get("source")) {
        fail(c, o.at("source"),
             "missing (expected one of " +
                 namesOf({SessionLabels::Source::None, SessionLabels::Source::Phantom,
                          SessionLabels::Source::File}) +
                 ")");
    }
    o.enumeration<SessionLabels::Source>(
        "source", l.source, sessionLabelSourceFromString,
        namesOf({SessionLabels::Source::None, SessionLabels::Source::Phantom,
                 SessionLabels::Source::File}));
    o.string("path", l.path);
    hexHash(o, "content_hash", l.contentHash);
    if (l.source == SessionLabels::Source::File) {
        // The workbench writes the content hash only (no path: a path can carry patient
        // identifiers); a hand-written session may name the file instead.
        if (o.get("path") && l.path.empty()) {
            fail(c, o.at("path"), "expected a non-empty string");
        }
        if (l.path.empty() && l.contentHash == 0) {
            fail(c, o.at("content_hash"),
                 "missing (a file source needs the label file's content_hash or path)");
        }
    } else if (o.get("path") || o.get("content_hash")) {
        if (c.warnings) {
            c.warnings->push_back(c.file + ": " + path +
                                  ".path / content_hash apply to source file only (ignored)");
        }
        l.path.clear();
        l.contentHash = 0;
    }
    return l;
}

json sessionToJ(const SessionInfo& s) {
    json j = {{"program", s.program},
              {"volume_hash", hashToHex(s.volumeHash)},
              {"volume_dims", json::array({s.volumeDims[0], s.volumeDims[1], s.volumeDims[2]})},
              {"volume_spacing_mm", vec2j(s.volumeSpacingMm)}};
    if (s.labels) {
        j["label_volume"] = labelsToJ(*s.labels);
    }
    if (s.render) {
        j["render"] = {{"backend", s.render->backend}, {"drawn_by", s.render->drawnBy}};
    }
    if (!s.measurements.empty()) {
        json list = json::array();
        for (const SessionMeasurement& m : s.measurements) {  // length_mm: for readers only
            list.push_back({{"name", m.name},
                            {"a_mm", vec2j(m.aMm)},
                            {"b_mm", vec2j(m.bMm)},
                            {"length_mm", glm::distance(m.aMm, m.bMm)}});
        }
        j["measurements"] = std::move(list);
    }
    return j;
}

std::vector<SessionMeasurement> measurementsFromJ(const Ctx& c, const json& j,
                                                  const std::string& path) {
    if (!j.is_array()) {
        fail(c, path, "expected an array of measurements, got " + got(j));
    }
    std::vector<SessionMeasurement> out;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const Obj o(c, j[i], path + "[" + std::to_string(i) + "]",
                    {"name", "a_mm", "b_mm", "length_mm"});
        SessionMeasurement m;
        o.string("name", m.name);
        for (const char* key : {"a_mm", "b_mm"}) {
            if (!o.get(key)) {
                fail(c, o.at(key), "missing (expected an array of 3 numbers, world mm)");
            }
        }
        o.vec("a_mm", m.aMm, kAny);
        o.vec("b_mm", m.bMm, kAny);
        double lengthMm = 0.0;  // recomputed from the points; checked as a number only
        o.number("length_mm", lengthMm, atLeast(0.0));
        out.push_back(std::move(m));
    }
    return out;
}

SessionInfo sessionFromJ(const Ctx& c, const json& j) {
    const Obj o(c, j, "session",
                {"program", "volume_hash", "volume_dims", "volume_spacing_mm", "label_volume",
                 "render", "measurements"});
    SessionInfo s;
    o.string("program", s.program);
    hexHash(o, "volume_hash", s.volumeHash);
    if (const json* d = o.get("volume_dims")) {
        if (!d->is_array() || d->size() != 3) {
            fail(c, o.at("volume_dims"), "expected an array of 3 integers, got " + got(*d));
        }
        for (std::size_t a = 0; a < 3; ++a) {
            const json& e = (*d)[a];
            if (!e.is_number_integer() || e.get<long long>() < 1 ||
                e.get<long long>() > (1 << 20)) {
                fail(c, o.at("volume_dims") + "[" + std::to_string(a) + "]",
                     "expected an integer in [1, 1048576], got " + got(e));
            }
            s.volumeDims[a] = static_cast<int>(e.get<long long>());
        }
    }
    o.vec("volume_spacing_mm", s.volumeSpacingMm, above(0.0));
    if (const json* l = o.get("label_volume")) {
        s.labels = labelsFromJ(c, *l, o.at("label_volume"));
    }
    if (const json* r = o.get("render")) {
        const Obj ro(c, *r, o.at("render"), {"backend", "drawn_by"});
        SessionInfo::Render render;
        ro.string("backend", render.backend);
        ro.string("drawn_by", render.drawnBy);
        s.render = render;
    }
    if (const json* m = o.get("measurements")) {
        s.measurements = measurementsFromJ(c, *m, o.at("measurements"));
    }
    return s;
}

json presetToJ(const Preset& p) {
    const RenderSettings& s = p.settings;
    json j;
    j["version"] = kPresetVersion;
    j["name"] = p.name;
    j["description"] = p.description;
    if (p.session) {
        j["session"] = sessionToJ(*p.session);
    }
    j["positions"] = std::string(toString(p.positions));
    j["image"] = {{"width", p.image.width},
                  {"height", p.image.height},
                  {"background", vec2j(p.image.background)}};
    j["camera"] = cameraToJ(p.cameraPlacement, p.camera);
    j["sampling"] = {{"step_mm", s.sampling.stepAuto ? json("auto") : json(jf(s.sampling.stepMm))},
                     {"jitter", s.sampling.jitter},
                     {"early_termination", jf(s.sampling.earlyTerminationEps)},
                     {"reference", s.sampling.reference},
                     {"seed", s.sampling.seed}};
    const auto& cx = s.context;
    j["context"] = {
        {"mode", std::string(toString(cx.mode))},
        {"front", std::string(toString(cx.front))},
        {"ghost", jf(cx.ghostFactor)},
        {"shading", cx.shading},
        {"boundary",
         {{"kn", jf(cx.boundary.kn)},
          {"ks", jf(cx.boundary.ks)},
          {"n", jf(cx.boundary.n)},
          {"soft_mask", cx.boundary.softMask}}},
        {"dmip",
         {{"kd", jf(cx.dmip.kd)},
          {"window_lo", jf(cx.dmip.windowLoHu)},
          {"window_hi", jf(cx.dmip.windowHiHu)},
          {"opacity_scale", jf(cx.dmip.opacityScale)},
          {"colour_lo", vec2j(cx.dmip.colourLo)},
          {"colour_hi", vec2j(cx.dmip.colourHi)}}},
        {"iso", isoToJ(cx.iso)},
        {"tf", tfToJ(p.contextTf)},
    };
    const auto& f = s.focal;
    j["focal"] = {
        {"enabled", f.enabled},
        {"mode", std::string(toString(f.mode))},
        {"shading", f.shading},
        {"iso", isoToJ(f.iso)},
        {"mip", {{"opacity_scale", jf(f.mip.opacityScale)}}},
        {"outline_width_px", jf(f.outlineWidthPx)},
        {"outline_colour", vec2j(f.outlineColour)},
        {"tf", tfToJ(p.focalTf)},
    };
    if (p.focalShape) {
        j["focal"]["shape"] = shapeToJ(*p.focalShape);
    }
    j["skip"] = {{"bricks", s.skip.bricks}, {"brick_size", s.skip.brickSize}};
    j["lighting"] = {{"ambient", jf(s.lighting.ambient)},
                     {"diffuse", jf(s.lighting.diffuse)},
                     {"specular", jf(s.lighting.specular)},
                     {"shininess", jf(s.lighting.shininess)}};
    j["debug"] = std::string(toString(s.debug));
    j["features"] = featuresToJ(p.features);
    return j;
}

// upgradeSchema has brought every file to kPresetVersion; only `--set version=...` gets here wrong.
void checkVersion(const Ctx& c, const json& root) {
    const auto it = root.find("version");
    if (it == root.end()) {
        fail(c, "version", "missing (expected " + std::to_string(kPresetVersion) + ")");
    }
    if (!it->is_number_integer() || it->get<long long>() != kPresetVersion) {
        fail(c, "version",
             "expected " + std::to_string(kPresetVersion) + " (the schema this build reads), got " +
                 got(*it));
    }
}

Preset presetFromJ(const Ctx& c, const json& root) {
    if (!root.is_object()) {
        fail(c, "", "expected a JSON object, got " + got(root));
    }
    checkVersion(c, root);
    const Obj top(c, root, "",
                  {"version", "name", "description", "session", "positions", "image", "camera",
                   "sampling", "context", "focal", "skip", "lighting", "debug", "features"});
    Preset p;
    RenderSettings& s = p.settings;
    top.string("name", p.name);
    top.string("description", p.description);
    if (const json* v = top.get("session")) {
        p.session = sessionFromJ(c, *v);
    }
    top.enumeration<PositionFrame>("positions", p.positions, positionFrameFromString,
                                   namesOf({PositionFrame::VolumeCentre, PositionFrame::World}));
    if (const json* v = top.get("features")) {
        featuresFromJ(c, *v, p.features);
    }
    if (const json* v = top.get("image")) {
        const Obj o(c, *v, "image", {"width", "height", "background"});
        o.integer("width", p.image.width, 1, 16384);
        o.integer("height", p.image.height, 1, 16384);
        o.vec("background", p.image.background, kUnit);
    }
    if (const json* v = top.get("camera")) {
        cameraFromJ(c, *v, p.cameraPlacement, p.camera);
    }
    if (const json* v = top.get("sampling")) {
        const Obj o(c, *v, "sampling",
                    {"step_mm", "jitter", "early_termination", "reference", "seed"});
        // "auto": the context mode's default step (defaultStepVoxels x s_min); else h in mm.
        if (const json* step = o.get("step_mm"); step != nullptr && step->is_string()) {
            if (*step != "auto") {
                fail(c, o.at("step_mm"),
                     "expected " + between(1e-6, 1e4).text() + " (mm) or \"auto\", got " +
                         got(*step));
            }
            s.sampling.stepAuto = true;
        } else if (step != nullptr) {
            s.sampling.stepAuto = false;
            o.number("step_mm", s.sampling.stepMm, between(1e-6, 1e4));
        }
        o.boolean("jitter", s.sampling.jitter);
        o.number("early_termination", s.sampling.earlyTerminationEps, kUnit);
        o.boolean("reference", s.sampling.reference);
        long long seed = s.sampling.seed;
        o.integer64("seed", seed, 0, 4294967295LL);
        s.sampling.seed = static_cast<std::uint32_t>(seed);
    }
    if (const json* v = top.get("context")) {
        const Obj o(c, *v, "context",
                    {"mode", "front", "ghost", "shading", "boundary", "dmip", "iso", "tf"});
        auto& cx = s.context;
        o.enumeration<ContextMode>("mode", cx.mode, contextModeFromString,
                                   validNames<ContextMode>());
        o.enumeration<FrontTreatment>("front", cx.front, frontTreatmentFromString,
                                      validNames<FrontTreatment>());
        o.number("ghost", cx.ghostFactor, kUnit);
        o.boolean("shading", cx.shading);
        if (const json* b = o.get("boundary")) {
            const Obj ob(c, *b, "context.boundary", {"kn", "ks", "n", "soft_mask"});
            ob.number("kn", cx.boundary.kn, between(0.0, 100.0));
            ob.number("ks", cx.boundary.ks, between(0.0, 100.0));
            ob.number("n", cx.boundary.n, between(0.0, 256.0));
            ob.boolean("soft_mask", cx.boundary.softMask);
        }
        if (const json* d = o.get("dmip")) {
            const Obj od(
                c, *d, "context.dmip",
                {"kd", "window_lo", "window_hi", "opacity_scale", "colour_lo", "colour_hi"});
            od.number("kd", cx.dmip.kd, kUnit);
            od.number("window_lo", cx.dmip.windowLoHu, kAny);
            od.number("window_hi", cx.dmip.windowHiHu, kAny);
            od.number("opacity_scale", cx.dmip.opacityScale, kUnit);
            od.vec("colour_lo", cx.dmip.colourLo, kUnit);
            od.vec("colour_hi", cx.dmip.colourHi, kUnit);
            if (!(cx.dmip.windowHiHu > cx.dmip.windowLoHu)) {
                fail(c, "context.dmip.window_hi",
                     "expected a number > window_lo (" + num2s(cx.dmip.windowLoHu) + "), got " +
                         num2s(cx.dmip.windowHiHu));
            }
        }
        if (const json* i = o.get("iso")) {
            isoFromJ(c, *i, "context.iso", cx.iso);
        }
        if (const json* t = o.get("tf")) {
            p.contextTf = tfFromJ(c, *t, "context.tf");
        }
    }
    if (const json* v = top.get("focal")) {
        const Obj o(c, *v, "focal",
                    {"enabled", "mode", "shading", "iso", "mip", "outline_width_px",
                     "outline_colour", "tf", "shape"});
        auto& f = s.focal;
        o.boolean("enabled", f.enabled);
        o.enumeration<FocalMode>("mode", f.mode, focalModeFromString, validNames<FocalMode>());
        o.boolean("shading", f.shading);
        if (const json* i = o.get("iso")) {
            isoFromJ(c, *i, "focal.iso", f.iso);
        }
        if (const json* m = o.get("mip")) {
            const Obj om(c, *m, "focal.mip", {"opacity_scale"});
            om.number("opacity_scale", f.mip.opacityScale, kUnit);
        }
        o.number("outline_width_px", f.outlineWidthPx, between(0.0, 16.0));
        o.vec("outline_colour", f.outlineColour, kUnit);
        if (const json* t = o.get("tf")) {
            p.focalTf = tfFromJ(c, *t, "focal.tf");
        }
        if (const json* sh = o.get("shape")) {
            if (!sh->is_null()) {
                p.focalShape = shapeFromJ(c, *sh, "focal.shape");
            }
        }
    }
    if (const json* v = top.get("skip")) {
        const Obj o(c, *v, "skip", {"bricks", "brick_size"});
        o.boolean("bricks", s.skip.bricks);
        o.integer("brick_size", s.skip.brickSize, 2, 64);
    }
    if (const json* v = top.get("lighting")) {
        const Obj o(c, *v, "lighting", {"ambient", "diffuse", "specular", "shininess"});
        o.number("ambient", s.lighting.ambient, kUnit);
        o.number("diffuse", s.lighting.diffuse, kUnit);
        o.number("specular", s.lighting.specular, kUnit);
        o.number("shininess", s.lighting.shininess, between(1.0, 1024.0));
    }
    top.enumeration<DebugView>("debug", s.debug, debugViewFromString, validNames<DebugView>());
    // The renderer's own guard; the ranges above are its ranges, so this normally says nothing.
    for (const std::string& w : s.validate()) {
        if (c.warnings) {
            c.warnings->push_back(c.file + ": " + w);
        }
    }
    return p;
}

json parseText(const Ctx& c, const std::string& text) {
    try {
        return json::parse(text);
    } catch (const json::parse_error& e) {
        throw IoError(c.file, std::string("malformed JSON: ") + e.what());
    }
}

void applyOverride(const Ctx& c, json& root, const std::string& assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) {
        throw IoError(c.file,
                      "--set " + assignment + ": expected key=value (e.g. context.mode=dmip)");
    }
    const std::string key = assignment.substr(0, eq);
    const std::string text = assignment.substr(eq + 1);
    json value;
    try {
        value = json::parse(text);
    } catch (const json::parse_error&) {
        value = text;  // a bare word: a string (enum names, names)
    }
    json* node = &root;
    std::size_t start = 0;
    while (true) {
        const auto dot = key.find('.', start);
        const std::string part =
            key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (part.empty()) {
            throw IoError(c.file, "--set " + assignment + ": empty key segment");
        }
        if (!node->is_object()) {
            throw IoError(c.file, "--set " + assignment + ": " + key.substr(0, start - 1) +
                                      " is not an object");
        }
        if (dot == std::string::npos) {
            (*node)[part] = value;
            break;
        }
        node = &(*node)[part];
        if (node->is_null()) {
            *node = json::object();
        }
        start = dot + 1;
    }
}

std::string readFile(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        throw IoError(path.string(), "cannot open (no such file or not readable)");
    }
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    if (!f) {
        throw IoError(path.string(), "cannot open for writing (is the directory writable?)");
    }
    f << text;
    if (!f) {
        throw IoError(path.string(), "write failed (disk full?)");
    }
}

}  // namespace

PresetLoad parsePreset(const std::string& jsonText, const std::string& sourceName,
                       const std::vector<std::string>& overrides) {
    PresetLoad out;
    std::vector<UnknownKey> unknownKeys;
    const Ctx c{sourceName, &out.warnings, &unknownKeys};
    json root = parseText(c, jsonText);
    if (!root.is_object()) {
        fail(c, "", "expected a JSON object, got " + got(root));
    }
    // Files of earlier schemas are upgraded first: overrides name the current schema's keys.
    detail::upgradeSchema(root, sourceName, detail::presetUpgradeSteps());
    for (const std::string& o : overrides) {
        applyOverride(c, root, o);
    }
    out.preset = presetFromJ(c, root);
    // An override that landed on an unknown key would silently do nothing: refuse it.
    for (const std::string& o : overrides) {
        const std::string key = o.substr(0, o.find('='));
        for (const UnknownKey& unknown : unknownKeys) {
            if (key == unknown.path || key.rfind(unknown.path + ".", 0) == 0) {
                throw IoError(sourceName, "--set " + o + ": unknown key " + unknown.path +
                                              suggestionText(unknown));
            }
        }
    }
    return out;
}

PresetLoad loadPreset(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides) {
    return parsePreset(readFile(path), path.string(), overrides);
}

std::string presetToJson(const Preset& preset) {
    return presetToJ(preset).dump(2) + "\n";
}

void savePreset(const std::filesystem::path& path, const Preset& preset) {
    writeFile(path, presetToJson(preset));
}

TransferFunction parseTransferFunction(const std::string& jsonText, const std::string& sourceName,
                                       std::vector<std::string>* warnings) {
    std::vector<std::string> local;
    const Ctx c{sourceName, warnings ? warnings : &local};
    json root = parseText(c, jsonText);
    if (!root.is_object()) {
        fail(c, "", "expected a JSON object, got " + got(root));
    }
    detail::upgradeSchema(root, sourceName, detail::presetUpgradeSteps());
    const Obj top(c, root, "", {"version", "transfer_function"});
    const json* tf = top.get("transfer_function");
    if (!tf) {
        fail(c, "transfer_function", "missing");
    }
    return tfFromJ(c, *tf, "transfer_function");
}

std::string transferFunctionToJson(const TransferFunction& tf) {
    json j;
    j["version"] = kPresetVersion;
    j["transfer_function"] = tfToJ(tf);
    return j.dump(2) + "\n";
}

Camera resolveCamera(const Preset& preset, const Volume& volume, double aspect) {
    if (preset.positions == PositionFrame::World &&
        preset.cameraPlacement == CameraPlacement::Explicit) {
        return preset.camera;  // exactly as written
    }
    if (preset.positions == PositionFrame::World) {
        Camera relative = preset.camera;
        relative.eyeMm -= volume.centreWorld();
        relative.targetMm -= volume.centreWorld();
        return placeCamera(preset.cameraPlacement, relative, volume.centreWorld(),
                           volume.boundingRadiusMm(), aspect);
    }
    return placeCamera(preset.cameraPlacement, preset.camera, volume.centreWorld(),
                       volume.boundingRadiusMm(), aspect);
}

std::optional<FocalShape> resolveFocalShape(const Preset& preset, const Volume& volume) {
    if (!preset.focalShape) {
        return std::nullopt;
    }
    if (preset.positions == PositionFrame::World) {
        return *preset.focalShape;
    }
    return resolveFocalShape(*preset.focalShape, volume);
}

std::string hashToHex(std::uint64_t hash) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
    return buf;
}

std::string checkSessionVolume(const Preset& preset, const Volume& volume) {
    if (!preset.session) {
        return "";
    }
    const SessionInfo& s = *preset.session;
    if (s.volumeHash != 0 && s.volumeHash != volume.contentHash()) {
        return "session.volume_hash: the session was saved on volume " + hashToHex(s.volumeHash) +
               ", this volume is " + hashToHex(volume.contentHash()) + " (the picture will differ)";
    }
    return "";
}

std::string_view toString(SessionLabels::Source s) {
    switch (s) {
        case SessionLabels::Source::None:
            return "none";
        case SessionLabels::Source::Phantom:
            return "phantom";
        case SessionLabels::Source::File:
            return "file";
    }
    return "none";
}

std::optional<SessionLabels::Source> sessionLabelSourceFromString(std::string_view s) {
    for (const SessionLabels::Source v :
         {SessionLabels::Source::None, SessionLabels::Source::Phantom,
          SessionLabels::Source::File}) {
        if (toString(v) == s) {
            return v;
        }
    }
    return std::nullopt;
}

std::filesystem::path sessionLabelFile(const std::filesystem::path& presetPath,
                                       const SessionLabels& labels) {
    const std::filesystem::path file(labels.path);
    return file.is_relative() ? presetPath.parent_path() / file : file;
}

std::string_view toString(PositionFrame f) {
    return f == PositionFrame::World ? "world" : "volume-centre";
}

std::optional<PositionFrame> positionFrameFromString(std::string_view s) {
    if (s == "world") {
        return PositionFrame::World;
    }
    if (s == "volume-centre") {
        return PositionFrame::VolumeCentre;
    }
    return std::nullopt;
}

// ---- User settings: lenient, a bad field is a warning and keeps its default ----

UserSettings parseUserSettings(const std::string& jsonText, const std::string& sourceName,
                               std::vector<std::string>& warnings) {
    const Ctx c{sourceName, &warnings};
    const json root = parseText(c, jsonText);
    if (!root.is_object()) {
        fail(c, "", "expected a JSON object, got " + got(root));
    }
    UserSettings u;
    auto guarded = [&](const char* key, const std::function<void(const json&)>& read) {
        const auto it = root.find(key);
        if (it == root.end()) {
            return;
        }
        try {
            read(*it);
        } catch (const IoError& e) {
            warnings.push_back(sourceName + ": " + e.problem() + " (using the default)");
        } catch (const std::exception& e) {
            warnings.push_back(sourceName + ": " + key + ": " + e.what() + " (using the default)");
        }
    };
    const Obj top(c, root, "",
                  {"version", "window_width", "window_height", "recent_files", "panels_open",
                   "window_preset", "last_session_dir"});
    guarded("window_width",
            [&](const json&) { top.integer("window_width", u.windowWidth, 200, 16384); });
    guarded("window_height",
            [&](const json&) { top.integer("window_height", u.windowHeight, 150, 16384); });
    guarded("recent_files", [&](const json& v) {
        if (!v.is_array()) {
            fail(c, "recent_files", "expected an array of strings, got " + got(v));
        }
        std::vector<std::string> files;
        for (const json& e : v) {
            if (!e.is_string()) {
                fail(c, "recent_files", "expected an array of strings, got " + got(e));
            }
            files.push_back(e.get<std::string>());
        }
        u.recentFiles = files;
    });
    guarded("panels_open", [&](const json& v) {
        if (!v.is_object()) {
            fail(c, "panels_open", "expected an object of booleans, got " + got(v));
        }
        std::map<std::string, bool> panels;
        for (auto it = v.begin(); it != v.end(); ++it) {
            if (!it->is_boolean()) {
                fail(c, "panels_open." + it.key(), "expected true or false, got " + got(*it));
            }
            panels[it.key()] = it->get<bool>();
        }
        u.panelsOpen = panels;
    });
    guarded("window_preset", [&](const json&) { top.string("window_preset", u.windowPreset); });
    guarded("last_session_dir",
            [&](const json&) { top.string("last_session_dir", u.lastSessionDir); });
    return u;
}

std::string userSettingsToJson(const UserSettings& u) {
    json j;
    j["version"] = kPresetVersion;
    j["window_width"] = u.windowWidth;
    j["window_height"] = u.windowHeight;
    j["recent_files"] = u.recentFiles;
    json panels = json::object();
    for (const auto& [name, open] : u.panelsOpen) {
        panels[name] = open;
    }
    j["panels_open"] = panels;
    j["window_preset"] = u.windowPreset;
    j["last_session_dir"] = u.lastSessionDir;
    return j.dump(2) + "\n";
}

FocalShape resolveFocalShape(const FocalShape& relative, const Volume& volume) {
    Pose pose = relative.pose();
    pose.centreMm += volume.centreWorld();
    return FocalShape(pose, relative.params());
}

std::vector<std::string> builtinTransferFunctionNames() {
    return {tfPresetSoftTissue().name, tfPresetContrastVessels().name, tfPresetBone().name,
            tfPresetAnchorVtk().name};
}

std::optional<TransferFunction> builtinTransferFunction(const std::string& name) {
    for (const TransferFunction& tf :
         {tfPresetSoftTissue(), tfPresetContrastVessels(), tfPresetBone(), tfPresetAnchorVtk()}) {
        if (tf.name == name) {
            return tf;
        }
    }
    return std::nullopt;
}

}  // namespace focal::io
