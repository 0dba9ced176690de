// The scene generator, checker and reproducer format of `focal stress` (see stress_scenes.h).
// METHOD §4 (0 <= C <= 1 - T), §7 (skipping bit-exact), §8 (no NaN/Inf for any input, 1 vs 8
// threads). Choices: splitmix64 + own uniform mapping (no std:: distributions, whose output is
// implementation-defined); a per-render cell budget keeps h = 1e-4 voxel scenes to tiny images.
#include "app/cli/stress_scenes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "io/io_error.h"
#include "io/volume_loader.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/features/brick_grid.h"
#include "renderer/focal/focal_shape.h"
#include "renderer/synthetic/analytic_volumes.h"

namespace focal::cli {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kFloatMax = static_cast<double>(std::numeric_limits<float>::max());
// Cells one render may sample (pixels x cells per ray), so every scene stays fast.
constexpr double kCellBudget = 1.5e6;

class Rng {
public:
    explicit Rng(std::uint64_t seed) : m_state(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (m_state += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    double range(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    double logRange(double lo, double hi) { return lo * std::pow(hi / lo, uniform()); }
    int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
    bool chance(double p) { return uniform() < p; }
    template <typename T>
    T pick(std::initializer_list<T> list) {
        return *(list.begin() + below(static_cast<int>(list.size())));
    }
    vec3 colour() {
        return vec3(static_cast<float>(uniform()), static_cast<float>(uniform()),
                    static_cast<float>(uniform()));
    }

private:
    std::uint64_t m_state;
};

float toFloat(double v) {
    return static_cast<float>(std::clamp(v, -kFloatMax, kFloatMax));
}

enum class Content { Constant, Ramp, Sphere, Noise, Checker };

struct VolumeRecipe {
    ivec3 dims{16};
    dvec3 spacingMm{1.0};
    dmat3 direction{1.0};
    Content content = Content::Sphere;
    double a = -1000.0;  // Constant: the value; others: the low value
    double b = 300.0;    // others: the high value
    bool int16 = false;
};

VolumePtr buildVolume(const VolumeRecipe& r, Rng& rng,
                      std::vector<std::pair<std::size_t, float>>& nonFinite, int nonFiniteCount,
                      bool allNonFinite) {
    const VolumeGeometry g = synthetic::centredGeometry(r.dims, r.spacingMm, r.direction);
    const std::size_t n = static_cast<std::size_t>(r.dims.x) * static_cast<std::size_t>(r.dims.y) *
                          static_cast<std::size_t>(r.dims.z);
    std::vector<double> v(n);
    std::size_t l = 0;
    for (int k = 0; k < r.dims.z; ++k) {
        for (int j = 0; j < r.dims.y; ++j) {
            for (int i = 0; i < r.dims.x; ++i, ++l) {
                const dvec3 u = (dvec3(i, j, k) + 0.5) / dvec3(r.dims);
                switch (r.content) {
                    case Content::Constant:
                        v[l] = r.a;
                        break;
                    case Content::Ramp:
                        v[l] = r.a + (r.b - r.a) * (u.x + 2.0 * u.y + 3.0 * u.z) / 6.0;
                        break;
                    case Content::Sphere: {
                        const double d = glm::length(u - 0.5) - 0.3;
                        const double w = std::clamp(0.5 - d * 8.0, 0.0, 1.0);
                        v[l] = r.a + w * (r.b - r.a);
                        break;
                    }
                    case Content::Noise:
                        v[l] = r.a + (r.b - r.a) * rng.uniform();
                        break;
                    case Content::Checker:
                        v[l] = ((i + j + k) & 1) != 0 ? r.a : r.b;
                        break;
                }
            }
        }
    }
    if (r.int16) {
        std::vector<std::int16_t> q(n);
        for (std::size_t i = 0; i < n; ++i) {
            q[i] = static_cast<std::int16_t>(std::clamp(std::round(v[i]), -32768.0, 32767.0));
        }
        return Volume::fromInt16(g, std::move(q));
    }
    std::vector<float> f(n);
    for (std::size_t i = 0; i < n; ++i) {
        f[i] = toFloat(v[i]);
    }
    const float specials[3] = {std::numeric_limits<float>::quiet_NaN(), kInfinity, -kInfinity};
    if (allNonFinite) {
        for (std::size_t i = 0; i < n; ++i) {
            f[i] = specials[rng.below(3)];
            nonFinite.emplace_back(i, f[i]);
        }
    } else {
        for (int c = 0; c < nonFiniteCount; ++c) {
            const auto i = static_cast<std::size_t>(rng.next() % n);
            f[i] = specials[rng.below(3)];
            nonFinite.emplace_back(i, f[i]);
        }
    }
    return Volume::fromFloat(g, std::move(f));
}

// World offset from the volume centre of an index-space point.
dvec3 relFromIndex(const Volume& v, const dvec3& idx) {
    return v.worldFromIndexLinear() * (idx - (dvec3(v.dims()) - 1.0) * 0.5);
}

dvec3 randomIndexInBox(Rng& rng, const Volume& v) {
    const dvec3 n(v.dims());
    return dvec3(rng.range(-0.5, n.x - 0.5), rng.range(-0.5, n.y - 0.5),
                 rng.range(-0.5, n.z - 0.5));
}

dvec3 randomUnit(Rng& rng) {
    for (;;) {
        const dvec3 p(rng.range(-1, 1), rng.range(-1, 1), rng.range(-1, 1));
        const double l = glm::length(p);
        if (l > 0.1 && l <= 1.0) {
            return p / l;
        }
    }
}

dvec3 axisDirection(int i) {
    dvec3 d(0.0);
    d[i % 3] = (i / 3) != 0 ? -1.0 : 1.0;
    return d;
}

// Sets an explicit camera; fixes a degenerate target or up so that the preset stays loadable.
void lookAt(io::Preset& p, const dvec3& eye, dvec3 target, dvec3 up, double radiusMm) {
    if (!(glm::length(target - eye) > 1e-9 * std::max(1.0, radiusMm))) {
        target = eye + dvec3(0.0, radiusMm, 0.0);
    }
    const dvec3 view = glm::normalize(target - eye);
    if (!(glm::length(glm::cross(view, glm::normalize(up))) > 1e-3)) {
        up = std::abs(view.z) < 0.9 ? dvec3(0, 0, 1) : dvec3(1, 0, 0);
    }
    p.cameraPlacement = CameraPlacement::Explicit;
    p.camera.eyeMm = eye;
    p.camera.targetMm = target;
    p.camera.up = up;
}

TransferFunction randomTf(Rng& rng, double lo, double hi) {
    TransferFunction tf;
    tf.name = "stress";
    tf.hRefMm = rng.chance(0.5) ? 1.0f : static_cast<float>(rng.logRange(0.01, 100.0));
    double span = hi - lo;
    if (!(span > 0.0) || !std::isfinite(span)) {
        span = std::max(1.0, std::min(std::abs(lo), kFloatMax));
    }
    double wLo = lo;
    double wHi = lo + span;
    const int where = rng.below(8);
    if (where == 0) {  // entirely below the data
        wLo = lo - 2.0 * span;
        wHi = lo - span;
    } else if (where == 1) {  // entirely above
        wLo = lo + 2.0 * span;
        wHi = lo + 3.0 * span;
    }
    const int n = rng.chance(0.1) ? 0 : 1 + rng.below(4);
    std::vector<double> values;
    for (int i = 0; i < n; ++i) {
        values.push_back(rng.range(wLo, wHi));
    }
    if (n >= 2 && rng.chance(0.2)) {
        values[1] = values[0];  // a step
    }
    std::sort(values.begin(), values.end());
    for (double value : values) {
        TfPoint tp;
        tp.valueHu = toFloat(value);
        tp.colour = rng.colour();
        tp.alpha = rng.pick<float>({0.0f, 1.0f, 1e-7f, static_cast<float>(rng.uniform())});
        tf.points.push_back(tp);
    }
    if (rng.chance(0.2)) {
        TfObject o;
        o.name = "object";
        const double a = rng.range(wLo, wHi);
        const double b = rng.range(wLo, wHi);
        o.loHu = toFloat(std::min(a, b));
        o.hiHu = toFloat(std::max(a, b));
        o.softEdgeHu = rng.chance(0.5) ? 0.0f : toFloat(rng.uniform() * span);
        o.colour = rng.colour();
        o.opacity = rng.pick<float>({0.0f, 1.0f, static_cast<float>(rng.uniform())});
        o.enabled = rng.chance(0.8);
        tf.objects.push_back(o);
        if (rng.chance(0.3)) {
            tf.outside = OutsideObjects::Transparent;
        }
    }
    return tf;
}

float randomIso(Rng& rng, double lo, double hi) {
    const double span = std::isfinite(hi - lo) ? hi - lo : kFloatMax;
    switch (rng.below(5)) {
        case 0:
            return toFloat(lo - 1.0 - span);  // below the data range
        case 1:
            return toFloat(hi + 1.0 + span);  // above it
        case 2:
            return toFloat(lo);
        case 3:
            return toFloat(hi);
        default:
            return toFloat(rng.range(lo, hi));
    }
}

// Random settings of every section; the camera, shape and image are set by the caller.
void randomSettings(Rng& rng, io::Preset& p, const Volume& v) {
    RenderSettings& s = p.settings;
    const double lo = v.minValue();
    const double hi = v.maxValue();
    const double smin = v.minSpacingMm();
    s.sampling.stepMm = static_cast<float>(std::clamp(
        smin *
            rng.pick<double>({1e-4, 10.0, 1.0, rng.logRange(1e-4, 10.0), rng.logRange(0.1, 2.0)}),
        1e-6, 1e4));
    s.sampling.jitter = rng.chance(0.5);
    s.sampling.earlyTerminationEps = rng.pick<float>({0.0f, 1.0f / 255.0f, 0.5f, 1.0f});
    s.sampling.seed = static_cast<std::uint32_t>(rng.next() >> 32);
    auto& cx = s.context;
    cx.mode = static_cast<ContextMode>(rng.below(5));
    cx.front = static_cast<FrontTreatment>(rng.below(4));
    cx.ghostFactor = rng.pick<float>({0.0f, 1.0f, static_cast<float>(rng.uniform())});
    cx.shading = rng.chance(0.5);
    cx.boundary.kn = rng.pick<float>({0.0f, 0.3f, 1.0f, 100.0f});
    cx.boundary.ks = rng.pick<float>({0.0f, 1.0f, 100.0f});
    cx.boundary.n = rng.pick<float>({0.0f, 1.0f, 2.0f, 100.0f, 256.0f});
    cx.boundary.softMask = rng.chance(0.3);
    cx.dmip.kd = rng.pick<float>({0.0f, 1.0f, static_cast<float>(rng.uniform())});
    cx.dmip.windowLoHu = toFloat(rng.range(lo - 1.0, hi));
    const float width = toFloat(
        rng.chance(0.3) ? 1e-3 * std::max(1.0, std::abs(static_cast<double>(cx.dmip.windowLoHu)))
                        : std::max(1.0, std::min(hi - lo, kFloatMax)));
    cx.dmip.windowHiHu = toFloat(static_cast<double>(cx.dmip.windowLoHu) + width);
    if (!(cx.dmip.windowHiHu > cx.dmip.windowLoHu)) {  // lo is the largest float: move lo
        cx.dmip.windowLoHu = std::nextafter(cx.dmip.windowHiHu, -kInfinity);
    }
    cx.dmip.opacityScale = rng.pick<float>({0.0f, 1.0f, static_cast<float>(rng.uniform())});
    cx.dmip.colourLo = rng.colour();
    cx.dmip.colourHi = rng.colour();
    cx.iso.valueHu = randomIso(rng, lo, hi);
    cx.iso.opacity = rng.pick<float>({0.0f, 0.5f, 1.0f});
    cx.iso.colour = rng.colour();
    auto& f = s.focal;
    f.enabled = rng.chance(0.85);
    f.mode = static_cast<FocalMode>(rng.below(3));
    f.shading = rng.chance(0.5);
    f.iso.valueHu = randomIso(rng, lo, hi);
    f.iso.opacity = rng.pick<float>({0.0f, 0.5f, 1.0f});
    f.iso.colour = rng.colour();
    f.mip.opacityScale = rng.pick<float>({0.0f, 1.0f, static_cast<float>(rng.uniform())});
    f.outlineWidthPx = rng.pick<float>({0.0f, 0.0f, 1.0f, 16.0f});
    f.outlineColour = rng.colour();
    s.skip.bricks = true;
    s.skip.brickSize = rng.pick<int>({2, 4, 8, 16, 64});
    s.lighting.ambient = rng.pick<float>({0.0f, 1.0f, static_cast<float>(rng.uniform())});
    s.lighting.diffuse = rng.pick<float>({0.0f, 1.0f, static_cast<float>(rng.uniform())});
    s.lighting.specular = rng.pick<float>({0.0f, 1.0f, static_cast<float>(rng.uniform())});
    s.lighting.shininess = rng.pick<float>({1.0f, 32.0f, 1024.0f});
    s.debug = rng.chance(0.1) ? static_cast<DebugView>(1 + rng.below(5)) : DebugView::None;
    p.contextTf = randomTf(rng, lo, hi);
    p.focalTf = randomTf(rng, lo, hi);
}

FocalShape makeShape(ShapeKind kind, const dvec3& centre, const dvec3& size, const dvec3& rotDeg,
                     double openingDeg, WedgeProfile profile) {
    Pose pose;
    pose.centreMm = centre;
    pose.sizeMm = size;
    pose.rotation = rotationFromEulerDeg(rotDeg);
    ShapeParams params = shapeParamsFor(kind, Wedge{openingDeg, profile});
    return FocalShape(pose, params);
}

// Reduces the image until a render fits the cell budget (tiny h must not take minutes).
void applyBudget(StressScene& sc) {
    const Volume& v = *sc.volume;
    const double diag = 2.0 * v.boundingRadiusMm();
    double h = static_cast<double>(sc.preset.settings.sampling.stepMm);
    if (sc.checkReference) {
        h = std::min(h, v.minSpacingMm() / 16.0);
    }
    const double cellsPerRay = diag / h + 4.0;
    int& w = sc.preset.image.width;
    int& ht = sc.preset.image.height;
    while (static_cast<double>(w) * static_cast<double>(ht) * cellsPerRay > kCellBudget &&
           (w > 1 || ht > 1)) {
        w = std::max(1, w / 2);
        ht = std::max(1, ht / 2);
    }
}

// The scene is what its preset JSON says: round-trip it, so the in-process run and a replay of
// the written reproducer start from the same values (Euler angles, float text).
void canonicalise(StressScene& sc) {
    applyBudget(sc);
    const std::string text = io::presetToJson(sc.preset);
    sc.preset = io::parsePreset(text, sc.name).preset;
}

StressScene baseScene(int size, int variant) {
    StressScene sc;
    Rng rng(0x5eed0000u + static_cast<std::uint64_t>(variant));
    VolumeRecipe r;
    const int edge = std::clamp(size / 2, 2, 16);
    r.dims = ivec3(edge);
    sc.volume = buildVolume(r, rng, sc.nonFinite, 0, false);
    io::Preset& p = sc.preset;
    p.name = "stress";
    p.image.width = std::clamp(size / 2, 1, 16);
    p.image.height = p.image.width;
    RenderSettings& s = p.settings;
    s.sampling.stepMm = 0.5f;
    s.context.mode = static_cast<ContextMode>((variant / 3) % 5);
    s.focal.mode = static_cast<FocalMode>(variant % 3);
    s.context.iso.valueHu = -350.0f;
    s.focal.iso.valueHu = 0.0f;
    s.context.shading = true;
    p.contextTf = tfPresetSoftTissue();
    p.focalTf = tfPresetBone();
    p.contextTf.points = {{-1000.0f, vec3(0.2f), 0.0f},
                          {-500.0f, vec3(0.8f, 0.5f, 0.3f), 0.2f},
                          {300.0f, vec3(1.0f), 0.9f}};
    p.focalTf.points = {{-200.0f, vec3(1.0f, 0.2f, 0.2f), 0.0f}, {300.0f, vec3(1.0f), 1.0f}};
    const double radius = sc.volume->boundingRadiusMm();
    p.focalShape = makeShape(static_cast<ShapeKind>(variant % 5), dvec3(0.0), dvec3(radius),
                             dvec3(10.0, 20.0, 30.0), 90.0, WedgeProfile::Sector);
    p.camera.projection = Projection::Perspective;
    p.camera.fovYDeg = 40.0;
    lookAt(p, dvec3(0.3, -3.0, 0.4) * radius, dvec3(0.0), dvec3(0, 0, 1), radius);
    return sc;
}

void replaceVolume(StressScene& sc, const VolumeRecipe& r, int nonFiniteCount = 0,
                   bool allNonFinite = false) {
    Rng rng(0xfeedULL + static_cast<std::uint64_t>(nonFiniteCount));
    sc.nonFinite.clear();
    sc.volume = buildVolume(r, rng, sc.nonFinite, nonFiniteCount, allNonFinite);
}

// Orthographic view along +x (index axis of an identity-direction volume) with a pixel pitch of
// one voxel, so that rays run in voxel-centre planes (even image) or voxel-face planes (odd).
void axisAlignedOrtho(StressScene& sc, int imageEdge) {
    io::Preset& p = sc.preset;
    const double radius = sc.volume->boundingRadiusMm();
    p.image.width = imageEdge;
    p.image.height = imageEdge;
    p.camera.projection = Projection::Orthographic;
    p.camera.orthoHeightMm = static_cast<double>(imageEdge) * sc.volume->spacingMm().z;
    lookAt(p, dvec3(-2.0 * radius, 0.0, 0.0), dvec3(0.0), dvec3(0, 0, 1), radius);
}

using NamedCase = std::pair<const char*, std::function<void(StressScene&, int)>>;

const std::vector<NamedCase>& namedCases() {
    static const std::vector<NamedCase> cases = {
        {"baseline", [](StressScene&, int) {}},
        {"constant-zero",
         [](StressScene& sc, int) {
             VolumeRecipe r;
             r.content = Content::Constant;
             r.a = 0.0;
             replaceVolume(sc, r);
         }},
        {"constant-1e30",
         [](StressScene& sc, int) {
             VolumeRecipe r;
             r.content = Content::Constant;
             r.a = 1e30;
             replaceVolume(sc, r);
             sc.preset.settings.context.iso.valueHu = 1e30f;
         }},
        {"nan-inf-voxels", [](StressScene& sc, int) { replaceVolume(sc, VolumeRecipe{}, 40); }},
        {"all-non-finite",
         [](StressScene& sc, int) { replaceVolume(sc, VolumeRecipe{}, 0, true); }},
        {"extreme-checker",
         [](StressScene& sc, int) {
             VolumeRecipe r;
             r.content = Content::Checker;
             r.a = -3.0e38;
             r.b = 3.0e38;
             replaceVolume(sc, r);
             sc.preset.contextTf.points = {{-3.0e38f, vec3(0.5f), 0.0f},
                                           {3.0e38f, vec3(1.0f), 1.0f}};
         }},
        {"int16-extremes",
         [](StressScene& sc, int) {
             VolumeRecipe r;
             r.content = Content::Checker;
             r.a = -32768.0;
             r.b = 32767.0;
             r.int16 = true;
             replaceVolume(sc, r);
         }},
        {"one-slice",
         [](StressScene& sc, int) {
             VolumeRecipe r;
             r.dims = ivec3(16, 16, 1);
             replaceVolume(sc, r);
         }},
        {"single-voxel",
         [](StressScene& sc, int) {
             VolumeRecipe r;
             r.dims = ivec3(1);
             replaceVolume(sc, r);
         }},
        {"anisotropic-1to20",
         [](StressScene& sc, int) {
             VolumeRecipe r;
             r.dims = ivec3(16, 16, 8);
             r.spacingMm = dvec3(0.25, 0.25, 5.0);
             replaceVolume(sc, r);
         }},
        {"oblique-flipped",
         [](StressScene& sc, int) {
             VolumeRecipe r;
             r.direction = glm::mat3_cast(rotationFromEulerDeg(dvec3(30.0, -45.0, 60.0)));
             r.direction[1] = -r.direction[1];
             replaceVolume(sc, r);
         }},
        {"axis-rays-voxel-centre-planes", [](StressScene& sc, int) { axisAlignedOrtho(sc, 16); }},
        {"axis-rays-voxel-face-planes", [](StressScene& sc, int) { axisAlignedOrtho(sc, 17); }},
        {"grazing-box-face",
         [](StressScene& sc, int) {
             // Orthographic rays parallel to the top face z = n - 0.5, the first row on it.
             axisAlignedOrtho(sc, 17);
             io::Preset& p = sc.preset;
             const dvec3 top = relFromIndex(*sc.volume, dvec3(7.5, 7.5, 15.5));
             const double radius = sc.volume->boundingRadiusMm();
             const dvec3 target(0.0, 0.0, top.z - 8.0);
             lookAt(p, target - dvec3(2.0 * radius, 0, 0), target, dvec3(0, 0, 1), radius);
         }},
        {"perspective-along-axis",
         [](StressScene& sc, int) {
             const double radius = sc.volume->boundingRadiusMm();
             lookAt(sc.preset, dvec3(0.0, 0.0, 3.0 * radius), dvec3(0.0), dvec3(0, 1, 0), radius);
         }},
        {"eye-inside-volume",
         [](StressScene& sc, int) {
             const double radius = sc.volume->boundingRadiusMm();
             lookAt(sc.preset, dvec3(0.1, -0.2, 0.05) * radius, dvec3(0.0, radius, 0.0),
                    dvec3(0, 0, 1), radius);
             sc.preset.camera.fovYDeg = 120.0;
         }},
        {"eye-inside-shape",
         [](StressScene& sc, int) {
             const double radius = sc.volume->boundingRadiusMm();
             lookAt(sc.preset, dvec3(0.0), dvec3(radius, 0.5 * radius, 0.0), dvec3(0, 0, 1),
                    radius);
             sc.preset.camera.fovYDeg = 90.0;
         }},
        {"eye-on-volume-face",
         [](StressScene& sc, int) {
             const double radius = sc.volume->boundingRadiusMm();
             const dvec3 face = relFromIndex(*sc.volume, dvec3(-0.5, 7.5, 7.5));
             lookAt(sc.preset, face, dvec3(radius, 0.0, 0.0), dvec3(0, 0, 1), radius);
         }},
        {"eye-on-shape-face",
         [](StressScene& sc, int variant) {
             const double radius = sc.volume->boundingRadiusMm();
             sc.preset.focalShape =
                 makeShape(static_cast<ShapeKind>(variant % 5), dvec3(0.0), dvec3(radius),
                           dvec3(0.0), 180.0, WedgeProfile::Prism);
             lookAt(sc.preset, dvec3(0.5 * radius, 0.0, 0.0), dvec3(0.0), dvec3(0, 0, 1), radius);
         }},
        {"zero-size-shape",
         [](StressScene& sc, int variant) {
             sc.preset.focalShape = makeShape(static_cast<ShapeKind>(variant % 5), dvec3(0.0),
                                              dvec3(0.0), dvec3(0.0), 0.0, WedgeProfile::Sector);
         }},
        {"flat-shape",
         [](StressScene& sc, int variant) {
             sc.preset.focalShape =
                 makeShape(static_cast<ShapeKind>(variant % 5), dvec3(0.0), dvec3(8.0, 8.0, 1e-9),
                           dvec3(0.0), 1e-3, WedgeProfile::Sector);
         }},
        {"huge-shape",
         [](StressScene& sc, int variant) {
             sc.preset.focalShape =
                 makeShape(static_cast<ShapeKind>(variant % 5), dvec3(0.0), dvec3(1e12),
                           dvec3(1.0, 2.0, 3.0), 180.0, WedgeProfile::Sector);
         }},
        {"step-1e-4-voxel",
         [](StressScene& sc, int) {
             sc.preset.settings.sampling.stepMm = 1e-4f;
             sc.preset.settings.sampling.earlyTerminationEps = 0.0f;
         }},
        {"step-10-voxels",
         [](StressScene& sc, int) { sc.preset.settings.sampling.stepMm = 10.0f; }},
        {"opacity-zero",
         [](StressScene& sc, int) {
             for (auto& pt : sc.preset.contextTf.points)
                 pt.alpha = 0.0f;
             for (auto& pt : sc.preset.focalTf.points)
                 pt.alpha = 0.0f;
         }},
        {"opacity-one",
         [](StressScene& sc, int) {
             for (auto& pt : sc.preset.contextTf.points)
                 pt.alpha = 1.0f;
             for (auto& pt : sc.preset.focalTf.points)
                 pt.alpha = 1.0f;
             sc.preset.contextTf.hRefMm = 0.01f;
             sc.preset.settings.sampling.earlyTerminationEps = 0.0f;
         }},
        {"silhouette-exponent-0",
         [](StressScene& sc, int) {
             sc.preset.settings.context.boundary.n = 0.0f;
             sc.preset.settings.context.boundary.ks = 100.0f;
         }},
        {"silhouette-exponent-100",
         [](StressScene& sc, int) { sc.preset.settings.context.boundary.n = 100.0f; }},
        {"iso-below-range",
         [](StressScene& sc, int) {
             sc.preset.settings.context.iso.valueHu = -1e6f;
             sc.preset.settings.focal.iso.valueHu = -1e6f;
         }},
        {"iso-above-range",
         [](StressScene& sc, int) {
             sc.preset.settings.context.iso.valueHu = 1e30f;
             sc.preset.settings.focal.iso.valueHu = 1e30f;
         }},
        {"iso-at-extremes",
         [](StressScene& sc, int) {
             sc.preset.settings.context.iso.valueHu = sc.volume->minValue();
             sc.preset.settings.focal.iso.valueHu = sc.volume->maxValue();
         }},
        {"termination-one",
         [](StressScene& sc, int) { sc.preset.settings.sampling.earlyTerminationEps = 1.0f; }},
        {"tiny-dmip-window",
         [](StressScene& sc, int) {
             sc.preset.settings.context.dmip.windowLoHu = 0.0f;
             sc.preset.settings.context.dmip.windowHiHu = 1e-30f;
         }},
        {"fov-tiny", [](StressScene& sc, int) { sc.preset.camera.fovYDeg = 1e-3; }},
        {"fov-179.9", [](StressScene& sc, int) { sc.preset.camera.fovYDeg = 179.9; }},
        {"eye-far-away",
         [](StressScene& sc, int) {
             const double radius = sc.volume->boundingRadiusMm();
             lookAt(sc.preset, dvec3(1e7, -1e7, 3e6), dvec3(0.0), dvec3(0, 0, 1), radius);
             sc.preset.camera.fovYDeg = 1e-3;
         }},
        {"tf-step",
         [](StressScene& sc, int) {
             // Two control points at one value: a step in opacity (METHOD §3 allows it).
             sc.preset.contextTf.points = {{-200.0f, vec3(0.5f), 0.0f},
                                           {-200.0f, vec3(0.9f), 0.4f}};
             sc.preset.focalTf.points = {{100.0f, vec3(1.0f, 0.3f, 0.3f), 0.0f},
                                         {100.0f, vec3(1.0f), 0.6f}};
         }},
        {"brick-size-2-mask-debug",
         [](StressScene& sc, int) {
             sc.preset.settings.skip.brickSize = 2;
             sc.preset.settings.debug = DebugView::SamplesPerPixel;
         }},
    };
    return cases;
}

constexpr int kVariants = 15;  // 5 context modes x 3 focal modes

std::string fmtFloat(float v) {
    if (std::isnan(v)) {
        return "nan";
    }
    if (std::isinf(v)) {
        return v > 0 ? "inf" : "-inf";
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
    return buf;
}

std::string pixelText(const vec4& c) {
    return "(" + fmtFloat(c.x) + ", " + fmtFloat(c.y) + ", " + fmtFloat(c.z) + ", " +
           fmtFloat(c.w) + ")";
}

// Finite, in [0, 1] and c <= alpha; at most 3 messages per image.
void checkPixels(const Image& img, const std::string& label, StressCheck& out) {
    int reported = 0;
    for (int y = 0; y < img.height(); ++y) {
        for (int x = 0; x < img.width(); ++x) {
            const vec4& c = img.at(x, y);
            ++out.pixelsChecked;
            const char* why = nullptr;
            if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z) ||
                !std::isfinite(c.w)) {
                why = "non-finite";
            } else if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f || c.w < 0.0f || c.w > 1.0f) {
                why = "outside [0, 1]";
            } else if (c.x > c.w + kPremultipliedTolerance || c.y > c.w + kPremultipliedTolerance ||
                       c.z > c.w + kPremultipliedTolerance) {
                why = "colour > alpha (not premultiplied-consistent)";
            }
            if (why != nullptr && reported++ < 3) {
                out.failures.push_back(label + ": pixel (" + std::to_string(x) + ", " +
                                       std::to_string(y) + ") " + why + " " + pixelText(c));
            }
        }
    }
}

void checkSame(const Image& a, const Image& b, const std::string& what, StressCheck& out) {
    if (std::memcmp(a.pixels().data(), b.pixels().data(), a.pixelCount() * sizeof(vec4)) == 0) {
        return;
    }
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        if (std::memcmp(&a.pixels()[i], &b.pixels()[i], sizeof(vec4)) != 0) {
            const auto x = static_cast<int>(i % static_cast<std::size_t>(a.width()));
            const auto y = static_cast<int>(i / static_cast<std::size_t>(a.width()));
            out.failures.push_back(what + ": first differing pixel (" + std::to_string(x) + ", " +
                                   std::to_string(y) + ") " + pixelText(a.pixels()[i]) + " vs " +
                                   pixelText(b.pixels()[i]));
            return;
        }
    }
}

std::string valueText(float v) {
    return fmtFloat(v);
}

float parseValue(const std::string& s) {
    if (s == "nan") {
        return std::numeric_limits<float>::quiet_NaN();
    }
    if (s == "inf") {
        return kInfinity;
    }
    if (s == "-inf") {
        return -kInfinity;
    }
    return std::stof(s);
}

}  // namespace

