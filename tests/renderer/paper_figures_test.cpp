// The paper-figure presets on the phantom: each gets a golden image (128x128 RGBA
// PFM in tests/golden/, rewritten only with FOCAL_UPDATE_GOLDEN=1) and a property of its figure.
// METHOD §5-§6. Compared as tests/renderer/golden_test.cpp: RGBA, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "app/core/preset_scene.h"
#include "io/image_io.h"
#include "io/preset_io.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/focal/focal_framing.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/golden_compare.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

constexpr int kSize = 128;

const synthetic::Phantom& phantom() {
    // The golden tests' phantom: the default physical size (179.2 x 179.2 x 150 mm) at 128x128x40.
    static const synthetic::Phantom ph =
        synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(128, 128, 40)));
    return ph;
}

struct Figure {
    io::Preset preset;
    Image image{kSize, kSize};
    Camera camera;
    std::optional<FocalShape> shape;
};

// The preset rendered as `focal render phantom:128x128x40 --size 128x128` renders it.
Figure renderFigure(const std::string& name, const std::vector<std::string>& overrides = {}) {
    Figure f;
    const io::PresetLoad load =
        io::loadPreset(std::string(FOCAL_SOURCE_DIR) + "/presets/" + name + ".json", overrides);
    EXPECT_TRUE(load.warnings.empty()) << name << ": " << load.warnings.size() << " warning(s)";
    f.preset = load.preset;
    const app::PresetScene scene(f.preset, phantom().ct, phantom().labels.get(), kSize, kSize);
    f.camera = *scene.inputs().camera;
    if (scene.inputs().focalShape != nullptr) {
        f.shape = *scene.inputs().focalShape;
    }
    FrameStats stats;
    CpuRenderer renderer;
    renderer.render(scene.inputs(), f.preset.settings, f.image, stats);
    EXPECT_TRUE(test::invariantHolds(f.image)) << name;
    return f;
}

std::size_t index(int x, int y) {
    return static_cast<std::size_t>(y * kSize + x);
}

// Pixels whose ray meets the focal shape (exact intersection, independent of the renderer).
std::vector<std::uint8_t> focalFootprint(const Figure& f) {
    std::vector<std::uint8_t> hit(static_cast<std::size_t>(kSize * kSize), 0);
    const CameraFrame cf = cameraFrame(f.camera, kSize, kSize);
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            hit[index(x, y)] = f.shape && f.shape->intersect(cf.rayD(x, y)) ? 1 : 0;
        }
    }
    return hit;
}

// Pixels whose ray meets a liver voxel (nearest label), by a fine walk through the label volume.
std::vector<std::uint8_t> liverFootprint(const Camera& camera) {
    std::vector<std::uint8_t> hit(static_cast<std::size_t>(kSize * kSize), 0);
    const CameraFrame cf = cameraFrame(camera, kSize, kSize);
    const Volume& lab = *phantom().labels;
    const ivec3 n = lab.dims();
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const DRay r = cf.rayD(x, y);
            for (double t = 0.0; t < 1000.0; t += 0.5) {
                const ivec3 i = ivec3(glm::round(lab.indexFromWorld(r.origin + t * r.direction)));
                if (glm::all(glm::greaterThanEqual(i, ivec3(0))) && glm::all(glm::lessThan(i, n)) &&
                    lab.value(i.x, i.y, i.z) ==
                        static_cast<float>(synthetic::PhantomLabel::Liver)) {
                    hit[index(x, y)] = 1;
                    break;
                }
            }
        }
    }
    return hit;
}

// Hue in degrees [0, 360) and saturation of a (premultiplied) colour; both scale-invariant.
struct HueSat {
    double hueDeg = 0.0;
    double sat = 0.0;
};
HueSat hueSat(const vec4& p) {
    const double r = p.x, g = p.y, b = p.z;
    const double mx = std::max({r, g, b});
    const double mn = std::min({r, g, b});
    HueSat h;
    if (!(mx > 0.0) || mx == mn) {
        return h;
    }
    h.sat = (mx - mn) / mx;
    const double d = mx - mn;
    double hue = mx == r   ? std::fmod((g - b) / d, 6.0)
                 : mx == g ? (b - r) / d + 2.0
                           : (r - g) / d + 4.0;
    hue *= 60.0;
    h.hueDeg = hue < 0.0 ? hue + 360.0 : hue;
    return h;
}

