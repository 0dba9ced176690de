// The hostile-input table: each case builds one bad input in a TempDir and names the words the
// IoError message must contain (including the offending file's name). Runs under ASan + UBSan too.
// METHOD: none (error surface, docs/IO.md); no case may crash, hang (FIFO) or leak.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <fstream>
#include <limits>

#include "io/volume_loader.h"
#include "tests/io/io_test_helpers.h"

namespace focal::test {
namespace {

namespace fs = std::filesystem;

std::string g_denied;  // the path the injected open() refuses with EACCES

int denyingOpen(const char* path, int flags) {
    if (g_denied == path) {
        errno = EACCES;
        return -1;
    }
    return ::open(path, flags);
}

void writeText(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

void truncateTo(const fs::path& path, std::uintmax_t size) {
    fs::resize_file(path, size);
}

std::string nrrdHeader(const std::string& type, const std::string& sizes,
                       const std::string& extra) {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: " + sizes + "\n" + extra +
           "encoding: raw\nendian: little\n\n";
}

std::string mhaHeader(const std::string& spacing) {
    return "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementSpacing = " + spacing +
           "\nElementType = MET_SHORT\nElementDataFile = LOCAL\n";
}

TestImage smallImage(TestPixel pixel = TestPixel::Int16) {
    return makeImage(6, 5, 4, pixel, hashValue);
}

SeriesSpec tiltedSeries() {
    SeriesSpec s;
    const double t = 15.0 * 3.14159265358979 / 180.0;
    s.orientation = {1, 0, 0, 0, std::cos(t), -std::sin(t)};
    for (int k = 0; k < s.nz; ++k) {
        s.positions.push_back({0.0, 0.0, 2.0 * k});
    }
    return s;
}

struct Hostile {
    const char* name;
    // Builds the input in dir; returns the path to load; may set options.
    std::function<std::string(const fs::path& dir, io::LoadOptions& options)> make;
    std::vector<std::string> words;
};

std::string lower(std::string s) {
    for (char& c : s) {
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    return s;
}

const std::vector<Hostile>& cases() {
    static const std::vector<Hostile> table = {
        {"NotFound",
         [](const fs::path& d, io::LoadOptions&) { return (d / "missing.nrrd").string(); },
         {"missing.nrrd", "not found"}},
        {"FileUsedAsDirectory",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "file.nrrd", "x");
             return (d / "file.nrrd" / "inner.nrrd").string();
         },
         {"inner.nrrd", "is a file, not a directory"}},
        {"DirectoryUsedAsFile",
         [](const fs::path& d, io::LoadOptions&) {
             fs::create_directories(d / "vol.nrrd");
             return (d / "vol.nrrd").string();
         },
         {"vol.nrrd", "is a directory"}},
        {"Fifo",
         [](const fs::path& d, io::LoadOptions&) {
             ::mkfifo((d / "pipe.nrrd").c_str(), 0600);
             return (d / "pipe.nrrd").string();
         },
         {"pipe.nrrd", "fifo"}},
        {"NotReadableEacces",
         [](const fs::path& d, io::LoadOptions&) {
             writeTestImage(smallImage(), (d / "locked.nrrd").string(), true);
             g_denied = (d / "locked.nrrd").string();
             return g_denied;
         },
         {"locked.nrrd", "permission denied"}},
        {"FileInSeriesNotReadable",
         [](const fs::path& d, io::LoadOptions&) {
             const auto files = writeSeries(d / "series", SeriesSpec{});
             g_denied = files[2];
             return (d / "series").string();
         },
         {"series/slice", "permission denied"}},
        {"EmptyFolder",
         [](const fs::path& d, io::LoadOptions&) {
             fs::create_directories(d / "empty");
             return (d / "empty").string();
         },
         {"empty", "folder is empty"}},
        {"FolderWithoutDicom",
         [](const fs::path& d, io::LoadOptions&) {
             fs::create_directories(d / "notes");
             writeText(d / "notes" / "readme.txt", "hello");
             return (d / "notes").string();
         },
         {"notes", "no dicom images"}},
        {"UnknownExtension",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "volume.xyz", "12345");
             return (d / "volume.xyz").string();
         },
         {"volume.xyz", "unrecognised format"}},
        {"GarbageNrrd",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "garbage.nrrd", "this is not a volume at all\n");
             return (d / "garbage.nrrd").string();
         },
         {"garbage.nrrd", "not a valid nrrd"}},
        {"EmptyFile",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "zero.mha", "");
             return (d / "zero.mha").string();
         },
         {"zero.mha", "not a valid metaimage"}},
        {"EmptyPath",
         [](const fs::path&, io::LoadOptions&) { return std::string(); },
         {"no input"}},
        {"BadPhantomSize",
         [](const fs::path&, io::LoadOptions&) { return std::string("phantom:12x"); },
         {"phantom:12x", "wxhxd"}},
        {"TwoDimensional",
         [](const fs::path& d, io::LoadOptions&) {
             TestImage t = smallImage();
             t.dims = {6, 20};
             writeTestImage(t, (d / "flat.nrrd").string(), false);
             return (d / "flat.nrrd").string();
         },
         {"flat.nrrd", "2-d", "not a volume"}},
        {"FourDimensional",
         [](const fs::path& d, io::LoadOptions&) {
             TestImage t = makeImage(4, 4, 6, TestPixel::Int16, hashValue);
             t.dims = {4, 4, 3, 2};
             writeTestImage(t, (d / "series4d.nrrd").string(), false);
             return (d / "series4d.nrrd").string();
         },
         {"series4d.nrrd", "4-d", "not a single 3-d volume"}},
        {"RgbPixels",
         [](const fs::path& d, io::LoadOptions&) {
             writeTestImage(smallImage(TestPixel::Rgb8), (d / "colour.mha").string(), false);
             return (d / "colour.mha").string();
         },
         {"colour.mha", "unsupported pixel type", "rgb"}},
        {"MoreVoxelsThanMemory",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "huge.nrrd",
                       nrrdHeader("short", "100000 100000 100000", "spacings: 1 1 1\n") + "abcd");
             return (d / "huge.nrrd").string();
         },
         {"huge.nrrd", "100000 x 100000 x 100000", "memory", "not allocating"}},
        {"ZeroSpacing",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "zero.nrrd",
                       nrrdHeader("short", "2 2 2", "spacings: 1 0 1\n") + std::string(16, '\0'));
             return (d / "zero.nrrd").string();
         },
         {"zero.nrrd", "invalid spacing", "spacings"}},
        {"NegativeSpacing",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "neg.nrrd",
                       nrrdHeader("short", "2 2 2", "spacings: 1 -2 1\n") + std::string(16, '\0'));
             return (d / "neg.nrrd").string();
         },
         {"neg.nrrd", "invalid spacing"}},
        {"NanSpacing",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "nan.nrrd",
                       nrrdHeader("short", "2 2 2", "spacings: 1 nan 1\n") + std::string(16, '\0'));
             return (d / "nan.nrrd").string();
         },
         {"nan.nrrd", "invalid spacing"}},
        {"ZeroSpaceDirection",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "dir0.nrrd", nrrdHeader("short", "2 2 2",
                                                   "space: left-posterior-superior\nspace "
                                                   "directions: (1,0,0) (0,0,0) (0,0,1)\n") +
                                            std::string(16, '\0'));
             return (d / "dir0.nrrd").string();
         },
         {"dir0.nrrd", "invalid spacing", "space directions"}},
        {"MetaImageZeroSpacing",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "zero.mha", mhaHeader("1 0 1") + std::string(128, '\0'));
             return (d / "zero.mha").string();
         },
         {"zero.mha", "invalid spacing", "elementspacing"}},
        {"TruncatedRawNrrd",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "short.nrrd",
                       nrrdHeader("short", "8 8 8", "spacings: 1 1 1\n") + std::string(300, '\0'));
             return (d / "short.nrrd").string();
         },
         {"short.nrrd", "truncated"}},
        {"TruncatedGzipNrrd",
         [](const fs::path& d, io::LoadOptions&) {
             writeTestImage(makeImage(32, 32, 16, TestPixel::Int16, hashValue),
                            (d / "cut.nrrd").string(), true);
             truncateTo(d / "cut.nrrd", fs::file_size(d / "cut.nrrd") / 2);
             return (d / "cut.nrrd").string();
         },
         {"cut.nrrd", "truncated"}},
        {"TruncatedRawMetaImage",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "cut.mha", mhaHeader("1 1 1") + std::string(50, '\0'));
             return (d / "cut.mha").string();
         },
         {"cut.mha", "truncated"}},
        {"TruncatedGzipNifti",
         [](const fs::path& d, io::LoadOptions&) {
             writeTestImage(makeImage(32, 32, 16, TestPixel::Int16, hashValue),
                            (d / "cut.nii.gz").string(), true);
             truncateTo(d / "cut.nii.gz", fs::file_size(d / "cut.nii.gz") / 2);
             return (d / "cut.nii.gz").string();
         },
         {"cut.nii.gz", "truncated"}},
        {"NrrdSpaceDirectionsWithoutSpace",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "nospace.nrrd",
                       nrrdHeader("float", "2 2 2", "space directions: (1,0,0) (0,1,0) (0,0,1)\n") +
                           std::string(32, '\0'));
             return (d / "nospace.nrrd").string();
         },
         {"nospace.nrrd", "space directions", "no 'space'"}},
        {"NanVoxelsRefused",
         [](const fs::path& d, io::LoadOptions& o) {
             TestImage t = smallImage(TestPixel::Float32);
             t.values[4] = std::numeric_limits<double>::quiet_NaN();
             t.values[7] = std::numeric_limits<double>::infinity();
             writeTestImage(t, (d / "nan.nrrd").string(), true);
             o.nonFinite = io::NonFinitePolicy::Refuse;
             return (d / "nan.nrrd").string();
         },
         {"nan.nrrd", "2 nan/inf voxels", "refused"}},
        {"AllVoxelsNan",
         [](const fs::path& d, io::LoadOptions&) {
             TestImage t = smallImage(TestPixel::Float32);
             std::fill(t.values.begin(), t.values.end(), std::numeric_limits<double>::quiet_NaN());
             writeTestImage(t, (d / "allnan.mha").string(), false);
             return (d / "allnan.mha").string();
         },
         {"allnan.mha", "every voxel is nan"}},
        {"DicomTruncatedInPixelData",
         [](const fs::path& d, io::LoadOptions&) {
             const auto files = writeSeries(d / "series", SeriesSpec{});
             truncateTo(files[4], fs::file_size(files[4]) - 100);
             return (d / "series").string();
         },
         {"series/slice", "truncated", "pixel data"}},
        {"DicomTruncatedInHeader",
         [](const fs::path& d, io::LoadOptions&) {
             const auto files = writeSeries(d / "series", SeriesSpec{});
             truncateTo(files[1], 300);
             return (d / "series").string();
         },
         {"series/slice", "truncated or corrupt", "dicom"}},
        {"SingleDicomSlice",
         [](const fs::path& d, io::LoadOptions&) {
             SeriesSpec s;
             s.nz = 1;
             return writeSeries(d / "one", s).front();
         },
         {"2-d", "single dicom slice", "not a volume"}},
        {"ScoutWithOtherOrientation",
         [](const fs::path& d, io::LoadOptions&) {
             SeriesSpec s;
             s.tweak = [](TestDicomSlice& t, int k) {
                 if (k == 3) {
                     t.orientation = {1, 0, 0, 0, 0, -1};
                 }
             };
             writeSeries(d / "series", s);
             return (d / "series").string();
         },
         {"scout", "orientation"}},
        {"LocalizerImageType",
         [](const fs::path& d, io::LoadOptions&) {
             SeriesSpec s;
             s.tweak = [](TestDicomSlice& t, int k) {
                 if (k == 5) {
                     t.imageType = "ORIGINAL\\PRIMARY\\LOCALIZER";
                 }
             };
             writeSeries(d / "series", s);
             return (d / "series").string();
         },
         {"scout", "localizer"}},
        {"MixedImageSizes",
         [](const fs::path& d, io::LoadOptions&) {
             SeriesSpec s;
             s.tweak = [](TestDicomSlice& t, int k) {
                 if (k == 2) {
                     t.nx = 8;
                     t.stored.resize(static_cast<std::size_t>(t.nx * t.ny));
                 }
             };
             writeSeries(d / "series", s);
             return (d / "series").string();
         },
         {"mixed image sizes", "8 x 12"}},
        {"DuplicateSlicePositions",
         [](const fs::path& d, io::LoadOptions&) {
             SeriesSpec s;
             s.positions.assign(static_cast<std::size_t>(s.nz), {1.0, 2.0, 3.0});
             writeSeries(d / "series", s);
             return (d / "series").string();
         },
         {"same position", "duplicate"}},
        {"StrictRefusesGantryTilt",
         [](const fs::path& d, io::LoadOptions& o) {
             writeSeries(d / "series", tiltedSeries());
             o.strict = true;
             return (d / "series").string();
         },
         {"gantry tilt of 15", "strict"}},
        {"StrictRefusesNonUniformSpacing",
         [](const fs::path& d, io::LoadOptions& o) {
             SeriesSpec s;
             s.nz = 4;
             s.positions = {{0, 0, 0}, {0, 0, 2}, {0, 0, 4}, {0, 0, 9}};
             writeSeries(d / "series", s);
             o.strict = true;
             return (d / "series").string();
         },
         {"non-uniform slice spacing", "2 x 2 mm", "1 x 5 mm", "strict"}},
        {"SeriesUidNotInFolder",
         [](const fs::path& d, io::LoadOptions& o) {
             writeSeries(d / "series", SeriesSpec{});
             o.seriesUid = "9.9.9";
             return (d / "series").string();
         },
         {"series 9.9.9 not found", "1.2.826.0.1.3680043.2.1125.1"}},
        {"GarbageDcmFile",
         [](const fs::path& d, io::LoadOptions&) {
             writeText(d / "bogus.dcm", std::string(400, 'x'));
             return (d / "bogus.dcm").string();
         },
         {"bogus.dcm", "not a readable dicom"}},
    };
    return table;
}