StressChecker::StressChecker(int manyThreads)
    : m_one(1), m_many(manyThreads), m_manyThreads(manyThreads) {}

StressCheck StressChecker::check(const StressScene& sc) {
    StressCheck out;
    try {
        const io::Preset& p = sc.preset;
        const RenderSettings& s = p.settings;
        const Volume& v = *sc.volume;
        FeatureRequest req = requiredFeatures(s);
        FeatureVolumesPtr features;
        if (req.mask || req.gradient || s.debug != DebugView::None || s.skip.bricks) {
            features = FeatureVolumes::build(sc.volume, sc.features, req);
        }
        const BrickGrid bricks = BrickGrid::build(v, features.get(), s.skip.brickSize);
        const int w = p.image.width;
        const int h = p.image.height;
        const Camera camera =
            io::resolveCamera(p, v, static_cast<double>(w) / static_cast<double>(h));
        std::optional<FocalShape> shape;
        if (p.focalShape) {
            shape = io::resolveFocalShape(*p.focalShape, v);
        }
        const TfLut contextLut(p.contextTf);
        const TfLut focalLut(p.focalTf);
        RenderInputs in;
        in.volume = sc.volume.get();
        in.camera = &camera;
        in.features = features.get();
        in.contextTf = &p.contextTf;
        in.focalTf = &p.focalTf;
        in.contextLut = &contextLut;
        in.focalLut = &focalLut;
        in.focalShape = shape ? &*shape : nullptr;
        CpuRenderer renderer;
        auto renderWith = [&](tbb::task_arena& arena, bool skip, bool reference) {
            RenderSettings rs = s;
            rs.skip.bricks = skip;
            rs.sampling.reference = reference;
            RenderInputs ri = in;
            ri.bricks = skip && !bricks.empty() ? &bricks : nullptr;
            Image img(w, h);
            FrameStats stats;
            arena.execute([&] { renderer.render(ri, rs, img, stats); });
            ++out.renders;
            return img;
        };
        const std::string many = std::to_string(m_manyThreads) + " threads";
        Image primary = renderWith(m_many, true, false);
        if (sc.injectPixel >= 0 &&
            static_cast<std::size_t>(sc.injectPixel) < primary.pixelCount()) {
            // The planted fault: the checker's own path writes NaN into one output pixel.
            primary.pixels()[static_cast<std::size_t>(sc.injectPixel)].y =
                std::numeric_limits<float>::quiet_NaN();
        }
        const Image oneThread = renderWith(m_one, true, false);
        const Image noSkip = renderWith(m_many, false, false);
        checkPixels(primary, many + ", skipping on", out);
        checkPixels(oneThread, "1 thread, skipping on", out);
        checkPixels(noSkip, many + ", skipping off", out);
        checkSame(primary, oneThread, "1 vs " + many + " (skipping on) differ", out);
        // These two debug views show what skipping did, so they differ with skipping off.
        if (s.debug != DebugView::SamplesPerPixel && s.debug != DebugView::BrickOccupancy) {
            checkSame(primary, noSkip, "skipping on vs off (" + many + ") differ", out);
        }
        if (shape && s.focal.enabled && !shape->isEmpty()) {
            // The workbench's focal move: a frame with the shape moved by a tenth of its size,
            // filling a context block cache, then recastFocal to this shape with that cache:
            // bit for bit the full frame (METHOD §7).
            FocalShape moved = *shape;
            Pose pose = moved.pose();
            pose.centreMm += 0.1 * pose.sizeMm + dvec3(0.5);
            moved.setPose(pose);
            RenderSettings rs = s;
            rs.skip.bricks = true;
            ContextBlockCache cache;
            RenderInputs ri = in;
            ri.bricks = !bricks.empty() ? &bricks : nullptr;
            ri.contextCache = &cache;
            Image recast(w, h);
            FrameStats stats;
            m_many.execute([&] {
                ri.focalShape = &moved;
                renderer.render(ri, rs, recast, stats);
                const FocalShape* previous = CpuRenderer::activeShape(ri, rs);
                ri.focalShape = &*shape;
                renderer.recastFocal(ri, rs, previous, recast, stats);
            });
            out.renders += 2;
            checkSame(recast, oneThread, "recast with the context cache vs the full frame differ",
                      out);
        }
        if (sc.checkReference) {
            const Image ref = renderWith(m_many, false, true);
            checkPixels(ref, "reference mode, " + many, out);
            const Image ref1 = renderWith(m_one, false, true);
            checkSame(ref, ref1, "reference mode: 1 vs " + many + " differ", out);
        }
    } catch (const std::exception& e) {
        out.failures.push_back(std::string("exception: ") + e.what());
    }
    return out;
}

