// Golden images (128x128 RGBA PFM in tests/golden/) of each context mode on the phantom, framed on
// the liver, with the presets' settings; each render also checks a property of its mode. Regenerate
// only with FOCAL_UPDATE_GOLDEN=1 (then look at them). Compared RGBA, bit for bit
// (golden_compare.h).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "io/image_io.h"
#include "io/preset_io.h"
#include "renderer/eval/image_metrics.h"
#include "renderer/synthetic/phantom.h"
#include "tests/renderer/golden_compare.h"
#include "tests/renderer/render_scene.h"

namespace focal {
namespace {

constexpr int kSize = 128;

struct GoldenScene {
    test::Scene scene;
    dvec3 liverCentre{0.0};
};

const GoldenScene& goldenScene() {
    static const GoldenScene g = [] {
        GoldenScene s;
        const auto ph =
            synthetic::makeAbdominalPhantom(synthetic::phantomOptionsForDims(ivec3(128, 128, 40)));
        s.scene.volume = ph.ct;
        s.scene.labels = ph.labels;
        RenderSettings all;
        all.context.mode = ContextMode::Boundary;
        s.scene.prepare(all, true);
        // The phantom's liver spans about (-66..50, -45..42, -45..75) mm about the centre.
        s.liverCentre = ph.ct->centreWorld() + dvec3(-8.0, -2.0, 15.0);
        Camera c;
        c.eyeMm = s.liverCentre + dvec3(0.0, -400.0, 0.0);  // anterior view (LPS: -y)
        c.targetMm = s.liverCentre;
        c.up = dvec3(0.0, 0.0, 1.0);
        c.fovYDeg = 30.0;
        s.scene.camera = fitCamera(c, s.liverCentre, 75.0, 1.0);
        return s;
    }();
    return g;
}

// Pixels whose ray meets a liver voxel (nearest label), by a fine walk through the label volume.
std::vector<std::uint8_t> liverFootprint(const test::Scene& sc) {
    std::vector<std::uint8_t> hit(static_cast<std::size_t>(kSize * kSize), 0);
    const CameraFrame cf = cameraFrame(sc.camera, kSize, kSize);
    const Volume& lab = *sc.labels;
    const ivec3 n = lab.dims();
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const DRay r = cf.rayD(x, y);
            for (double t = 0.0; t < 800.0; t += 0.5) {
                const ivec3 i = ivec3(glm::round(lab.indexFromWorld(r.origin + t * r.direction)));
                if (glm::all(glm::greaterThanEqual(i, ivec3(0))) && glm::all(glm::lessThan(i, n)) &&
                    lab.value(i.x, i.y, i.z) ==
                        static_cast<float>(synthetic::PhantomLabel::Liver)) {
                    hit[static_cast<std::size_t>(y * kSize + x)] = 1;
                    break;
                }
            }
        }
    }
    return hit;
}

Image renderPreset(const std::string& presetName, const FocalShape* shape) {
    const GoldenScene& g = goldenScene();
    const io::Preset p =
        io::loadPreset(std::string(FOCAL_SOURCE_DIR) + "/presets/" + presetName + ".json").preset;
    test::Scene sc = g.scene;
    sc.contextTf = p.contextTf;
    sc.focalTf = p.focalTf;
    RenderInputs in = sc.inputs();
    in.focalShape = shape;
    Image img(kSize, kSize);
    FrameStats st;
    CpuRenderer r;
    r.render(in, p.settings, img, st);
    EXPECT_TRUE(test::invariantHolds(img)) << presetName;
    return img;
}

TEST(Golden, BoundaryLightsTheLiverOutline) {
    const Image img = renderPreset("liver-boundary", nullptr);
    const auto foot = liverFootprint(goldenScene().scene);
    int outline = 0, lit = 0;
    for (int y = 1; y < kSize - 1; ++y) {
        for (int x = 1; x < kSize - 1; ++x) {
            const auto at = [&](int xx, int yy) {
                return foot[static_cast<std::size_t>(yy * kSize + xx)];
            };
            if (at(x, y) && (!at(x - 1, y) || !at(x + 1, y) || !at(x, y - 1) || !at(x, y + 1))) {
                ++outline;
                lit += img.at(x, y).w > 0.05f ? 1 : 0;
            }
        }
    }
    ASSERT_GT(outline, 50);
    EXPECT_GE(lit, outline * 8 / 10);
    test::compareWithGolden(img, "context_boundary");
}

TEST(Golden, DmipIsOneGreyRampLayer) {
    const Image img = renderPreset("liver-dmip", nullptr);
    // colour_lo = 0, colour_hi = 1, opacity scale 1: premultiplied grey = value * alpha = alpha^2.
    int lit = 0;
    for (const vec4& p : img.pixels()) {
        EXPECT_NEAR(p.x, p.w * p.w, 1e-5f);
        EXPECT_EQ(p.x, p.y);
        lit += p.w > 0.05f ? 1 : 0;
    }
    EXPECT_GT(lit, 500);
    test::compareWithGolden(img, "context_dmip");
}

TEST(Golden, IsoIsAnOpaqueSurface) {
    const Image img = renderPreset("liver-iso", nullptr);
    int hit = 0;
    for (const vec4& p : img.pixels()) {
        EXPECT_TRUE(p.w == 0.0f || p.w == 1.0f) << p.w;  // opacity 1: hit or miss, nothing between
        hit += p.w == 1.0f ? 1 : 0;
    }
    EXPECT_GT(hit, 500);
    test::compareWithGolden(img, "context_iso");
}

TEST(Golden, DvrCoversTheLiverFootprint) {
    const Image img = renderPreset("liver-dvr", nullptr);
    const auto foot = liverFootprint(goldenScene().scene);
    int inFoot = 0, covered = 0;
    for (std::size_t i = 0; i < foot.size(); ++i) {
        if (foot[i]) {
            ++inFoot;
            covered += img.pixels()[i].w > 0.2f ? 1 : 0;
        }
    }
    ASSERT_GT(inFoot, 500);
    EXPECT_GE(covered, inFoot * 9 / 10);
    test::compareWithGolden(img, "context_dvr");
}

TEST(Golden, OffLightsOnlyTheFocalFootprint) {
    const GoldenScene& g = goldenScene();
    EXPECT_EQ(test::imageAlphaSum(renderPreset("liver-off", nullptr)), 0.0);  // no shape: empty
    const FocalShape sphere(Pose{g.liverCentre, {1, 0, 0, 0}, dvec3(70.0)}, Sphere{});
    const Image img = renderPreset("liver-off", &sphere);
    const CameraFrame cf = cameraFrame(g.scene.camera, kSize, kSize);
    int inside = 0;
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            if (!sphere.intersect(cf.rayD(x, y))) {
                EXPECT_EQ(img.at(x, y).w, 0.0f);
            } else {
                inside += img.at(x, y).w > 0.0f ? 1 : 0;
            }
        }
    }
    EXPECT_GT(inside, 100);
    test::compareWithGolden(img, "context_off_focal_sphere");
}

}  // namespace
}  // namespace focal
