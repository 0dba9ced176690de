// Single-file loading: ITK-written NRRD / NHDR / NIfTI / MetaImage round trips (geometry and every
// voxel), pixel-type mapping, NaN/Inf policy, writeNrrd, the phantom, label geometry,
// progress/cancel. METHOD §0. Tolerances: NIfTI stores geometry as float32 (1e-4 mm); others are
// exact to 1e-9.
#include "io/volume_loader.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "tests/io/io_test_helpers.h"

namespace focal::test {
namespace {

using io::loadVolume;

// An oblique, non-trivial patient frame: rotation about z by 30 deg then about x by 10 deg.
TestImage obliqueImage(TestPixel pixel) {
    TestImage t = makeImage(20, 16, 8, pixel, hashValue);
    const double a = 30.0 * std::numbers::pi / 180.0;
    const double b = 10.0 * std::numbers::pi / 180.0;
    const dmat3 rz(dvec3(std::cos(a), std::sin(a), 0), dvec3(-std::sin(a), std::cos(a), 0),
                   dvec3(0, 0, 1));
    const dmat3 rx(dvec3(1, 0, 0), dvec3(0, std::cos(b), std::sin(b)),
                   dvec3(0, -std::sin(b), std::cos(b)));
    const dmat3 d = rx * rz;
    for (int c = 0; c < 3; ++c) {
        for (int r = 0; r < 3; ++r) {
            t.direction[static_cast<std::size_t>(r * 3 + c)] = d[c][r];
        }
    }
    t.spacing = {0.7, 0.8, 2.5};
    t.origin = {-22.05, -30.5, 100.0};
    return t;
}

void expectSameGeometry(const Volume& v, const TestImage& t, double tolMm) {
    EXPECT_EQ(v.dims(), ivec3(static_cast<int>(t.dims[0]), static_cast<int>(t.dims[1]),
                              static_cast<int>(t.dims[2])));
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(v.spacingMm()[a], t.spacing[static_cast<std::size_t>(a)], tolMm)
            << "axis " << a;
        EXPECT_NEAR(v.geometry().originMm[a], t.origin[static_cast<std::size_t>(a)], tolMm)
            << "axis " << a;
        for (int r = 0; r < 3; ++r) {
            EXPECT_NEAR(v.geometry().direction[a][r],
                        t.direction[static_cast<std::size_t>(r * 3 + a)], 1e-5);
        }
    }
}

void expectSameValues(const Volume& v, const TestImage& t) {
    ASSERT_EQ(v.voxelCount(), t.values.size());
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < t.values.size(); ++i) {
        wrong += static_cast<double>(v.valueAt(i)) !=
                 static_cast<double>(static_cast<float>(t.values[i]));
    }
    EXPECT_EQ(wrong, 0u);
}

struct FormatCase {
    const char* name;
    const char* suffix;
    bool compress;
    double tolMm;
};

class RoundTrip : public ::testing::TestWithParam<FormatCase> {};

TEST_P(RoundTrip, GeometryAndEveryVoxelSurvive) {
    TempDir dir;
    const FormatCase& c = GetParam();
    const TestImage t = obliqueImage(TestPixel::Int16);
    const std::string path = (dir / (std::string("vol") + c.suffix)).string();
    writeTestImage(t, path, c.compress);
    const VolumePtr v = loadVolume(path);
    EXPECT_EQ(v->voxelType(), VoxelType::Int16);
    expectSameGeometry(*v, t, c.tolMm);
    expectSameValues(*v, t);
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(FormatCase{"NrrdGzip", ".nrrd", true, 1e-9},
                                           FormatCase{"NhdrRaw", ".nhdr", false, 1e-9},
                                           FormatCase{"Nifti", ".nii", false, 1e-4},
                                           FormatCase{"NiftiGzip", ".nii.gz", true, 1e-4},
                                           FormatCase{"Mha", ".mha", false, 1e-9},
                                           FormatCase{"MhdRaw", ".mhd", false, 1e-9}),
                         [](const auto& p) { return std::string(p.param.name); });