std::size_t namedSceneCount() {
    return namedCases().size() * kVariants;
}

StressScene makeNamedScene(std::size_t index, int size) {
    const std::size_t c = (index / kVariants) % namedCases().size();
    const int variant = static_cast<int>(index % kVariants);
    StressScene sc = baseScene(size, variant);
    namedCases()[c].second(sc, variant);
    sc.checkReference = variant == 0;
    const RenderSettings& s = sc.preset.settings;
    sc.name = "named/" + std::to_string(index) + "/" + namedCases()[c].first + "/" +
              std::string(toString(s.context.mode)) + "-" + std::string(toString(s.focal.mode)) +
              "-" +
              std::string(toString(sc.preset.focalShape ? sc.preset.focalShape->kind()
                                                        : ShapeKind::Sphere));
    canonicalise(sc);
    return sc;
}

StressScene makeRandomScene(std::uint64_t seed, std::uint64_t index, int size) {
    Rng rng(seed * 0x9e3779b97f4a7c15ULL ^ (index + 1) * 0xd1b54a32d192ed03ULL);
    StressScene sc;
    sc.name = "random/" + std::to_string(seed) + "/" + std::to_string(index);
    size = std::max(1, size);
    VolumeRecipe r;
    for (int a = 0; a < 3; ++a) {
        r.dims[a] = rng.chance(0.1) ? 1 : 1 + rng.below(size);
    }
    const double base = rng.pick<double>({0.3, 0.7, 1.0, 2.5});
    r.spacingMm = dvec3(base);
    if (rng.chance(0.3)) {
        r.spacingMm[rng.below(3)] *= rng.chance(0.5) ? 20.0 : 0.05;
    }
    const int dirKind = rng.below(5);
    if (dirKind == 0) {
        r.direction = glm::mat3_cast(rotationFromEulerDeg(
            dvec3(rng.range(-180, 180), rng.range(-90, 90), rng.range(-180, 180))));
    } else if (dirKind == 1) {
        r.direction[rng.below(3)] *= -1.0;
    }
    r.content = static_cast<Content>(rng.below(5));
    const double mag = rng.pick<double>({1.0, 1000.0, 3000.0, 1e30, 3e38});
    r.a = rng.range(-mag, mag);
    r.b = rng.chance(0.2) ? r.a : rng.range(-mag, mag);
    r.int16 = rng.chance(0.3);
    const int nonFiniteCount = r.int16 || !rng.chance(0.25) ? 0 : 1 + rng.below(6);
    const bool allNonFinite = !r.int16 && rng.chance(0.02);
    sc.volume = buildVolume(r, rng, sc.nonFinite, nonFiniteCount, allNonFinite);
    const Volume& v = *sc.volume;

    io::Preset& p = sc.preset;
    p.name = "stress";
    randomSettings(rng, p, v);
    p.image.width = rng.chance(0.15) ? 1 + rng.below(3) : 1 + rng.below(size);
    p.image.height = rng.chance(0.15) ? 1 + rng.below(3) : 1 + rng.below(size);

    const double radius = v.boundingRadiusMm();
    dvec3 shapeCentre(0.0);
    if (rng.chance(0.85)) {
        switch (rng.below(4)) {
            case 0:
                break;
            case 1:
                shapeCentre = relFromIndex(v, randomIndexInBox(rng, v));
                break;
            default:
                shapeCentre = randomUnit(rng) * rng.range(0.0, 2.0 * radius);
                break;
        }
        dvec3 size3(rng.pick<double>({0.0, 1e-6, rng.range(0.05, 1.0) * 2.0 * radius,
                                      rng.range(0.05, 1.0) * 2.0 * radius, 1e6, 1e12}));
        if (rng.chance(0.5)) {
            size3 *= dvec3(rng.range(0.2, 1.0), rng.range(0.2, 1.0), rng.range(0.2, 1.0));
        }
        if (rng.chance(0.1)) {
            size3[rng.below(3)] = 0.0;
        }
        const dvec3 rot =
            rng.chance(0.4) ? dvec3(0.0)
                            : dvec3(rng.range(-180, 180), rng.range(-90, 90), rng.range(-180, 180));
        p.focalShape = makeShape(static_cast<ShapeKind>(rng.below(5)), shapeCentre, size3, rot,
                                 rng.pick<double>({0.0, 1e-3, 45.0, 90.0, 180.0}),
                                 rng.chance(0.5) ? WedgeProfile::Sector : WedgeProfile::Prism);
    }

    // Camera: where the eye is, where it looks, how it projects.
    dvec3 eye;
    switch (rng.below(6)) {
        case 0:  // inside the volume
            eye = relFromIndex(v, randomIndexInBox(rng, v));
            break;
        case 1: {  // exactly on a volume face
            dvec3 idx = randomIndexInBox(rng, v);
            const int axis = rng.below(3);
            idx[axis] = rng.chance(0.5) ? -0.5 : v.dims()[axis] - 0.5;
            eye = relFromIndex(v, idx);
            break;
        }
        case 2:  // inside (or at the centre of) the shape
            eye = shapeCentre;
            break;
        case 3:  // on an axis, outside
            eye = axisDirection(rng.below(6)) * radius * rng.logRange(1.01, 100.0);
            break;
        default:
            eye = randomUnit(rng) * radius * rng.logRange(1.01, 100.0);
            break;
    }
    dvec3 target(0.0);
    if (rng.chance(0.3)) {  // view exactly along a world or volume index axis
        const int ax = rng.below(6);
        dvec3 dir = axisDirection(ax);
        if (rng.chance(0.5)) {
            dir = glm::normalize(v.worldFromIndexLinear()[ax % 3]) * (ax >= 3 ? -1.0 : 1.0);
        }
        target = eye + dir * radius;
    } else if (rng.chance(0.3)) {
        target = relFromIndex(v, randomIndexInBox(rng, v));
    }
    const dvec3 up = rng.chance(0.5) ? axisDirection(rng.below(6)) : randomUnit(rng);
    lookAt(p, eye, target, up, radius);
    if (rng.chance(0.3)) {
        p.camera.projection = Projection::Orthographic;
        p.camera.orthoHeightMm = rng.chance(0.4)
                                     ? static_cast<double>(p.image.height) * v.minSpacingMm()
                                     : 2.0 * radius * rng.logRange(1e-3, 10.0);
        p.camera.nearMm = rng.pick<double>({0.0, 0.0, -2.0 * radius, 0.5 * radius});
    } else {
        p.camera.projection = Projection::Perspective;
        p.camera.fovYDeg = rng.pick<double>({1e-3, 1.0, 30.0, 90.0, 170.0, 179.9});
    }
    sc.features.gradientOperator = static_cast<GradientOperator>(rng.below(3));
    sc.features.sigmaMm = rng.chance(0.2) ? rng.range(0.0, 2.0) : 0.0;
    sc.checkReference = rng.chance(1.0 / 16.0);
    canonicalise(sc);
    return sc;
}

