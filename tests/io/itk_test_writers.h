// Test-only writers that produce input files with ITK (NRRD, NHDR, NIfTI, MetaImage, DICOM slices),
// so that io's readers are checked against an independent writer. No ITK type in this header.
// METHOD §0: geometry in LPS mm; DICOM stored values are written as given (rescale in the tags).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace focal::test {

enum class TestPixel { UInt8, Int16, Float32, Float64, Rgb8 };

// A raw image for the file writers: dims may be 2-D, 3-D or 4-D (dims.size()).
struct TestImage {
    std::vector<std::size_t> dims;
    std::array<double, 3> spacing{1.0, 1.0, 1.0};
    std::array<double, 3> origin{0.0, 0.0, 0.0};
    std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, columns are axes
    std::vector<double> values;  // one per voxel (RGB: grey replicated)
    TestPixel pixel = TestPixel::Int16;
};

// Writes with itk::ImageFileWriter, the format chosen from the extension.
void writeTestImage(const TestImage& image, const std::string& path, bool compress);

// One DICOM slice written with GDCMImageIO. Stored values go in as int16 with these tags.
struct TestDicomSlice {
    int nx = 16;
    int ny = 16;
    std::vector<std::int16_t> stored;  // nx * ny, row-major (x fastest)
    std::array<double, 3> position{0.0, 0.0, 0.0};
    std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
    double spacingX = 1.0;  // column spacing (between columns)
    double spacingY = 1.0;  // row spacing
    double sliceThickness = 1.0;
    double rescaleSlope = 1.0;
    double rescaleIntercept = 0.0;
    std::string seriesUid = "1.2.826.0.1.3680043.2.1125.1";
    std::string studyUid = "1.2.826.0.1.3680043.2.1125.2";
    std::string modality = "CT";
    std::string imageType = "ORIGINAL\\PRIMARY\\AXIAL";
    int instance = 1;
    bool writePosition = true;
    bool hasPadding = false;
    int paddingValue = 0;
};

void writeTestDicomSlice(const TestDicomSlice& slice, const std::string& path);

}  // namespace focal::test
