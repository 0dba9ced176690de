// DICOM series through io: order by position (shuffled names), rescale applied exactly once,
// padding -> air, series choice, a single file standing for its series, gantry-tilt de-shearing of
// an analytic sphere (surface within 0.5 voxel in mm), non-uniform spacing resampling, cancel.
// METHOD §0. Ramp test: linear interpolation is exact on a linear field, up to int16 rounding
// (0.5).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "io/volume_loader.h"
#include "tests/io/io_test_helpers.h"

namespace focal::test {
namespace {

using io::loadVolume;

TEST(DicomSeries, ShuffledFileNamesLoadInPositionOrderWithGeometry) {
    TempDir dir;
    SeriesSpec s;
    // Oblique slices: rows along (cos 30, sin 30, 0), columns along (-sin 30, cos 30, 0).
    const double a = 30.0 * std::numbers::pi / 180.0;
    s.orientation = {std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0};
    writeSeries(dir.path(), s);
    const VolumePtr v = loadVolume(dir.path().string());
    ASSERT_EQ(v->dims(), ivec3(s.nx, s.ny, s.nz));
    EXPECT_EQ(v->info().modality, "CT");
    EXPECT_EQ(v->info().valueUnit, "HU");
    EXPECT_NEAR(v->spacingMm().x, s.spacingX, 1e-6);
    EXPECT_NEAR(v->spacingMm().y, s.spacingY, 1e-6);
    EXPECT_NEAR(v->spacingMm().z, s.sliceStepMm, 1e-6);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(v->geometry().originMm[i], s.origin[static_cast<std::size_t>(i)], 1e-6);
        EXPECT_NEAR(v->geometry().direction[0][i], s.orientation[static_cast<std::size_t>(i)],
                    1e-6);
        EXPECT_NEAR(v->geometry().direction[1][i], s.orientation[static_cast<std::size_t>(3 + i)],
                    1e-6);
    }
    EXPECT_NEAR(v->geometry().direction[2].z, 1.0, 1e-9);
    std::size_t wrong = 0;
    for (int k = 0; k < s.nz; ++k) {
        for (int j = 0; j < s.ny; ++j) {
            for (int i = 0; i < s.nx; ++i) {
                wrong += v->value(i, j, k) != static_cast<float>(s.stored(i, j, k));
            }
        }
    }
    EXPECT_EQ(wrong, 0u);
}

// The stored pixel values, read from the end of an uncompressed file (the pixel data element).
std::vector<std::int16_t> storedPixels(const std::string& file, std::size_t count) {
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    const auto size = static_cast<std::streamoff>(in.tellg());
    in.seekg(size - static_cast<std::streamoff>(count * 2));
    std::vector<std::int16_t> out(count);
    in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(count * 2));
    return out;
}

TEST(DicomSeries, RescaleSlopeTwoInterceptMinus1024IsAppliedExactlyOnce) {
    TempDir dir;
    SeriesSpec s;
    s.slope = 2.0;
    s.intercept = -1024.0;
    s.stored = [](int i, int j, int k) {
        return static_cast<std::int16_t>(i * 20 + j * 7 + k * 30);
    };
    const auto files = writeSeries(dir.path(), s);
    const VolumePtr v = loadVolume(dir.path().string());
    ASSERT_EQ(v->dims(), ivec3(s.nx, s.ny, s.nz));
    std::size_t wrong = 0;
    std::size_t differs = 0;
    const std::size_t n = static_cast<std::size_t>(s.nx * s.ny);
    for (int k = 0; k < s.nz; ++k) {
        const auto stored = storedPixels(files[static_cast<std::size_t>(k)], n);
        for (std::size_t p = 0; p < n; ++p) {
            const float hu = v->value(static_cast<int>(p % static_cast<std::size_t>(s.nx)),
                                      static_cast<int>(p / static_cast<std::size_t>(s.nx)), k);
            wrong += hu != 2.0f * stored[p] - 1024.0f;
            differs += hu != static_cast<float>(stored[p]);
        }
    }
    EXPECT_EQ(wrong, 0u);
    EXPECT_EQ(differs, n * static_cast<std::size_t>(s.nz));  // the tags were really in the files
}