StressScene makeSceneByName(const std::string& name, int size) {
    unsigned long long a = 0;
    unsigned long long b = 0;
    if (std::sscanf(name.c_str(), "random/%llu/%llu", &a, &b) == 2) {
        return makeRandomScene(a, b, size);
    }
    if (std::sscanf(name.c_str(), "named/%llu", &a) == 1 && a < namedSceneCount()) {
        return makeNamedScene(static_cast<std::size_t>(a), size);
    }
    throw std::invalid_argument("--case: expected named/<0.." +
                                std::to_string(namedSceneCount() - 1) +
                                "> or random/<seed>/<index>, got '" + name + "'");
}

void writeReproducer(const StressScene& sc, const StressCheck& check,
                     const std::filesystem::path& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) {
        throw io::IoError(dir.string(), "cannot create the reproducer directory: " + ec.message());
    }
    io::savePreset(dir / "preset.json", sc.preset);
    io::writeNrrd(*sc.volume, (dir / "volume.nrrd").string());
    const std::filesystem::path meta = dir / "case.txt";
    std::ofstream f(meta);
    f << "# focal stress reproducer: focal stress --replay " << dir.string() << "\n";
    f << "name " << sc.name << "\n";
    f << "gradient_operator " << toString(sc.features.gradientOperator) << "\n";
    char sigma[64];
    std::snprintf(sigma, sizeof sigma, "%.17g", sc.features.sigmaMm);
    f << "sigma_mm " << sigma << "\n";
    f << "check_reference " << (sc.checkReference ? 1 : 0) << "\n";
    f << "inject_pixel " << sc.injectPixel << "\n";
    // The voxels once more, raw, for volumes the loader refuses (one slice is "2-D" to io).
    const VolumeGeometry& g = sc.volume->geometry();
    char geo[512];
    std::snprintf(geo, sizeof geo,
                  "raw_geometry %d %d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g "
                  "%.17g %.17g %.17g %.17g %.17g %.17g",
                  g.dims.x, g.dims.y, g.dims.z, g.spacingMm.x, g.spacingMm.y, g.spacingMm.z,
                  g.originMm.x, g.originMm.y, g.originMm.z, g.direction[0][0], g.direction[0][1],
                  g.direction[0][2], g.direction[1][0], g.direction[1][1], g.direction[1][2],
                  g.direction[2][0], g.direction[2][1], g.direction[2][2]);
    f << geo << "\n";
    f << "raw_type " << (sc.volume->voxelType() == VoxelType::Int16 ? "int16" : "float32") << "\n";
    {
        std::ofstream raw(dir / "volume.raw", std::ios::binary);
        if (sc.volume->voxelType() == VoxelType::Int16) {
            raw.write(reinterpret_cast<const char*>(sc.volume->int16Voxels().data()),
                      static_cast<std::streamsize>(sc.volume->voxelCount() * sizeof(std::int16_t)));
        } else {
            raw.write(reinterpret_cast<const char*>(sc.volume->floatVoxels().data()),
                      static_cast<std::streamsize>(sc.volume->voxelCount() * sizeof(float)));
        }
        if (!raw) {
            throw io::IoError((dir / "volume.raw").string(), "could not write the raw voxels");
        }
    }
    for (const auto& [index, value] : sc.nonFinite) {
        f << "nonfinite " << index << " " << valueText(value) << "\n";
    }
    for (const std::string& why : check.failures) {
        f << "# failure: " << why << "\n";
    }
    if (!f) {
        throw io::IoError(meta.string(), "could not write the reproducer");
    }
}

