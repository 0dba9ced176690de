// Single-file volumes through ITK's ImageIO (NRRD, detached NHDR, NIfTI, MetaImage): header first,
// our own checks (dims, pixel type, spacing, memory) before any allocation, then one Read into our
// buffer; and writeNrrd. METHOD §0 (LPS mm). Choices (docs/IO.md): 2-D and 4-D (beyond size-1 axes)
// refused; spacing must be finite and > 0 in the header text itself (ITK silently repairs some).
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkImageIOFactory.h>
#include <itkMetaDataObject.h>
#include <itkNrrdImageIO.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/loader_internal.h"
#include "io/reader_messages.h"

namespace focal::io {
namespace detail {
namespace {

namespace fs = std::filesystem;
using Component = itk::IOComponentEnum;

std::string lowerCase(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    return s;
}

std::string itkMessage(const itk::ExceptionObject& e) {
    std::string m = e.GetDescription();
    std::replace(m.begin(), m.end(), '\n', ' ');
    while (!m.empty() && m.back() == ' ') {
        m.pop_back();
    }
    return m;
}

// Checks the spacing fields of a NRRD / NHDR / MetaImage header as written: ITK replaces a zero
// or NaN spacing by 1 in some readers, which would hide a broken file.
void checkHeaderSpacing(const std::string& path) {
    const std::string l = lowerCase(path);
    const bool nrrd = l.ends_with(".nrrd") || l.ends_with(".nhdr");
    const bool meta = l.ends_with(".mha") || l.ends_with(".mhd");
    if (!nrrd && !meta) {
        return;
    }
    std::ifstream in(path, std::ios::binary);
    std::string line;
    int lines = 0;
    auto refuse = [&](const std::string& field, const std::string& value) {
        throw IoError(path, "invalid spacing in header field '" + field + "': " + value +
                                " (spacing must be finite and > 0 mm)");
    };
    while (std::getline(in, line) && ++lines < 200) {
        if (!line.empty() && line.back() == '\r') {
            line.pop_back();
        }
        if (nrrd && line.empty()) {
            break;  // end of the NRRD header
        }
        const std::string ll = lowerCase(line);
        if (nrrd && ll.rfind("spacings:", 0) == 0) {
            std::stringstream ss(line.substr(9));
            std::string item;
            while (ss >> item) {
                if (lowerCase(item) == "nan") {
                    refuse("spacings", line.substr(9));
                }
                const double v = std::strtod(item.c_str(), nullptr);
                if (!(v > 0.0) || !std::isfinite(v)) {
                    refuse("spacings", line.substr(9));
                }
            }
        } else if (nrrd && ll.rfind("space directions:", 0) == 0) {
            const std::string rest = line.substr(17);
            std::size_t pos = 0;
            while ((pos = rest.find('(', pos)) != std::string::npos) {
                const std::size_t end = rest.find(')', pos);
                if (end == std::string::npos) {
                    break;
                }
                std::string vec = rest.substr(pos + 1, end - pos - 1);
                std::replace(vec.begin(), vec.end(), ',', ' ');
                std::stringstream ss(vec);
                double norm2 = 0.0;
                std::string item;
                while (ss >> item) {
                    const double v = lowerCase(item) == "nan" ? std::nan("")
                                                              : std::strtod(item.c_str(), nullptr);
                    norm2 += v * v;
                }
                if (!(norm2 > 0.0) || !std::isfinite(norm2)) {
                    refuse("space directions", rest);
                }
                pos = end + 1;
            }
        } else if (meta && ll.rfind("elementspacing", 0) == 0) {
            const std::size_t eq = line.find('=');
            std::stringstream ss(line.substr(eq == std::string::npos ? line.size() : eq + 1));
            std::string item;
            while (ss >> item) {
                const double v =
                    lowerCase(item) == "nan" ? std::nan("") : std::strtod(item.c_str(), nullptr);
                if (!(v > 0.0) || !std::isfinite(v)) {
                    refuse("ElementSpacing", line.substr(eq + 1));
                }
            }
        } else if (meta && ll.rfind("elementdatafile", 0) == 0) {
            break;  // the data follow
        }
    }
}

std::string formatName(const std::string& path) {
    const std::string l = lowerCase(path);
    if (l.ends_with(".nrrd"))
        return "NRRD";
    if (l.ends_with(".nhdr"))
        return "NRRD (detached header)";
    if (l.ends_with(".nii") || l.ends_with(".nii.gz"))
        return "NIfTI";
    return "MetaImage";
}

// ITK reads a truncated .nii.gz or raw MetaImage without error (measured: the rest stays zero), so
// the bytes behind the header are counted here. NRRD is left to teem, which reports truncation.
void checkPayload(const std::string& path, std::uint64_t requiredBytes) {
    const std::string l = lowerCase(path);
    auto refuse = [&](std::uint64_t have) {
        throw IoError(path, "voxel data truncated: " + std::to_string(have) +
                                " bytes of voxel data in the file, the header needs " +
                                std::to_string(requiredBytes));
    };
    if (l.ends_with(".nii") || l.ends_with(".nii.gz")) {
        gzFile gz = gzopen(path.c_str(), "rb");
        if (gz == nullptr) {
            throw IoError(path, "cannot open to check its voxel data");
        }
        std::vector<unsigned char> buffer(1u << 18);
        std::uint64_t total = 0;
        std::uint64_t voxOffset = 352;
        int got = 0;
        bool first = true;
        while ((got = gzread(gz, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0) {
            if (first && got >= 348) {
                std::int32_t sizeofHdr = 0;
                std::memcpy(&sizeofHdr, buffer.data(), 4);
                if (sizeofHdr == 348) {
                    float offset = 0.0f;
                    std::memcpy(&offset, buffer.data() + 108, 4);
                    voxOffset = offset >= 348.0f ? static_cast<std::uint64_t>(offset) : 352u;
                } else if (sizeofHdr == 540 && got >= 176) {
                    std::int64_t offset = 0;
                    std::memcpy(&offset, buffer.data() + 168, 8);
                    voxOffset = offset >= 540 ? static_cast<std::uint64_t>(offset) : 544u;
                }
            }
            first = false;
            total += static_cast<std::uint64_t>(got);
        }
        int err = Z_OK;
        const char* message = gzerror(gz, &err);
        const std::string zlibMessage = message != nullptr ? message : "";
        gzclose(gz);
        if (got < 0 || (err != Z_OK && err != Z_STREAM_END)) {
            throw IoError(path, "compressed data truncated or corrupt (zlib: " + zlibMessage + ")");
        }
        if (total < voxOffset + requiredBytes) {
            refuse(total > voxOffset ? total - voxOffset : 0);
        }
        return;
    }
    if (!l.ends_with(".mha") && !l.ends_with(".mhd")) {
        return;
    }
    std::ifstream in(path, std::ios::binary);
    std::string line;
    bool compressed = false;
    while (std::getline(in, line)) {
        const std::string ll = lowerCase(line);
        if (ll.rfind("compresseddata", 0) == 0 && ll.find("true") != std::string::npos) {
            compressed = true;
        }
        if (ll.rfind("elementdatafile", 0) != 0) {
            continue;
        }
        if (compressed) {
            return;  // MetaIO inflates and checks compressed data itself
        }
        std::string value =
            line.substr(line.find('=') == std::string::npos ? line.size() : line.find('=') + 1);
        value.erase(0, value.find_first_not_of(" \t"));
        while (!value.empty() && (value.back() == '\r' || value.back() == ' ')) {
            value.pop_back();
        }
        std::uint64_t have = 0;
        if (lowerCase(value) == "local") {
            const auto start = static_cast<std::uint64_t>(in.tellg());
            have = fs::file_size(path) - std::min<std::uint64_t>(start, fs::file_size(path));
        } else if (value.find(' ') == std::string::npos && lowerCase(value) != "list") {
            std::error_code ec;
            const auto size = fs::file_size(fs::path(path).parent_path() / value, ec);
            if (ec) {
                throw IoError(path,
                              "its data file '" + value + "' cannot be read: " + ec.message());
            }
            have = size;
        } else {
            return;  // file lists and patterns: MetaIO checks each file
        }
        if (have < requiredBytes) {
            refuse(have);
        }
        return;
    }
}

template <typename T>
std::vector<T> readAll(itk::ImageIOBase* io, std::size_t count) {
    std::vector<T> buffer(count);
    io->Read(buffer.data());
    return buffer;
}

template <typename T>
void storeInteger(std::vector<T> buffer, Decoded& d) {
    const auto [lo, hi] = std::minmax_element(buffer.begin(), buffer.end());
    if (buffer.empty() ||
        (static_cast<double>(*lo) >= -32768.0 && static_cast<double>(*hi) <= 32767.0)) {
        d.i16.resize(buffer.size());
        std::transform(buffer.begin(), buffer.end(), d.i16.begin(),
                       [](T v) { return static_cast<std::int16_t>(v); });
    } else {
        d.f32.resize(buffer.size());
        std::transform(buffer.begin(), buffer.end(), d.f32.begin(),
                       [](T v) { return static_cast<float>(v); });
    }
}

}  // namespace

VolumePtr loadItkFile(const std::string& path, const LoadOptions& options) {
    reportProgress(options.progress, 0.0, "reading header");
    checkHeaderSpacing(path);
    itk::ImageIOBase::Pointer io = itk::ImageIOFactory::CreateImageIO(
        path.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
    if (!io) {
        throw IoError(path,
                      "not a valid " + formatName(path) +
                          " file: no ITK reader accepts it (wrong magic bytes or corrupt header)");
    }
    io->SetFileName(path);
    try {
        io->ReadImageInformation();
    } catch (const itk::ExceptionObject& e) {
        const std::string m = itkMessage(e);
        if (m.find("valid space dimension") != std::string::npos) {
            throw IoError(path,
                          "NRRD header rejected by ITK: it has 'space directions' but no 'space' "
                          "or 'space dimension' field, so the directions cannot be interpreted "
                          "(add 'space: left-posterior-superior' or use a detached .nhdr); ITK "
                          "says: " +
                              m);
        }
        throw IoError(path, "header rejected by ITK (" + formatName(path) + "): " + m);
    }
    const unsigned nd = io->GetNumberOfDimensions();
    std::vector<std::uint64_t> size(nd);
    std::string sizeText;
    for (unsigned a = 0; a < nd; ++a) {
        size[a] = io->GetDimensions(a);
        sizeText += (a ? " x " : "") + std::to_string(size[a]);
    }
    if (nd < 3 || size[2] <= 1) {
        throw IoError(path, "2-D image (" + sizeText + "), not a volume: need at least 2 slices");
    }
    for (unsigned a = 3; a < nd; ++a) {
        if (size[a] != 1) {
            throw IoError(path,
                          std::to_string(nd) + "-D image (" + sizeText +
                              "): a time series or multi-volume file, not a single 3-D volume");
        }
    }
    if (io->GetNumberOfComponents() != 1) {
        throw IoError(path,
                      "unsupported pixel type: " + std::to_string(io->GetNumberOfComponents()) +
                          " components per voxel (" +
                          itk::ImageIOBase::GetPixelTypeAsString(io->GetPixelType()) +
                          "); only scalar volumes load");
    }
    const Component component = io->GetComponentType();
    Decoded d;
    for (unsigned a = 0; a < 3; ++a) {
        const double s = io->GetSpacing(a);
        if (!(s > 0.0) || !std::isfinite(s)) {
            throw IoError(path, "invalid spacing " + num(s) + " mm on axis " + std::to_string(a) +
                                    " (spacing must be finite and > 0)");
        }
        d.geometry.spacingMm[static_cast<int>(a)] = s;
        d.geometry.originMm[static_cast<int>(a)] = io->GetOrigin(a);
        const std::vector<double> axis = io->GetDirection(a);
        for (unsigned r = 0; r < 3 && r < axis.size(); ++r) {
            d.geometry.direction[static_cast<int>(a)][static_cast<int>(r)] = axis[r];
        }
    }
    const double det = glm::determinant(d.geometry.direction);
    if (!std::isfinite(det) || std::abs(std::abs(det) - 1.0) > 1e-3) {
        throw IoError(path, "direction matrix is not orthonormal (determinant " + num(det) + ")");
    }
    d.geometry.dims =
        ivec3(static_cast<int>(size[0]), static_cast<int>(size[1]), static_cast<int>(size[2]));
    const std::size_t componentBytes = io->GetComponentSize();
    checkAllocation(path, size[0], size[1], size[2], componentBytes + 4);
    const std::size_t count = static_cast<std::size_t>(size[0] * size[1] * size[2]);
    checkPayload(path, static_cast<std::uint64_t>(count) * componentBytes);
    itk::ImageIORegion region(nd);
    for (unsigned a = 0; a < nd; ++a) {
        region.SetIndex(a, 0);
        region.SetSize(a, static_cast<itk::SizeValueType>(size[a]));
    }
    io->SetIORegion(region);
    reportProgress(options.progress, 0.05, "reading voxels");
    try {
        switch (component) {
            case Component::SHORT:
                d.i16 = readAll<std::int16_t>(io, count);
                break;
            case Component::UCHAR:
                storeInteger(readAll<std::uint8_t>(io, count), d);
                break;
            case Component::CHAR:
                storeInteger(readAll<std::int8_t>(io, count), d);
                break;
            case Component::USHORT:
                storeInteger(readAll<std::uint16_t>(io, count), d);
                break;
            case Component::UINT:
                storeInteger(readAll<std::uint32_t>(io, count), d);
                break;
            case Component::INT:
                storeInteger(readAll<std::int32_t>(io, count), d);
                break;
            case Component::ULONG:
                storeInteger(readAll<unsigned long>(io, count), d);
                break;
            case Component::LONG:
                storeInteger(readAll<long>(io, count), d);
                break;
            case Component::ULONGLONG:
                storeInteger(readAll<unsigned long long>(io, count), d);
                break;
            case Component::LONGLONG:
                storeInteger(readAll<long long>(io, count), d);
                break;
            case Component::FLOAT:
                d.f32 = readAll<float>(io, count);
                break;
            case Component::DOUBLE: {
                const std::vector<double> buffer = readAll<double>(io, count);
                d.f32.resize(count);
                std::transform(buffer.begin(), buffer.end(), d.f32.begin(),
                               [](double v) { return static_cast<float>(v); });
                break;
            }
            default:
                throw IoError(path, "unsupported pixel type " +
                                        itk::ImageIOBase::GetComponentTypeAsString(component));
        }
    } catch (const itk::ExceptionObject& e) {
        throw IoError(path, "voxel data truncated or corrupt, cannot read them: " + itkMessage(e));
    }
    reportProgress(options.progress, 0.9, "reading voxels");
    const auto& dict = io->GetMetaDataDictionary();
    std::string modality;
    std::string unit;
    itk::ExposeMetaData<std::string>(dict, "focal_modality", modality);
    itk::ExposeMetaData<std::string>(dict, "focal_value_unit", unit);
    d.info.modality = modality;
    d.info.valueUnit = unit;
    d.info.description = formatName(path) + " " + fs::path(path).filename().string() + " (" +
                         itk::ImageIOBase::GetComponentTypeAsString(component) + ")";
    VolumePtr v = finish(path, std::move(d), options);
    reportProgress(options.progress, 1.0, "reading voxels");
    return v;
}

}  // namespace detail

namespace {

template <typename T>
void writeAs(const Volume& volume, const std::vector<T>& voxels, const std::string& path) {
    using Image = itk::Image<T, 3>;
    auto image = Image::New();
    typename Image::RegionType region;
    typename Image::SpacingType spacing;
    typename Image::PointType origin;
    typename Image::DirectionType direction;
    const VolumeGeometry& g = volume.geometry();
    for (unsigned a = 0; a < 3; ++a) {
        region.SetSize(a, static_cast<itk::SizeValueType>(g.dims[static_cast<int>(a)]));
        spacing[a] = g.spacingMm[static_cast<int>(a)];
        origin[a] = g.originMm[static_cast<int>(a)];
        for (unsigned r = 0; r < 3; ++r) {
            direction[r][a] = g.direction[static_cast<int>(a)][static_cast<int>(r)];
        }
    }
    image->SetRegions(region);
    image->SetSpacing(spacing);
    image->SetOrigin(origin);
    image->SetDirection(direction);
    image->Allocate();
    std::copy(voxels.begin(), voxels.end(), image->GetBufferPointer());
    auto& dict = image->GetMetaDataDictionary();
    if (!volume.info().modality.empty()) {
        itk::EncapsulateMetaData<std::string>(dict, "focal_modality", volume.info().modality);
    }
    itk::EncapsulateMetaData<std::string>(dict, "focal_value_unit", volume.info().valueUnit);
    auto writer = itk::ImageFileWriter<Image>::New();
    writer->SetImageIO(itk::NrrdImageIO::New());
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->UseCompressionOn();
    writer->Update();
}

}  // namespace

void writeNrrd(const Volume& volume, const std::string& path) {
    const std::string l = detail::lowerCase(path);
    if (!l.ends_with(".nrrd") && !l.ends_with(".nhdr")) {
        throw IoError(path, "output must be a .nrrd (or .nhdr) file");
    }
    // io never prints: what ITK would print while writing is captured and dropped.
    detail::ReaderMessageCapture quiet;
    try {
        if (volume.voxelType() == VoxelType::Int16) {
            writeAs(volume, volume.int16Voxels(), path);
        } else {
            writeAs(volume, volume.floatVoxels(), path);
        }
    } catch (const itk::ExceptionObject& e) {
        throw IoError(path, "cannot write NRRD: " + detail::itkMessage(e));
    }
}

}  // namespace focal::io