TEST(DicomSeries, PixelPaddingValueBecomesAir) {
    TempDir dir;
    SeriesSpec s;
    s.stored = [](int i, int, int) { return static_cast<std::int16_t>(i < 3 ? -2000 : 40); };
    s.tweak = [](TestDicomSlice& d, int) {
        d.hasPadding = true;
        d.paddingValue = -2000;
    };
    writeSeries(dir.path(), s);
    const VolumePtr v = loadVolume(dir.path().string());
    EXPECT_EQ(v->value(0, 0, 0), -1024.0f);
    EXPECT_EQ(v->value(5, 3, 2), 40.0f);
    EXPECT_EQ(v->minValue(), -1024.0f);
    bool warned = false;
    for (const auto& w : v->info().warnings) {
        warned = warned || w.find("Pixel Padding") != std::string::npos;
    }
    EXPECT_TRUE(warned);
}

TEST(DicomSeries, MostSlicesChosenOthersListedAndSeriesUidPicks) {
    TempDir dir;
    SeriesSpec big;
    big.seriesUid = "1.2.3.100";
    big.prefix = "a";
    writeSeries(dir.path(), big);
    SeriesSpec small;
    small.seriesUid = "1.2.3.200";
    small.prefix = "b";
    small.nz = 4;
    small.nx = 10;
    writeSeries(dir.path(), small);
    const auto series = io::listDicomSeries(dir.path().string());
    ASSERT_EQ(series.size(), 2u);
    EXPECT_EQ(series[0].uid, "1.2.3.100");
    EXPECT_EQ(series[0].sliceCount, 8);
    EXPECT_EQ(series[1].sliceCount, 4);
    const VolumePtr v = loadVolume(dir.path().string());
    EXPECT_EQ(v->dims().z, 8);
    ASSERT_FALSE(v->info().warnings.empty());
    EXPECT_NE(v->info().warnings.front().find("1.2.3.200"), std::string::npos);
    io::LoadOptions pick;
    pick.seriesUid = "1.2.3.200";
    EXPECT_EQ(loadVolume(dir.path().string(), pick)->dims(), ivec3(10, 12, 4));
}

TEST(DicomSeries, ASingleFileStandsForItsSeries) {
    TempDir dir;
    SeriesSpec s;
    const auto files = writeSeries(dir.path(), s);
    const VolumePtr v = loadVolume(files[3]);
    EXPECT_EQ(v->dims(), ivec3(s.nx, s.ny, s.nz));
}