StressScene loadReproducer(const std::filesystem::path& dir) {
    StressScene sc;
    sc.preset = io::loadPreset(dir / "preset.json").preset;
    const std::filesystem::path meta = dir / "case.txt";
    VolumePtr loaded;
    std::string loadError;
    try {
        loaded = io::loadVolume((dir / "volume.nrrd").string());
    } catch (const io::IoError& e) {
        loadError = e.what();  // e.g. a one-slice volume: read volume.raw below
    }
    std::optional<VolumeGeometry> rawGeometry;
    std::string rawType;
    std::ifstream f(meta);
    if (!f) {
        throw io::IoError(meta.string(), "cannot open the reproducer's case.txt");
    }
    std::string line;
    int lineNo = 0;
    while (std::getline(f, line)) {
        ++lineNo;
        if (line.empty() || line[0] == '#') {
            continue;
        }
        std::istringstream ls(line);
        std::string key;
        ls >> key;
        std::string rest;
        std::getline(ls >> std::ws, rest);
        try {
            if (key == "name") {
                sc.name = rest;
            } else if (key == "gradient_operator") {
                const auto op = gradientOperatorFromString(rest);
                if (!op) {
                    throw std::invalid_argument("unknown operator");
                }
                sc.features.gradientOperator = *op;
            } else if (key == "sigma_mm") {
                sc.features.sigmaMm = std::stod(rest);
            } else if (key == "check_reference") {
                sc.checkReference = rest == "1";
            } else if (key == "inject_pixel") {
                sc.injectPixel = std::stoll(rest);
            } else if (key == "nonfinite") {
                std::istringstream vs(rest);
                std::size_t index = 0;
                std::string value;
                vs >> index >> value;
                if (!vs) {
                    throw std::invalid_argument("bad voxel index");
                }
                sc.nonFinite.emplace_back(index, parseValue(value));
            } else if (key == "raw_geometry") {
                std::istringstream gs(rest);
                VolumeGeometry g;
                gs >> g.dims.x >> g.dims.y >> g.dims.z >> g.spacingMm.x >> g.spacingMm.y >>
                    g.spacingMm.z >> g.originMm.x >> g.originMm.y >> g.originMm.z;
                for (int c = 0; c < 3; ++c) {
                    gs >> g.direction[c][0] >> g.direction[c][1] >> g.direction[c][2];
                }
                if (!gs) {
                    throw std::invalid_argument("bad raw_geometry");
                }
                rawGeometry = g;
            } else if (key == "raw_type") {
                rawType = rest;
            } else {
                throw std::invalid_argument("unknown key '" + key + "'");
            }
        } catch (const std::exception& e) {
            throw io::IoError(meta.string(), "line " + std::to_string(lineNo) + ": " + e.what());
        }
    }
    if (!loaded) {
        if (!rawGeometry || (rawType != "int16" && rawType != "float32")) {
            throw io::IoError((dir / "volume.nrrd").string(),
                              loadError + " (and case.txt has no raw_geometry / raw_type)");
        }
        const VolumeGeometry& g = *rawGeometry;
        const std::size_t n = static_cast<std::size_t>(g.dims.x) *
                              static_cast<std::size_t>(g.dims.y) *
                              static_cast<std::size_t>(g.dims.z);
        std::ifstream raw(dir / "volume.raw", std::ios::binary);
        if (rawType == "int16") {
            std::vector<std::int16_t> v(n);
            raw.read(reinterpret_cast<char*>(v.data()),
                     static_cast<std::streamsize>(n * sizeof(std::int16_t)));
            if (!raw) {
                throw io::IoError((dir / "volume.raw").string(), "too short for raw_geometry");
            }
            loaded = Volume::fromInt16(g, std::move(v));
        } else {
            std::vector<float> v(n);
            raw.read(reinterpret_cast<char*>(v.data()),
                     static_cast<std::streamsize>(n * sizeof(float)));
            if (!raw) {
                throw io::IoError((dir / "volume.raw").string(), "too short for raw_geometry");
            }
            loaded = Volume::fromFloat(g, std::move(v));
        }
    }
    for (const auto& nf : sc.nonFinite) {
        if (nf.first >= loaded->voxelCount()) {
            throw io::IoError(meta.string(), "nonfinite voxel index out of range");
        }
    }
    if (sc.nonFinite.empty()) {
        sc.volume = loaded;
    } else {
        // The loader replaced the NaN/Inf voxels (its policy); the scene needs them back.
        std::vector<float> voxels(loaded->voxelCount());
        for (std::size_t i = 0; i < voxels.size(); ++i) {
            voxels[i] = loaded->valueAt(i);
        }
        for (const auto& [index, value] : sc.nonFinite) {
            voxels[index] = value;
        }
        sc.volume = Volume::fromFloat(loaded->geometry(), std::move(voxels), loaded->info());
    }
    return sc;
}

}  // namespace focal::cli
