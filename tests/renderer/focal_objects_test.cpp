// Focal objects (METHOD §3, §6): the phantom with focal dvr, vessel red, tumour
// green, bone disabled. Truth is an independent label walk (nearest voxel, 0.1 mm steps) along each
// pixel's ray over the focal interval; hue within 15 deg, "bone-coloured" = within 30 deg of blue.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "renderer/focal/focal_framing.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

using synthetic::PhantomLabel;

constexpr int kSize = 96;
const vec3 kRed{1.0f, 0.0f, 0.0f};
const vec3 kGreen{0.0f, 1.0f, 0.0f};
const vec3 kBoneBlue{0.2f, 0.4f, 1.0f};  // hue 225 deg: far from red and green

double hueDeg(const vec4& p) {
    const double r = p.x, g = p.y, b = p.z;
    const double mx = std::max({r, g, b});
    const double d = mx - std::min({r, g, b});
    if (!(d > 0.0)) {
        return 0.0;
    }
    double h = mx == r   ? std::fmod((g - b) / d, 6.0)
               : mx == g ? (b - r) / d + 2.0
                         : (r - g) / d + 4.0;
    h *= 60.0;
    return h < 0.0 ? h + 360.0 : h;
}

double saturation(const vec4& p) {
    const double mx = std::max({p.x, p.y, p.z});
    return mx > 0.0 ? (mx - std::min({p.x, p.y, p.z})) / mx : 0.0;
}

double hueDistanceDeg(double a, double b) {
    const double d = std::abs(a - b);
    return std::min(d, 360.0 - d);
}

bool boneColoured(const vec4& p) {
    return p.w > 0.02f && saturation(p) > 0.3 &&
           hueDistanceDeg(hueDeg(p), hueDeg(vec4(kBoneBlue, 1.0f))) <= 30.0;
}

struct ObjectScene {
    test::Scene scene;
    FocalShape shape;
    RenderSettings settings;
};

// Which object labels a pixel's ray meets inside the focal shape and the volume box.
struct Crossed {
    bool vessel = false;
    bool tumour = false;
    bool bone = false;
};

std::vector<Crossed> labelWalk(const ObjectScene& s) {
    std::vector<Crossed> out(static_cast<std::size_t>(kSize * kSize));
    const CameraFrame cf = cameraFrame(s.scene.camera, kSize, kSize);
    const Volume& lab = *s.scene.labels;
    const ivec3 n = lab.dims();
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const DRay r = cf.rayD(x, y);
            const auto iv = s.shape.intersect(r);
            if (!iv) {
                continue;
            }
            Crossed& c = out[static_cast<std::size_t>(y * kSize + x)];
            for (double t = iv->t0; t <= iv->t1; t += 0.1) {
                const ivec3 i = ivec3(glm::round(lab.indexFromWorld(r.origin + t * r.direction)));
                if (!glm::all(glm::greaterThanEqual(i, ivec3(0))) ||
                    !glm::all(glm::lessThan(i, n))) {
                    continue;
                }
                const auto l =
                    static_cast<PhantomLabel>(static_cast<int>(lab.value(i.x, i.y, i.z)));
                c.vessel = c.vessel || l == PhantomLabel::Vessel;
                c.tumour = c.tumour || l == PhantomLabel::Tumour;
                c.bone = c.bone || l == PhantomLabel::Bone;
            }
        }
    }
    return out;
}

TfObject labelObject(const char* name, PhantomLabel label, vec3 colour, float opacity,
                     bool enabled) {
    TfObject o;
    o.name = name;
    o.kind = TfObjectKind::Label;
    o.label = static_cast<int>(label);
    o.colour = colour;
    o.opacity = opacity;
    o.enabled = enabled;
    return o;
}

TfObject intervalObject(const char* name, float lo, float hi, float soft, vec3 colour,
                        float opacity, bool enabled) {
    TfObject o;
    o.name = name;
    o.kind = TfObjectKind::HuInterval;
    o.loHu = lo;
    o.hiHu = hi;
    o.softEdgeHu = soft;
    o.colour = colour;
    o.opacity = opacity;
    o.enabled = enabled;
    return o;
}

ObjectScene makeScene(bool noise, const FocalShape& shape, std::vector<TfObject> objects) {
    ObjectScene s;
    const auto ph = synthetic::makeAbdominalPhantom(
        synthetic::phantomOptionsForDims(ivec3(96, 96, 32), 1, noise));
    s.scene.volume = ph.ct;
    s.scene.labels = ph.labels;
    const dvec3 centre = ph.ct->centreWorld();
    Pose pose = shape.pose();
    pose.centreMm += centre;
    s.shape = FocalShape(pose, shape.params());
    s.settings.context.mode = ContextMode::Off;
    s.settings.focal.enabled = true;
    s.settings.focal.mode = FocalMode::Dvr;
    s.settings.focal.shading = true;
    s.scene.focalTf.objects = std::move(objects);
    s.scene.focalTf.outside = OutsideObjects::Transparent;
    s.scene.prepare(s.settings);
    Camera c;
    c.eyeMm = pose.centreMm + dvec3(0.0, -500.0, 0.0);  // anterior (LPS: -y), up +z
    c.targetMm = pose.centreMm;
    c.up = dvec3(0.0, 0.0, 1.0);
    c.fovYDeg = 30.0;
    s.scene.camera = frameFocalShape(c, s.shape, kSize, kSize, 0.95);
    return s;
}