TEST(PixelTypes, Uint8BecomesInt16AndFractionalFloatStaysFloat) {
    TempDir dir;
    TestImage u8 = makeImage(8, 8, 4, TestPixel::UInt8, [](auto i, auto j, auto k) {
        return double((i + j * 8 + k * 64) % 256);
    });
    writeTestImage(u8, (dir / "u8.nrrd").string(), false);
    const VolumePtr a = loadVolume((dir / "u8.nrrd").string());
    EXPECT_EQ(a->voxelType(), VoxelType::Int16);
    expectSameValues(*a, u8);

    TestImage f = makeImage(8, 8, 4, TestPixel::Float32, [](auto i, auto j, auto k) {
        return 0.25 * double(i) - 0.125 * double(j + k);
    });
    writeTestImage(f, (dir / "f.nrrd").string(), true);
    const VolumePtr b = loadVolume((dir / "f.nrrd").string());
    EXPECT_EQ(b->voxelType(), VoxelType::Float32);
    expectSameValues(*b, f);

    // Doubles that are all integers within int16 range are stored losslessly as int16.
    TestImage d = makeImage(8, 8, 4, TestPixel::Float64,
                            [](auto i, auto j, auto k) { return double(i) - double(j * k); });
    writeTestImage(d, (dir / "d.mha").string(), false);
    const VolumePtr c = loadVolume((dir / "d.mha").string());
    EXPECT_EQ(c->voxelType(), VoxelType::Int16);
    expectSameValues(*c, d);
}

TEST(NonFinite, CountedReportedAndReplacedByTheSmallestFiniteValue) {
    TempDir dir;
    TestImage t = makeImage(8, 8, 4, TestPixel::Float32,
                            [](auto i, auto j, auto k) { return 0.5 + double(i + j + k); });
    t.values[3] = std::numeric_limits<double>::quiet_NaN();
    t.values[10] = std::numeric_limits<double>::infinity();
    t.values[11] = -std::numeric_limits<double>::infinity();
    const std::string path = (dir / "nan.nrrd").string();
    writeTestImage(t, path, true);
    const VolumePtr v = loadVolume(path);
    EXPECT_EQ(v->info().nonFiniteReplaced, 3u);
    ASSERT_FALSE(v->info().warnings.empty());
    EXPECT_NE(v->info().warnings.back().find("3 NaN/Inf"), std::string::npos);
    EXPECT_EQ(v->valueAt(3), 0.5f);
    EXPECT_EQ(v->valueAt(10), 0.5f);
    EXPECT_EQ(v->valueAt(11), 0.5f);
    EXPECT_EQ(v->minValue(), 0.5f);
    for (std::size_t i = 0; i < v->voxelCount(); ++i) {
        ASSERT_TRUE(std::isfinite(v->valueAt(i)));
    }
}

TEST(WriteNrrd, ReloadsWithIdenticalBytesGeometryAndUnit) {
    TempDir dir;
    const VolumePtr p = loadVolume("phantom:32x24x8");
    const std::string path = (dir / "p.nrrd").string();
    io::writeNrrd(*p, path);
    const VolumePtr q = loadVolume(path);
    EXPECT_EQ(q->contentHash(), p->contentHash());
    EXPECT_EQ(q->info().modality, p->info().modality);
    EXPECT_EQ(q->info().valueUnit, p->info().valueUnit);
    EXPECT_THROW(io::writeNrrd(*p, (dir / "p.png").string()), io::IoError);
}

TEST(Phantom, DefaultAndSizedSpecsLoad) {
    const VolumePtr sized = loadVolume("phantom:32x24x8");
    EXPECT_EQ(sized->dims(), ivec3(32, 24, 8));
    // Physical extent of the default phantom kept: 256 * 0.7 mm across, 60 * 2.5 mm deep.
    EXPECT_NEAR(sized->spacingMm().x * 32, 0.7 * 256, 1e-9);
    EXPECT_NEAR(sized->spacingMm().z * 8, 2.5 * 60, 1e-9);
    EXPECT_EQ(sized->voxelType(), VoxelType::Int16);
}