class HostileInput : public ::testing::TestWithParam<std::size_t> {
protected:
    void TearDown() override {
        io::setOpenFunctionForTesting(nullptr);
        g_denied.clear();
    }
};

TEST_P(HostileInput, RefusedWithAMessageNamingTheProblem) {
    const Hostile& c = cases()[GetParam()];
    TempDir dir;
    io::LoadOptions options;
    g_denied.clear();
    const std::string path = c.make(dir.path(), options);
    io::setOpenFunctionForTesting(&denyingOpen);
    try {
        io::loadVolume(path, options);
        FAIL() << c.name << ": loaded without error";
    } catch (const io::IoError& e) {
        const std::string m = lower(e.what());
        for (const std::string& w : c.words) {
            EXPECT_NE(m.find(lower(w)), std::string::npos)
                << c.name << ": '" << w << "' missing in: " << e.what();
        }
        EXPECT_FALSE(e.path().empty());
    }
}

INSTANTIATE_TEST_SUITE_P(Table, HostileInput, ::testing::Range<std::size_t>(0, cases().size()),
                         [](const auto& p) { return std::string(cases()[p.param].name); });

TEST(HostileTable, HasAtLeastThirtyCases) {
    EXPECT_GE(cases().size(), 30u);
}

TEST(HostileFolder, FifoTextFilesAndDicomdirBesideASeriesAreSkippedWithoutHanging) {
    TempDir dir;
    writeSeries(dir.path(), SeriesSpec{});
    ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
    writeText(dir / "notes.txt", "not dicom");
    writeText(dir / "DICOMDIR", std::string(200, '\0') + "DICM");
    const VolumePtr v = io::loadVolume(dir.path().string());
    EXPECT_EQ(v->dims().z, 8);
    bool warned = false;
    for (const auto& w : v->info().warnings) {
        warned = warned || w.find("3 folder entries skipped") != std::string::npos;
    }
    EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace focal::test
