// ITK-based writers for io's tests (see the header). The only test code that includes ITK, so
// that the slow ITK headers are compiled once for the whole io test executable.
// METHOD §0; DICOM: UIDs kept as given (KeepOriginalUID), MONOCHROME2 set to silence GDCM.
#include "tests/io/itk_test_writers.h"

#include <itkGDCMImageIO.h>
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkMetaDataObject.h>
#include <itkRGBPixel.h>

#include <cstdio>
#include <stdexcept>

namespace focal::test {
namespace {

std::string joinNumbers(const double* v, int n) {
    std::string out;
    char buffer[64];
    for (int i = 0; i < n; ++i) {
        std::snprintf(buffer, sizeof buffer, "%.10g", v[i]);
        if (i > 0) {
            out += '\\';
        }
        out += buffer;
    }
    return out;
}

template <typename Pixel, unsigned Dim, typename Convert>
void writeTyped(const TestImage& t, const std::string& path, bool compress, Convert convert) {
    using Image = itk::Image<Pixel, Dim>;
    auto image = Image::New();
    typename Image::RegionType region;
    typename Image::SpacingType spacing;
    typename Image::PointType origin;
    typename Image::DirectionType direction;
    direction.SetIdentity();
    spacing.Fill(1.0);
    origin.Fill(0.0);
    for (unsigned a = 0; a < Dim; ++a) {
        region.SetSize(a, t.dims[a]);
        if (a < 3) {
            spacing[a] = t.spacing[a];
            origin[a] = t.origin[a];
            for (unsigned r = 0; r < 3 && r < Dim; ++r) {
                direction[r][a] = t.direction[r * 3 + a];
            }
        }
    }
    image->SetRegions(region);
    image->SetSpacing(spacing);
    image->SetOrigin(origin);
    image->SetDirection(direction);
    image->Allocate();
    Pixel* p = image->GetBufferPointer();
    for (std::size_t i = 0; i < t.values.size(); ++i) {
        p[i] = convert(t.values[i]);
    }
    auto writer = itk::ImageFileWriter<Image>::New();
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->SetUseCompression(compress);
    writer->Update();
}

template <unsigned Dim>
void writeDim(const TestImage& t, const std::string& path, bool compress) {
    switch (t.pixel) {
        case TestPixel::UInt8:
            writeTyped<std::uint8_t, Dim>(t, path, compress,
                                          [](double v) { return static_cast<std::uint8_t>(v); });
            break;
        case TestPixel::Int16:
            writeTyped<std::int16_t, Dim>(t, path, compress,
                                          [](double v) { return static_cast<std::int16_t>(v); });
            break;
        case TestPixel::Float32:
            writeTyped<float, Dim>(t, path, compress,
                                   [](double v) { return static_cast<float>(v); });
            break;
        case TestPixel::Float64:
            writeTyped<double, Dim>(t, path, compress, [](double v) { return v; });
            break;
        case TestPixel::Rgb8:
            writeTyped<itk::RGBPixel<std::uint8_t>, Dim>(t, path, compress, [](double v) {
                itk::RGBPixel<std::uint8_t> px;
                px.Fill(static_cast<std::uint8_t>(v));
                return px;
            });
            break;
    }
}

}  // namespace

void writeTestImage(const TestImage& image, const std::string& path, bool compress) {
    switch (image.dims.size()) {
        case 2:
            writeDim<2>(image, path, compress);
            break;
        case 3:
            writeDim<3>(image, path, compress);
            break;
        case 4:
            writeDim<4>(image, path, compress);
            break;
        default:
            throw std::invalid_argument("writeTestImage: 2, 3 or 4 dims");
    }
}

void writeTestDicomSlice(const TestDicomSlice& s, const std::string& path) {
    using Image = itk::Image<std::int16_t, 2>;
    auto image = Image::New();
    Image::RegionType region;
    region.SetSize(0, static_cast<itk::SizeValueType>(s.nx));
    region.SetSize(1, static_cast<itk::SizeValueType>(s.ny));
    image->SetRegions(region);
    Image::SpacingType spacing;
    spacing[0] = s.spacingX;
    spacing[1] = s.spacingY;
    image->SetSpacing(spacing);
    image->Allocate();
    std::copy(s.stored.begin(), s.stored.end(), image->GetBufferPointer());
    auto& dict = image->GetMetaDataDictionary();
    auto set = [&](const char* key, const std::string& value) {
        itk::EncapsulateMetaData<std::string>(dict, key, value);
    };
    set("0008|0016", "1.2.840.10008.5.1.4.1.1.2");
    set("0008|0060", s.modality);
    set("0008|0008", s.imageType);
    set("0020|000d", s.studyUid);
    set("0020|000e", s.seriesUid);
    set("0020|0013", std::to_string(s.instance));
    set("0028|0004", "MONOCHROME2");
    if (s.writePosition) {
        set("0020|0032", joinNumbers(s.position.data(), 3));
        set("0020|0037", joinNumbers(s.orientation.data(), 6));
    }
    const double ps[2] = {s.spacingY, s.spacingX};
    set("0028|0030", joinNumbers(ps, 2));
    set("0018|0050", joinNumbers(&s.sliceThickness, 1));
    set("0028|1053", joinNumbers(&s.rescaleSlope, 1));
    set("0028|1052", joinNumbers(&s.rescaleIntercept, 1));
    if (s.hasPadding) {
        set("0028|0120", std::to_string(s.paddingValue));
    }
    auto io = itk::GDCMImageIO::New();
    io->KeepOriginalUIDOn();
    auto writer = itk::ImageFileWriter<Image>::New();
    writer->SetImageIO(io);
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->Update();
}

}  // namespace focal::test