double hueDistanceDeg(double a, double b) {
    const double d = std::abs(a - b);
    return std::min(d, 360.0 - d);
}

// A clearly focal colour: lit, saturated and within 15 deg of the object's hue.
bool isFocalColour(const vec4& p, double hueDeg) {
    const HueSat h = hueSat(p);
    return p.w > 0.1f && h.sat >= 0.5 && hueDistanceDeg(h.hueDeg, hueDeg) <= 15.0;
}

// Liver outline pixels (liver footprint pixels with a 4-neighbour outside it) that lie outside
// the focal footprint; `lit` counts those with alpha > 0.05.
struct Outline {
    int pixels = 0;
    int lit = 0;
};
Outline liverOutlineOutside(const Figure& f, const std::vector<std::uint8_t>& focal) {
    const auto liver = liverFootprint(f.camera);
    Outline o;
    for (int y = 1; y < kSize - 1; ++y) {
        for (int x = 1; x < kSize - 1; ++x) {
            const auto at = [&](int xx, int yy) { return liver[index(xx, yy)] != 0; };
            const bool edge =
                at(x, y) && (!at(x - 1, y) || !at(x + 1, y) || !at(x, y - 1) || !at(x, y + 1));
            if (edge && focal[index(x, y)] == 0) {
                ++o.pixels;
                o.lit += f.image.at(x, y).w > 0.05f ? 1 : 0;
            }
        }
    }
    return o;
}

// Figs. 4, 5, 7: vessel red and tumour green inside the footprint (and no focal green outside
// it: no context mode has green), and at least `litFraction` of the liver outline outside the
// footprint lit by the context.
void expectContextAroundFocus(const std::string& name, double litFraction) {
    const Figure f = renderFigure(name);
    ASSERT_TRUE(f.shape.has_value()) << name;
    ASSERT_TRUE(f.preset.settings.focal.enabled) << name;
    const auto focal = focalFootprint(f);
    int inside = 0, red = 0, green = 0, greenOutside = 0;
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const vec4 p = f.image.at(x, y);
            if (focal[index(x, y)] != 0) {
                ++inside;
                red += isFocalColour(p, 0.0) ? 1 : 0;
                green += isFocalColour(p, 120.0) ? 1 : 0;
            } else {
                greenOutside += isFocalColour(p, 120.0) ? 1 : 0;
            }
        }
    }
    ASSERT_GT(inside, 400) << name;  // the 50 mm sphere covers about 1/20 of the image
    EXPECT_GE(red, inside / 10) << name;
    EXPECT_GE(green, inside / 20) << name;
    EXPECT_EQ(greenOutside, 0) << name;
    const Outline o = liverOutlineOutside(f, focal);
    ASSERT_GT(o.pixels, 100) << name;
    EXPECT_GE(o.lit, litFraction * o.pixels) << name;
    test::compareWithGolden(f.image, "paper_" + name.substr(std::string("paper-").size()));
}