Image renderObjects(const ObjectScene& s) {
    RenderInputs in = s.scene.inputs();
    in.focalShape = &s.shape;
    Image img(kSize, kSize);
    FrameStats st;
    CpuRenderer r;
    r.render(in, s.settings, img, st);
    EXPECT_TRUE(test::invariantHolds(img));
    return img;
}

struct Tally {
    int vesselOnly = 0;
    int tumourOnly = 0;
    int boneOnly = 0;
};

// The hue checks against the walk; returns how many pixels of each kind were checked.
Tally checkHues(const ObjectScene& s, const Image& img, bool boneMustBeTransparent) {
    const auto walk = labelWalk(s);
    Tally t;
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const Crossed& c = walk[static_cast<std::size_t>(y * kSize + x)];
            const vec4 p = img.at(x, y);
            EXPECT_FALSE(boneColoured(p)) << x << "," << y;
            if (c.vessel && !c.tumour && !c.bone && p.w > 0.02f) {
                ++t.vesselOnly;
                EXPECT_LE(hueDistanceDeg(hueDeg(p), 0.0), 15.0) << "vessel " << x << "," << y;
            }
            if (c.tumour && !c.vessel && !c.bone && p.w > 0.02f) {
                ++t.tumourOnly;
                EXPECT_LE(hueDistanceDeg(hueDeg(p), 120.0), 15.0) << "tumour " << x << "," << y;
            }
            if (c.bone && !c.vessel && !c.tumour) {
                ++t.boneOnly;
                if (boneMustBeTransparent) {
                    EXPECT_EQ(p, vec4(0.0f)) << "bone " << x << "," << y;
                }
            }
        }
    }
    return t;
}

// Label objects: a box over the right half of the abdomen holds liver vessels, tumours, ribs and
// the spine; bone (disabled) must leave its pixels exactly transparent.
TEST(FocalObjects, LabelObjectsColourVesselsAndTumoursAndHideBone) {
    const FocalShape box(Pose{dvec3(-35.0, 5.0, 10.0), {1, 0, 0, 0}, dvec3(100.0, 150.0, 120.0)},
                         Box{});
    const ObjectScene s =
        makeScene(true, box,
                  {labelObject("bone", PhantomLabel::Bone, kBoneBlue, 0.9f, false),
                   labelObject("vessel", PhantomLabel::Vessel, kRed, 0.6f, true),
                   labelObject("tumour", PhantomLabel::Tumour, kGreen, 0.6f, true)});
    const Image img = renderObjects(s);
    const Tally t = checkHues(s, img, true);
    EXPECT_GT(t.vesselOnly, 100);
    EXPECT_GT(t.tumourOnly, 20);
    EXPECT_GT(t.boneOnly, 100);
    // Enabling bone makes those pixels bone-coloured: the check above can fail.
    ObjectScene on = s;
    on.scene.focalTf.objects[0].enabled = true;
    const Image withBone = renderObjects(on);
    int blue = 0;
    for (const vec4& p : withBone.pixels()) {
        blue += boneColoured(p) ? 1 : 0;
    }
    EXPECT_GT(blue, 100);
}

// HU-interval objects as the paper-figure presets use them (vessel 170..450 HU, tumour 5..50 HU,
// bone above 450 HU disabled) on the noise-free phantom, in a 40 mm sphere at the presets' centre:
// at this test's 1.9 x 1.9 x 4.7 mm voxels the presets' 50 mm sphere also holds, beside tumour 1, a
// vessel thinner than half a voxel (its voxels labelled liver, up to 151 HU) that reaches the
// vessel interval between voxels: the label walk cannot see it, an interval TF rightly colours it
// red.
TEST(FocalObjects, IntervalObjectsInsideTheLiver) {
    const FocalShape sphere(Pose{dvec3(-30.0, -4.0, 22.0), {1, 0, 0, 0}, dvec3(40.0)}, Sphere{});
    const ObjectScene s =
        makeScene(false, sphere,
                  {intervalObject("bone", 450.0f, 3071.0f, 20.0f, kBoneBlue, 0.8f, false),
                   intervalObject("vessel", 170.0f, 450.0f, 20.0f, kRed, 0.6f, true),
                   intervalObject("tumour", 5.0f, 50.0f, 10.0f, kGreen, 0.5f, true)});
    const Image img = renderObjects(s);
    const Tally t = checkHues(s, img, false);
    EXPECT_GT(t.vesselOnly, 100);
    EXPECT_GT(t.tumourOnly, 100);
}

}  // namespace
}  // namespace focal
