// Data tests (label data): every volume in ../shared/data loads with the dims, spacing and range
// its README gives; stent.nrrd fails with a clear message, stent.nhdr loads; the GE series reports
// its tilt (18.5 deg) and output grid. Skipped loudly when the data are absent. METHOD §0.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "io/volume_loader.h"
#include "tests/test_util.h"

namespace focal::test {
namespace {

bool anyWarningHas(const Volume& v, const std::string& text) {
    for (const auto& w : v.info().warnings) {
        if (w.find(text) != std::string::npos) {
            return true;
        }
    }
    return false;
}

TEST(RealData, LiverSeriesLoadsAs512x512x119InHu) {
    FOCAL_REQUIRE_DATA(data);
    const VolumePtr v = io::loadVolume((data / "liver_ct_3dircadb1_17").string());
    EXPECT_EQ(v->dims(), ivec3(512, 512, 119));
    EXPECT_NEAR(v->spacingMm().x, 0.743, 5e-4);
    EXPECT_NEAR(v->spacingMm().y, 0.743, 5e-4);
    EXPECT_NEAR(v->spacingMm().z, 1.6, 1e-4);
    EXPECT_EQ(v->voxelType(), VoxelType::Int16);
    EXPECT_EQ(v->minValue(), -1024.0f);
    EXPECT_EQ(v->maxValue(), 1023.0f);
    EXPECT_EQ(v->info().modality, "CT");
    EXPECT_TRUE(v->info().warnings.empty());
    // Slice 0 is inferior (ImagePositionPatient z = 0), slice 118 superior (z = 1.6 * 118).
    EXPECT_NEAR(v->worldFromIndex(dvec3(0, 0, 118)).z, 1.6 * 118, 1e-3);
}

TEST(RealData, GeGantryTiltSeriesIsDeShearedAndResampled) {
    FOCAL_REQUIRE_DATA(data);
    const VolumePtr v = io::loadVolume((data / "head_ct_ge_gantry_tilt").string());
    EXPECT_TRUE(anyWarningHas(*v, "gantry tilt 18.5 deg"));
    EXPECT_TRUE(anyWarningHas(*v, "13 x 4.002 mm, 1 x 1.081 mm, 13 x 6.999 mm"));
    EXPECT_TRUE(anyWarningHas(*v, "resampled onto 37 slices at 4.002 mm"));
    EXPECT_TRUE(anyWarningHas(*v, "Pixel Padding Value"));
    // The output grid it reports: 512 columns, rows widened to hold the shifted slices.
    EXPECT_EQ(v->dims(), ivec3(512, 611, 37));
    EXPECT_NEAR(v->spacingMm().x, 0.488281, 1e-5);
    EXPECT_NEAR(v->spacingMm().z, 4.002, 1e-3);
    // README range -1500 .. 2121: the -1500 padding becomes air (-1024); interpolation lowers the
    // max.
    EXPECT_EQ(v->minValue(), -1024.0f);
    EXPECT_LE(v->maxValue(), 2121.0f);
    EXPECT_GE(v->maxValue(), 2000.0f);
    io::LoadOptions strict;
    strict.strict = true;
    EXPECT_THROW(io::loadVolume((data / "head_ct_ge_gantry_tilt").string(), strict), io::IoError);
}

TEST(RealData, StentNrrdFailsClearlyAndStentNhdrLoads) {
    FOCAL_REQUIRE_DATA(data);
    const std::string nrrd = (data / "stent_abdominal_aorta" / "stent.nrrd").string();
    try {
        io::loadVolume(nrrd);
        FAIL() << "stent.nrrd should be refused";
    } catch (const io::IoError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("stent.nrrd"), std::string::npos) << m;
        EXPECT_NE(m.find("'space directions' but no 'space'"), std::string::npos) << m;
    }
    const VolumePtr v = io::loadVolume((data / "stent_abdominal_aorta" / "stent.nhdr").string());
    EXPECT_EQ(v->dims(), ivec3(128, 128, 256));
    EXPECT_EQ(v->spacingMm(), dvec3(1.0));
    EXPECT_EQ(v->voxelType(), VoxelType::Float32);
    EXPECT_EQ(v->minValue(), 0.0f);
    EXPECT_EQ(v->maxValue(), 1.0f);
}

TEST(RealData, EngineNiftiLoadsWithItsLpsFrame) {
    FOCAL_REQUIRE_DATA(data);
    const VolumePtr v = io::loadVolume((data / "engine_ct" / "engine.nii.gz").string());
    EXPECT_EQ(v->dims(), ivec3(256, 256, 128));
    EXPECT_EQ(v->spacingMm(), dvec3(1.0));
    EXPECT_EQ(v->minValue(), 0.0f);
    EXPECT_EQ(v->maxValue(), 255.0f);
    EXPECT_NEAR(v->geometry().direction[0].x, -1.0, 1e-9);
    EXPECT_NEAR(v->geometry().direction[1].y, -1.0, 1e-9);
    EXPECT_NEAR(v->geometry().direction[2].z, 1.0, 1e-9);
    EXPECT_NEAR(v->geometry().originMm.x, 127.0, 1e-4);
}

TEST(RealData, LiverSingleFileLoadsItsSeriesAndListingFindsOneSeries) {
    FOCAL_REQUIRE_DATA(data);
    const auto series = io::listDicomSeries((data / "liver_ct_3dircadb1_17").string());
    ASSERT_EQ(series.size(), 1u);
    EXPECT_EQ(series[0].sliceCount, 119);
    EXPECT_EQ(series[0].modality, "CT");
    const VolumePtr v = io::loadVolume((data / "liver_ct_3dircadb1_17" / "image_57").string());
    EXPECT_EQ(v->dims(), ivec3(512, 512, 119));
}

TEST(RealData, LiverLoadCancelsAtTheFirstCallbackAndMidway) {
    FOCAL_REQUIRE_DATA(data);
    for (const int stopAt : {1, 60, 150}) {
        int calls = 0;
        io::LoadOptions options;
        options.progress = [&](double, const std::string&) { return ++calls < stopAt; };
        const auto start = std::chrono::steady_clock::now();
        EXPECT_THROW(io::loadVolume((data / "liver_ct_3dircadb1_17").string(), options), Cancelled);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        EXPECT_EQ(calls, stopAt);
        RecordProperty("cancel_at_" + std::to_string(stopAt) + "_ms", std::to_string(ms));
        std::printf("cancel at callback %d: Cancelled after %.1f ms\n", stopAt, ms);
    }
}

}  // namespace
}  // namespace focal::test