TEST(LabelVolume, AcceptsMatchingGeometryAndRefusesWithTheNumbers) {
    TempDir dir;
    TestImage ct = obliqueImage(TestPixel::Int16);
    writeTestImage(ct, (dir / "ct.nrrd").string(), true);
    const VolumePtr v = loadVolume((dir / "ct.nrrd").string());
    TestImage labels = ct;
    labels.pixel = TestPixel::UInt8;
    for (double& x : labels.values) {
        x = x > 0 ? 2 : 0;
    }
    writeTestImage(labels, (dir / "same.nrrd").string(), true);
    EXPECT_EQ(io::loadLabelVolume((dir / "same.nrrd").string(), *v)->dims(), v->dims());
    labels.origin[0] += 0.005 * ct.spacing[0];  // 0.005 voxel: within tolerance
    writeTestImage(labels, (dir / "close.nrrd").string(), true);
    EXPECT_NO_THROW(io::loadLabelVolume((dir / "close.nrrd").string(), *v));
    labels.origin[0] += 0.02 * ct.spacing[0];  // 0.025 voxel: refused
    writeTestImage(labels, (dir / "off.nrrd").string(), true);
    try {
        io::loadLabelVolume((dir / "off.nrrd").string(), *v);
        FAIL() << "expected a refusal";
    } catch (const io::IoError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("off.nrrd"), std::string::npos) << m;
        // 0.025 voxel along world x is 0.025 * cos 30 deg = 0.02165 voxel along the oblique index
        // axis.
        EXPECT_NE(m.find("0.02165 voxel"), std::string::npos) << m;
        EXPECT_NE(m.find("origin"), std::string::npos) << m;
    }
    TestImage small = makeImage(10, 16, 8, TestPixel::UInt8, [](auto, auto, auto) { return 1.0; });
    writeTestImage(small, (dir / "small.nrrd").string(), true);
    EXPECT_THROW(io::loadLabelVolume((dir / "small.nrrd").string(), *v), io::IoError);
    TestImage frac = ct;
    frac.pixel = TestPixel::Float32;
    frac.values[0] = 0.5;
    writeTestImage(frac, (dir / "frac.nrrd").string(), true);
    EXPECT_THROW(io::loadLabelVolume((dir / "frac.nrrd").string(), *v), io::IoError);
}

TEST(Progress, FractionsAreOrderedAndEndAtOne) {
    TempDir dir;
    writeTestImage(obliqueImage(TestPixel::Int16), (dir / "v.nrrd").string(), true);
    std::vector<double> seen;
    io::LoadOptions options;
    options.progress = [&](double f, const std::string&) {
        seen.push_back(f);
        return true;
    };
    loadVolume((dir / "v.nrrd").string(), options);
    ASSERT_GE(seen.size(), 2u);
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_EQ(seen.front(), 0.0);
    EXPECT_EQ(seen.back(), 1.0);
}

TEST(Progress, CancelAtTheFirstCallbackThrowsCancelledAndStops) {
    TempDir dir;
    writeTestImage(obliqueImage(TestPixel::Int16), (dir / "v.nrrd").string(), true);
    for (const std::string& path : {(dir / "v.nrrd").string(), std::string("phantom:32x32x8")}) {
        int calls = 0;
        io::LoadOptions options;
        options.progress = [&](double, const std::string&) {
            ++calls;
            return false;
        };
        const auto start = std::chrono::steady_clock::now();
        EXPECT_THROW(loadVolume(path, options), Cancelled) << path;
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        EXPECT_EQ(calls, 1) << path;
        RecordProperty("cancel_ms", std::to_string(ms));
    }
}

}  // namespace
}  // namespace focal::test