// A sphere sampled on a sheared grid (gantry tilt 20 deg, positions moving along z only, as on
// GE scanners): after de-shearing, the iso-surface lies on the analytic sphere within 0.5 voxel.
TEST(DicomSeries, GantryTiltIsDetectedAndDeShearedOntoTheTrueSurface) {
    TempDir dir;
    const double tilt = 20.0 * std::numbers::pi / 180.0;
    SeriesSpec s;
    s.nx = 48;
    s.ny = 48;
    s.nz = 16;
    s.spacingX = 1.0;
    s.spacingY = 1.0;
    s.orientation = {1, 0, 0, 0, std::cos(tilt), -std::sin(tilt)};
    s.origin = {-24.0, -24.0, -16.0};
    for (int k = 0; k < s.nz; ++k) {
        s.positions.push_back({s.origin[0], s.origin[1], s.origin[2] + 2.0 * k});
    }
    const dvec3 centre(0.0, 0.0, 0.0);
    const double radius = 10.0;
    const dvec3 r(1, 0, 0);
    const dvec3 c(0, std::cos(tilt), -std::sin(tilt));
    // Linear profile 100 HU/mm across the surface, clamped: its 0 crossing is the sphere.
    s.stored = [&](int i, int j, int k) {
        const dvec3 p = dvec3(s.positions[static_cast<std::size_t>(k)][0],
                              s.positions[static_cast<std::size_t>(k)][1],
                              s.positions[static_cast<std::size_t>(k)][2]) +
                        double(i) * r + double(j) * c;
        const double d = glm::length(p - centre) - radius;
        return static_cast<std::int16_t>(std::lround(std::clamp(-100.0 * d, -500.0, 500.0)));
    };
    writeSeries(dir.path(), s);
    const VolumePtr v = loadVolume(dir.path().string());
    bool warned = false;
    for (const auto& w : v->info().warnings) {
        warned = warned || w.find("gantry tilt 20") != std::string::npos;
    }
    EXPECT_TRUE(warned);
    // Walk every row along i; each sign change of the field is a surface point.
    int points = 0;
    double worstVoxels = 0.0;
    const ivec3 n = v->dims();
    for (int k = 0; k < n.z; ++k) {
        for (int j = 0; j < n.y; ++j) {
            for (int i = 0; i + 1 < n.x; ++i) {
                const double a = v->value(i, j, k);
                const double b = v->value(i + 1, j, k);
                if ((a > 0) == (b > 0) || std::abs(a) >= 500 || std::abs(b) >= 500) {
                    continue;
                }
                const double t = a / (a - b);
                const dvec3 p = v->worldFromIndex(dvec3(i + t, j, k));
                worstVoxels = std::max(
                    worstVoxels, std::abs(glm::length(p - centre) - radius) / v->minSpacingMm());
                ++points;
            }
        }
    }
    EXPECT_GT(points, 100);
    EXPECT_LE(worstVoxels, 0.5);
    RecordProperty("worst_surface_error_voxels", std::to_string(worstVoxels));
}

// Gaps 2, 2, 2, 4, 4, 4 mm: resampled at 2 mm; a field linear in z survives exactly (to rounding).
TEST(DicomSeries, NonUniformSpacingIsResampledAtTheSmallestRegularGap) {
    TempDir dir;
    SeriesSpec s;
    s.nz = 7;
    const double zs[7] = {0, 2, 4, 6, 10, 14, 18};
    for (int k = 0; k < s.nz; ++k) {
        s.positions.push_back({s.origin[0], s.origin[1], s.origin[2] + zs[k]});
    }
    s.stored = [&](int i, int, int k) { return static_cast<std::int16_t>(10 * zs[k] + i); };
    writeSeries(dir.path(), s);
    const VolumePtr v = loadVolume(dir.path().string());
    ASSERT_EQ(v->dims().z, 10);
    EXPECT_NEAR(v->spacingMm().z, 2.0, 1e-6);
    for (int k = 0; k < 10; ++k) {
        EXPECT_NEAR(v->value(3, 2, k), 10.0 * 2.0 * k + 3, 0.5) << "slice " << k;
    }
    bool warned = false;
    for (const auto& w : v->info().warnings) {
        warned = warned || (w.find("3 x 2 mm") != std::string::npos &&
                            w.find("3 x 4 mm") != std::string::npos &&
                            w.find("10 slices at 2 mm") != std::string::npos);
    }
    EXPECT_TRUE(warned);
}

TEST(DicomSeries, CancelMidwayThrowsCancelledAndCancelFirstStopsAtOnce) {
    TempDir dir;
    writeSeries(dir.path(), SeriesSpec{});
    for (const int stopAt : {1, 5, 12}) {
        int calls = 0;
        io::LoadOptions options;
        options.progress = [&](double, const std::string&) { return ++calls < stopAt; };
        EXPECT_THROW(loadVolume(dir.path().string(), options), Cancelled);
        EXPECT_EQ(calls, stopAt);
    }
}

}  // namespace
}  // namespace focal::test
