// image_io tests: PNG and PFM (PF4 / PF / Pf) round trips, bit-exact for floats, row order
// (row 0 = top), and every malformed file refused with an IoError naming it.
// METHOD §4 (the images metrics compare). Files only inside a TempDir.
#include "io/image_io.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "io/io_error.h"
#include "tests/test_util.h"

namespace focal::io {
namespace {

Image pattern(int w, int h) {
    Image img(w, h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const float a = static_cast<float>(x + 1) / static_cast<float>(w);
            img.at(x, y) =
                vec4(a * 0.5f, a * static_cast<float>(y) / static_cast<float>(h), a * 0.25f, a);
        }
    }
    return img;
}

void writeBytes(const std::filesystem::path& p, const std::string& bytes) {
    std::ofstream f(p, std::ios::binary);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

template <typename F>
void expectIoError(F&& f, const std::filesystem::path& path, const std::string& what) {
    try {
        f();
        FAIL() << "no IoError for " << path;
    } catch (const IoError& e) {
        EXPECT_EQ(e.path(), path.string());
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
}

TEST(ImageIo, PngRoundTripEqualsToRgba8) {
    test::TempDir dir;
    const Image img = pattern(7, 5);
    const vec3 bg(0.1f, 0.2f, 0.3f);
    writePng(dir / "a.png", img, bg);
    const Rgba8Image back = readPng(dir / "a.png");
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.pixels, img.toRgba8(bg));
    // Row 0 is the top row: pixel (0, 0) has green 0, the bottom row does not.
    EXPECT_EQ(back.pixels[1], toByte(0.0f + (1.0f - img.at(0, 0).w) * bg.y));
}

TEST(ImageIo, PfmRgbaRoundTripIsBitExact) {
    test::TempDir dir;
    Image img = pattern(9, 4);
    img.at(3, 2) = vec4(-0.25f, 1e-30f, 3.5e7f, 0.125f);  // signed differences, extremes
    writePfm(dir / "a.pfm", img);
    const Image back = readPfm(dir / "a.pfm");
    ASSERT_EQ(back.width(), 9);
    ASSERT_EQ(back.height(), 4);
    EXPECT_EQ(std::memcmp(back.pixels().data(), img.pixels().data(), img.pixelCount() * 16), 0);
    // Header and size: "PF4\n9 4\n-1.0\n" + 9 * 4 * 4 floats.
    std::ifstream f(dir / "a.pfm", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    EXPECT_EQ(bytes.substr(0, 12), "PF4\n9 4\n-1.0");
    EXPECT_EQ(bytes.size(), 13u + 9u * 4u * 16u);
}

TEST(ImageIo, PfmRgbDropsAlphaAndIsBottomUp) {
    test::TempDir dir;
    const Image img = pattern(3, 2);
    writePfm(dir / "rgb.pfm", img, PfmChannels::Rgb);
    std::ifstream f(dir / "rgb.pfm", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    ASSERT_EQ(bytes.substr(0, 11), "PF\n3 2\n-1.0");
    ASSERT_EQ(bytes.size(), 12u + 3u * 2u * 12u);
    // The first stored pixel is the bottom-left one, (0, 1).
    float first[3];
    std::memcpy(first, bytes.data() + 12, 12);
    EXPECT_EQ(first[1], img.at(0, 1).y);
    const Image back = readPfm(dir / "rgb.pfm");
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 3; ++x) {
            EXPECT_EQ(back.at(x, y), vec4(vec3(img.at(x, y)), 1.0f));
        }
    }
}

TEST(ImageIo, ReadsGreyBigEndianPfm) {
    test::TempDir dir;
    // 2 x 1 "Pf", big-endian (positive scale): 1.0f = 3f800000, 0.5f = 3f000000.
    std::string b = "Pf\n2 1\n1.0\n";
    b += std::string("\x3f\x80\x00\x00", 4);
    b += std::string("\x3f\x00\x00\x00", 4);
    writeBytes(dir / "g.pfm", b);
    const Image img = readPfm(dir / "g.pfm");
    EXPECT_EQ(img.at(0, 0), vec4(1.0f, 1.0f, 1.0f, 1.0f));
    EXPECT_EQ(img.at(1, 0), vec4(0.5f, 0.5f, 0.5f, 1.0f));
}

TEST(ImageIo, MalformedFilesAreRefusedNamingTheFile) {
    test::TempDir dir;
    const auto missing = dir / "missing.pfm";
    expectIoError([&] { readPfm(missing); }, missing, "cannot open");
    expectIoError([&] { readPng(missing); }, missing, "cannot read PNG");
    const auto magic = dir / "magic.pfm";
    writeBytes(magic, "P6\n2 2\n255\n");
    expectIoError([&] { readPfm(magic); }, magic, "magic");
    const auto trunc = dir / "trunc.pfm";
    writeBytes(trunc, "PF4\n4 4\n-1.0\n" + std::string(20, '\0'));
    expectIoError([&] { readPfm(trunc); }, trunc, "truncated");
    const auto huge = dir / "huge.pfm";
    writeBytes(huge, "PF4\n100000 100000\n-1.0\n");
    expectIoError([&] { readPfm(huge); }, huge, "size");
    const auto header = dir / "header.pfm";
    writeBytes(header, "PF4\n4 x\n-1.0\n");
    expectIoError([&] { readPfm(header); }, header, "header");
    const auto zero = dir / "zero.pfm";
    writeBytes(zero, "PF4\n1 1\n0\n" + std::string(16, '\0'));
    expectIoError([&] { readPfm(zero); }, zero, "scale");
    const auto notpng = dir / "not.png";
    writeBytes(notpng, "hello");
    expectIoError([&] { readPng(notpng); }, notpng, "cannot read PNG");
    const auto nodir = dir / "no" / "such" / "dir.png";
    expectIoError([&] { writePng(nodir, pattern(2, 2)); }, nodir, "cannot write PNG");
    expectIoError([&] { writePfm(dir / "no" / "x.pfm", pattern(2, 2)); }, dir / "no" / "x.pfm",
                  "cannot open");
    expectIoError([&] { writePfm(dir / "e.pfm", Image()); }, dir / "e.pfm", "empty");
}

}  // namespace
}  // namespace focal::io