TEST(PaperFigures, Fig2BoundaryContextLightsTheLiverOutline) {
    const Figure f = renderFigure("paper-fig2");
    EXPECT_EQ(f.preset.settings.context.mode, ContextMode::Boundary);
    EXPECT_FALSE(f.preset.settings.focal.enabled);
    const Outline o = liverOutlineOutside(f, std::vector<std::uint8_t>(kSize * kSize, 0));
    ASSERT_GT(o.pixels, 100);
    EXPECT_GE(o.lit, o.pixels * 9 / 10);
    // Silhouette enhancement: against the same preset with ks = 0, the liver outline (where its
    // surface is seen edge-on) gains more opacity than the liver's face-on interior (measured:
    // x3.1 against x2.5; the interior gains too, from the random gradients of noise mask voxels).
    const Figure flat = renderFigure("paper-fig2", {"context.boundary.ks=0"});
    const auto liver = liverFootprint(f.camera);
    double outline[2] = {0.0, 0.0}, interior[2] = {0.0, 0.0};
    int nOutline = 0, nInterior = 0;
    for (int y = 3; y < kSize - 3; ++y) {
        for (int x = 3; x < kSize - 3; ++x) {
            if (liver[index(x, y)] == 0) {
                continue;
            }
            int outside = 0;  // liver-free pixels within 3 px
            for (int dy = -3; dy <= 3; ++dy) {
                for (int dx = -3; dx <= 3; ++dx) {
                    outside += liver[index(x + dx, y + dy)] == 0 ? 1 : 0;
                }
            }
            const bool edge = liver[index(x - 1, y)] == 0 || liver[index(x + 1, y)] == 0 ||
                              liver[index(x, y - 1)] == 0 || liver[index(x, y + 1)] == 0;
            double* acc = edge ? outline : outside == 0 ? interior : nullptr;
            if (acc != nullptr) {
                acc[0] += f.image.at(x, y).w;
                acc[1] += flat.image.at(x, y).w;
                (edge ? nOutline : nInterior) += 1;
            }
        }
    }
    ASSERT_GT(nOutline, 100);
    ASSERT_GT(nInterior, 500);
    ASSERT_GT(outline[1], 0.0);
    ASSERT_GT(interior[1], 0.0);
    EXPECT_GT(outline[0] / outline[1], 1.1 * (interior[0] / interior[1]))
        << "outline gain " << outline[0] / outline[1] << ", interior gain "
        << interior[0] / interior[1];
    test::compareWithGolden(f.image, "paper_fig2");
}

TEST(PaperFigures, Fig4BoundaryContextAroundFocalDvr) {
    expectContextAroundFocus("paper-fig4", 0.9);
}

TEST(PaperFigures, Fig5DmipContextAroundFocalDvr) {
    expectContextAroundFocus("paper-fig5", 0.9);
}

TEST(PaperFigures, Fig7IsoContextAroundFocalDvr) {
    // The iso context lights the outline only where a ray's values reach 90 HU: at the grazing top
    // and bottom edges of the lobes, thin in this test's 3.75 mm slices, they do not (measured: 142
    // of 200 outline pixels lit, the unlit ones all on those edges), so 2/3 here.
    expectContextAroundFocus("paper-fig7", 2.0 / 3.0);
}

// Fig. 6: context off; nothing outside the footprint is lit, the vessels and tumour inside are,
// and the camera is the framing of the shape (its bound at 80 +- 5 % of the image).
TEST(PaperFigures, Fig6ContextOffLightsOnlyTheFramedFocalRegion) {
    const Figure f = renderFigure("paper-fig6");
    EXPECT_EQ(f.preset.settings.context.mode, ContextMode::Off);
    ASSERT_TRUE(f.shape.has_value());
    const auto focal = focalFootprint(f);
    int inside = 0, lit = 0, red = 0, green = 0;
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const vec4 p = f.image.at(x, y);
            if (focal[index(x, y)] == 0) {
                EXPECT_EQ(p, vec4(0.0f)) << x << "," << y;
            } else {
                ++inside;
                lit += p.w > 0.05f ? 1 : 0;
                red += isFocalColour(p, 0.0) ? 1 : 0;
                green += isFocalColour(p, 120.0) ? 1 : 0;
            }
        }
    }
    EXPECT_GT(inside, kSize * kSize / 3);  // enlarged: a disc of 80 % of the width
    EXPECT_GE(lit, inside / 5);
    EXPECT_GE(red, inside / 10);
    EXPECT_GE(green, inside / 20);
    for (const int n : {kSize, f.preset.image.width}) {
        const PixelRect r = f.shape->screenBounds(f.camera, n, n);
        const double frac = static_cast<double>(std::max(r.width(), r.height())) / n;
        EXPECT_GE(frac, 0.75) << n;
        EXPECT_LE(frac, 0.85) << n;
    }
    // The preset's camera is what frameFocalShape gives for its view direction.
    const Camera framed =
        frameFocalShape(f.camera, *f.shape, f.preset.image.width, f.preset.image.height);
    EXPECT_NEAR(framed.distanceMm(), f.camera.distanceMm(), 0.01 * f.camera.distanceMm());
    test::compareWithGolden(f.image, "paper_fig6");
}

}  // namespace
}  // namespace focal
