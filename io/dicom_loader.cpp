// DICOM folders and files through ITK's GDCMImageIO, one slice at a time: series grouping and
// choice, ordering by position along the slice normal, rescale (applied once, by GDCM), padding ->
// air, pixel-data length check, gantry-tilt de-shearing and non-uniform spacing resampling.
// METHOD §0 (LPS mm, worldFromIndex). Choices (docs/IO.md): tilt when an in-plane slice offset
// exceeds 0.05 pixel; gap groups equal within max(0.01 mm, 1 %); output slice spacing = the
// smallest gap that repeats; bilinear in-plane shift + linear between slices; integer sources round
// to int16.
#include <itkGDCMImageIO.h>
#include <itkMetaDataObject.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "io/loader_internal.h"
#include "io/reader_messages.h"

namespace focal::io {
namespace detail {
namespace {

namespace fs = std::filesystem;
using Component = itk::IOComponentEnum;
constexpr double kPi = 3.14159265358979323846;

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) {
        s.pop_back();
    }
    std::size_t b = 0;
    while (b < s.size() && s[b] == ' ') {
        ++b;
    }
    return s.substr(b);
}

std::string tagValue(const itk::MetaDataDictionary& dict, const char* key) {
    std::string value;
    if (!itk::ExposeMetaData<std::string>(dict, key, value)) {
        return {};
    }
    return trim(value);
}

std::vector<double> parseNumbers(const std::string& text) {
    std::vector<double> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, '\\')) {
        char* end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (end == item.c_str()) {
            return {};
        }
        out.push_back(v);
    }
    return out;
}

bool isIntegerComponent(Component c) {
    switch (c) {
        case Component::UCHAR:
        case Component::CHAR:
        case Component::USHORT:
        case Component::SHORT:
        case Component::UINT:
        case Component::INT:
        case Component::ULONG:
        case Component::LONG:
        case Component::ULONGLONG:
        case Component::LONGLONG:
            return true;
        default:
            return false;
    }
}

struct Slice {
    std::string file;
    itk::GDCMImageIO::Pointer io;
    std::string seriesUid;
    std::string modality;
    std::string seriesDescription;
    std::string imageType;
    bool hasPosition = false;
    bool hasOrientation = false;
    dvec3 position{0.0};
    dvec3 row{1.0, 0.0, 0.0};
    dvec3 col{0.0, 1.0, 0.0};
    int nx = 0;
    int ny = 0;
    int frames = 1;
    int dimensions = 2;
    double sx = 1.0;
    double sy = 1.0;
    std::uint64_t pixelBytes = 0;  // rows * cols * frames * samples * bitsAllocated / 8
    unsigned components = 1;
    Component component = Component::UNKNOWNCOMPONENTTYPE;
    bool hasPadding = false;
    double paddingLo = 0.0;  // rescaled
    double paddingHi = 0.0;
    double windowCenter = 0.0;
    double windowWidth = 0.0;
    int instance = 0;
    double along = 0.0;  // position along the slice normal, mm
};

// Parses one file's header; returns false for files that are not DICOM images.
bool readSliceHeader(const std::string& file, Slice& s) {
    s.file = file;
    const bool preamble = looksLikeDicomFile(file);
    if (preamble) {
        checkDicomFileStructure(file);
    } else if (!looksLikeRawDicom(file)) {
        return false;  // never hand arbitrary bytes to GDCM: some inputs trip its assertions
    }
    s.io = itk::GDCMImageIO::New();
    s.io->SetFileName(file);
    try {
        s.io->ReadImageInformation();
    } catch (const itk::ExceptionObject&) {
        if (preamble) {
            throw IoError(file,
                          "has a DICOM preamble but its header cannot be parsed (truncated or "
                          "corrupt)");
        }
        return false;
    }
    const auto& dict = s.io->GetMetaDataDictionary();
    s.seriesUid = tagValue(dict, "0020|000e");
    s.modality = tagValue(dict, "0008|0060");
    s.seriesDescription = tagValue(dict, "0008|103e").substr(0, 64);
    s.imageType = tagValue(dict, "0008|0008");
    const auto ipp = parseNumbers(tagValue(dict, "0020|0032"));
    if (ipp.size() == 3) {
        s.hasPosition = true;
        s.position = dvec3(ipp[0], ipp[1], ipp[2]);
    }
    const auto iop = parseNumbers(tagValue(dict, "0020|0037"));
    if (iop.size() == 6) {
        s.hasOrientation = true;
        s.row = dvec3(iop[0], iop[1], iop[2]);
        s.col = dvec3(iop[3], iop[4], iop[5]);
    }
    s.dimensions = static_cast<int>(s.io->GetNumberOfDimensions());
    s.nx = static_cast<int>(s.io->GetDimensions(0));
    s.ny = static_cast<int>(s.io->GetDimensions(1));
    s.frames = s.dimensions > 2 ? static_cast<int>(s.io->GetDimensions(2)) : 1;
    s.sx = s.io->GetSpacing(0);
    s.sy = s.io->GetSpacing(1);
    s.components = s.io->GetNumberOfComponents();
    s.component = s.io->GetComponentType();
    const auto bits = parseNumbers(tagValue(dict, "0028|0100"));
    const auto samples = parseNumbers(tagValue(dict, "0028|0002"));
    const double bytesPerSample = bits.empty() ? 2.0 : std::ceil(bits[0] / 8.0);
    s.pixelBytes = static_cast<std::uint64_t>(s.nx) * static_cast<std::uint64_t>(s.ny) *
                   static_cast<std::uint64_t>(s.frames) *
                   static_cast<std::uint64_t>(samples.empty() ? 1.0 : samples[0]) *
                   static_cast<std::uint64_t>(bytesPerSample);
    const auto padding = parseNumbers(tagValue(dict, "0028|0120"));
    if (padding.size() == 1) {
        const double slope = s.io->GetRescaleSlope();
        const double intercept = s.io->GetRescaleIntercept();
        s.hasPadding = true;
        s.paddingLo = padding[0] * slope + intercept;
        s.paddingHi = s.paddingLo;
        const auto limit = parseNumbers(tagValue(dict, "0028|0121"));
        if (limit.size() == 1) {
            const double hi = limit[0] * slope + intercept;
            s.paddingLo = std::min(s.paddingLo, hi);
            s.paddingHi = std::max(s.paddingHi, hi);
        }
    }
    const auto wc = parseNumbers(tagValue(dict, "0028|1050"));
    const auto ww = parseNumbers(tagValue(dict, "0028|1051"));
    if (!wc.empty() && !ww.empty()) {
        s.windowCenter = wc[0];
        s.windowWidth = ww[0];
    }
    const auto instance = parseNumbers(tagValue(dict, "0020|0013"));
    s.instance = instance.empty() ? 0 : static_cast<int>(instance[0]);
    return true;
}

struct Scan {
    std::map<std::string, std::vector<Slice>> series;
    int skipped = 0;
    int entries = 0;
};

Scan scanFolder(const std::string& dir, const ProgressCallback& progress, double progressEnd) {
    Scan scan;
    std::vector<std::string> files;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        ++scan.entries;
        std::error_code ec2;
        // Only regular files: a FIFO or device in a DICOM folder would block or never end.
        if (entry.is_regular_file(ec2)) {
            files.push_back(entry.path().string());
        } else {
            ++scan.skipped;
        }
    }
    if (ec) {
        throw IoError(dir, "cannot list folder: " + ec.message());
    }
    if (scan.entries == 0) {
        throw IoError(dir, "folder is empty: no DICOM files to load");
    }
    std::sort(files.begin(), files.end());
    for (std::size_t f = 0; f < files.size(); ++f) {
        reportProgress(progress,
                       progressEnd * static_cast<double>(f) / static_cast<double>(files.size()),
                       "reading DICOM headers");
        checkReadable(files[f]);
        if (isDicomDirectory(files[f])) {
            ++scan.skipped;  // a DICOMDIR index, not an image
            continue;
        }
        Slice s;
        if (!readSliceHeader(files[f], s)) {
            ++scan.skipped;
            continue;
        }
        scan.series[s.seriesUid].push_back(std::move(s));
    }
    if (scan.series.empty()) {
        throw IoError(dir, "no DICOM images in folder (" + std::to_string(scan.entries) +
                               " entries, none readable as DICOM)");
    }
    return scan;
}

std::vector<SeriesInfo> summarize(const Scan& scan) {
    std::vector<SeriesInfo> out;
    for (const auto& [uid, slices] : scan.series) {
        SeriesInfo info;
        info.uid = uid;
        info.modality = slices.front().modality;
        info.sliceCount = static_cast<int>(slices.size());
        info.description = (info.modality.empty() ? std::string("?") : info.modality) + " '" +
                           slices.front().seriesDescription + "', " +
                           std::to_string(slices.size()) + " slices";
        out.push_back(info);
    }
    std::stable_sort(out.begin(), out.end(), [](const SeriesInfo& a, const SeriesInfo& b) {
        return a.sliceCount > b.sliceCount;
    });
    return out;
}

// Buffers reused from slice to slice: fresh ones would be zero-filled and page-faulted every time.
struct Scratch {
    std::vector<unsigned char> raw;
    std::vector<float> out;
};

// Decodes one slice (GDCM applies rescale slope/intercept; we never apply it again) to float.
std::vector<float>& decodeSlice(Slice& s, Scratch& scratch) {
    std::string problem;
    if (!checkDicomPixelDataLength(s.file, s.pixelBytes, problem)) {
        throw IoError(s.file, problem);
    }
    const std::size_t count = static_cast<std::size_t>(s.nx) * static_cast<std::size_t>(s.ny) *
                              static_cast<std::size_t>(s.frames);
    itk::ImageIORegion region(static_cast<unsigned>(s.dimensions));
    for (int a = 0; a < s.dimensions; ++a) {
        region.SetIndex(static_cast<unsigned>(a), 0);
        region.SetSize(static_cast<unsigned>(a), s.io->GetDimensions(static_cast<unsigned>(a)));
    }
    s.io->SetIORegion(region);
    scratch.out.resize(count);
    auto readAs = [&](auto tag) {
        using T = decltype(tag);
        scratch.raw.resize(count * sizeof(T));
        s.io->Read(scratch.raw.data());
        const T* in = reinterpret_cast<const T*>(scratch.raw.data());
        for (std::size_t i = 0; i < count; ++i) {
            scratch.out[i] = static_cast<float>(in[i]);
        }
    };
    try {
        switch (s.component) {
            case Component::UCHAR:
                readAs(std::uint8_t{});
                break;
            case Component::CHAR:
                readAs(std::int8_t{});
                break;
            case Component::USHORT:
                readAs(std::uint16_t{});
                break;
            case Component::SHORT:
                readAs(std::int16_t{});
                break;
            case Component::UINT:
                readAs(std::uint32_t{});
                break;
            case Component::INT:
                readAs(std::int32_t{});
                break;
            case Component::ULONG:
                readAs(static_cast<unsigned long>(0));
                break;
            case Component::LONG:
                readAs(0L);
                break;
            case Component::ULONGLONG:
                readAs(0ULL);
                break;
            case Component::LONGLONG:
                readAs(0LL);
                break;
            case Component::FLOAT:
                s.io->Read(scratch.out.data());
                break;
            case Component::DOUBLE:
                readAs(0.0);
                break;
            default:
                throw IoError(s.file, "unsupported pixel type " +
                                          itk::ImageIOBase::GetComponentTypeAsString(s.component));
        }
    } catch (const itk::ExceptionObject& e) {
        throw IoError(s.file, std::string("cannot decode pixel data (corrupt or truncated): ") +
                                  e.GetDescription());
    }
    s.io = nullptr;  // release the header dictionary as soon as the slice is decoded
    return scratch.out;
}

// int16 while every value fits exactly, float from the first one that does not.
class Sink {
public:
    explicit Sink(std::size_t count) : m_i16(count) {}
    void put(std::size_t at, float v) {
        if (!m_float) {
            if (v == std::nearbyint(v) && v >= -32768.0f && v <= 32767.0f) {
                m_i16[at] = static_cast<std::int16_t>(v);
                return;
            }
            m_f32.assign(m_i16.begin(), m_i16.end());
            std::vector<std::int16_t>().swap(m_i16);
            m_float = true;
        }
        m_f32[at] = v;
    }
    void moveInto(Decoded& d) {
        d.i16 = std::move(m_i16);
        d.f32 = std::move(m_f32);
    }

private:
    bool m_float = false;
    std::vector<std::int16_t> m_i16;
    std::vector<float> m_f32;
};

struct GapGroup {
    double gapMm;
    int count;
};

VolumePtr assemble(const std::string& path, std::vector<Slice>& slices, const std::string& others,
                   int skipped, const LoadOptions& options) {
    const Slice& first = slices.front();
    // Structural checks on the whole series before decoding anything.
    for (const Slice& s : slices) {
        if (s.components != 1) {
            throw IoError(s.file, "unsupported pixel type: " + std::to_string(s.components) +
                                      " samples per pixel (colour); only greyscale volumes load");
        }
        if (s.imageType.find("LOCALIZER") != std::string::npos) {
            throw IoError(s.file,
                          "is a scout (LOCALIZER) image mixed into the series; remove it or "
                          "pick another series");
        }
        if (!s.hasPosition || !s.hasOrientation) {
            throw IoError(s.file,
                          "has no ImagePositionPatient/ImageOrientationPatient: not part of a "
                          "volume (a scout or secondary capture?)");
        }
        if (s.nx != first.nx || s.ny != first.ny) {
            throw IoError(s.file, "is " + std::to_string(s.nx) + " x " + std::to_string(s.ny) +
                                      " but the series is " + std::to_string(first.nx) + " x " +
                                      std::to_string(first.ny) +
                                      ": mixed image sizes (a scout image mixed in?)");
        }
        if (std::abs(glm::dot(s.row, first.row)) < 0.9999 ||
            std::abs(glm::dot(s.col, first.col)) < 0.9999) {
            throw IoError(s.file,
                          "has a different ImageOrientationPatient than the rest of the "
                          "series: a scout or differently oriented image mixed in");
        }
        if (!(s.sx > 0.0) || !(s.sy > 0.0) || !std::isfinite(s.sx) || !std::isfinite(s.sy) ||
            std::abs(s.sx - first.sx) > 1e-4 || std::abs(s.sy - first.sy) > 1e-4) {
            throw IoError(s.file, "pixel spacing " + num(s.sx) + " x " + num(s.sy) +
                                      " mm is invalid or differs within the series");
        }
        if (s.frames != 1 && slices.size() > 1) {
            throw IoError(s.file, "is a multi-frame (" + std::to_string(s.frames) +
                                      " frames) file mixed into a series of single slices (4-D?)");
        }
    }
    if (slices.size() == 1 && first.frames == 1) {
        throw IoError(first.file, "2-D image: a single DICOM slice (" + std::to_string(first.nx) +
                                      " x " + std::to_string(first.ny) + "), not a volume");
    }
    const dvec3 r = glm::normalize(first.row);
    const dvec3 c = glm::normalize(first.col);
    const dvec3 n = glm::normalize(glm::cross(r, c));
    const bool isCt = first.modality == "CT";
    const float air = -1024.0f;

    Decoded out;
    out.info.modality = first.modality;
    out.info.valueUnit = isCt ? "HU" : "";
    out.info.windowCenter = first.windowCenter;
    out.info.windowWidth = first.windowWidth;
    if (!others.empty()) {
        out.info.warnings.push_back(others);
    }
    if (skipped > 0) {
        out.info.warnings.push_back(std::to_string(skipped) +
                                    " folder entries skipped (not DICOM images)");
    }
    std::uint64_t paddedVoxels = 0;
    auto unpad = [&](const Slice& s, std::vector<float>& v, float replacement) {
        if (!s.hasPadding) {
            return;
        }
        for (float& x : v) {
            if (x >= s.paddingLo && x <= s.paddingHi) {
                x = replacement;
                ++paddedVoxels;
            }
        }
    };
    const float sentinel = std::numeric_limits<float>::quiet_NaN();

    if (first.frames > 1) {
        // A multi-frame file: ITK's geometry for it (origin, spacing between frames, direction).
        Slice& s = slices.front();
        checkAllocation(s.file, static_cast<std::uint64_t>(s.nx), static_cast<std::uint64_t>(s.ny),
                        static_cast<std::uint64_t>(s.frames), 6);
        out.geometry.dims = ivec3(s.nx, s.ny, s.frames);
        out.geometry.spacingMm = dvec3(s.sx, s.sy, s.io->GetSpacing(2));
        out.geometry.originMm = s.position;
        out.geometry.direction = dmat3(r, c, n);
        reportProgress(options.progress, 0.5, "decoding DICOM");
        Scratch scratch;
        std::vector<float> v = decodeSlice(s, scratch);
        unpad(s, v, air);
        out.f32 = std::move(v);
        out.info.description =
            "DICOM " + first.modality + " multi-frame '" + first.seriesDescription + "'";
        return finish(path, std::move(out), options);
    }

    for (Slice& s : slices) {
        s.along = glm::dot(s.position, n);
    }
    std::stable_sort(slices.begin(), slices.end(),
                     [](const Slice& a, const Slice& b) { return a.along < b.along; });
    const std::size_t count = slices.size();
    std::vector<double> gaps;
    for (std::size_t k = 0; k + 1 < count; ++k) {
        const double gap = slices[k + 1].along - slices[k].along;
        if (gap < 1e-3) {
            throw IoError(path, "two slices at the same position (" + num(slices[k].along) +
                                    " mm): " + fs::path(slices[k].file).filename().string() +
                                    " and " + fs::path(slices[k + 1].file).filename().string() +
                                    " (duplicate or mixed series)");
        }
        gaps.push_back(gap);
    }
    // Gantry tilt: slice origins move within the slice plane as well as along its normal.
    const int nx = first.nx;
    const int ny = first.ny;
    const double sx = first.sx;
    const double sy = first.sy;
    std::vector<double> du(count);
    std::vector<double> dv(count);
    double maxShiftPx = 0.0;
    for (std::size_t k = 0; k < count; ++k) {
        const dvec3 d = slices[k].position - slices.front().position;
        du[k] = glm::dot(d, r);
        dv[k] = glm::dot(d, c);
        maxShiftPx = std::max({maxShiftPx, std::abs(du[k]) / sx, std::abs(dv[k]) / sy});
    }
    const double stackMm = slices.back().along - slices.front().along;
    const bool tilted = maxShiftPx > 0.05;
    const double tiltDeg = std::atan2(std::hypot(du.back(), dv.back()), stackMm) * 180.0 / kPi;
    // Spacing groups: runs of equal gaps.
    std::vector<GapGroup> groups;
    for (const double g : gaps) {
        if (!groups.empty() && std::abs(g - groups.back().gapMm) <= std::max(0.01, 0.01 * g)) {
            GapGroup& last = groups.back();
            last.gapMm = (last.gapMm * last.count + g) / (last.count + 1);
            ++last.count;
        } else {
            groups.push_back({g, 1});
        }
    }
    const double meanGap = stackMm / static_cast<double>(count - 1);
    bool uniform = true;
    for (const double g : gaps) {
        uniform = uniform && std::abs(g - meanGap) <= std::max(0.01, 0.01 * meanGap);
    }
    if (options.strict && tilted) {
        throw IoError(path, "gantry tilt of " + num(tiltDeg, 3) +
                                " deg (sheared slices); refused by --strict (load without it to "
                                "de-shear)");
    }
    std::string groupText;
    for (const GapGroup& g : groups) {
        groupText += (groupText.empty() ? "" : ", ") + std::to_string(g.count) + " x " +
                     num(g.gapMm, 4) + " mm";
    }
    if (options.strict && !uniform) {
        throw IoError(path, "non-uniform slice spacing (gaps: " + groupText +
                                "); refused by --strict (load without it to resample)");
    }
    double stepMm = meanGap;
    int nz = static_cast<int>(count);
    if (!uniform) {
        double smallestRepeated = std::numeric_limits<double>::infinity();
        double smallest = std::numeric_limits<double>::infinity();
        for (const GapGroup& g : groups) {
            smallest = std::min(smallest, g.gapMm);
            if (g.count >= 2) {
                smallestRepeated = std::min(smallestRepeated, g.gapMm);
            }
        }
        stepMm = std::isfinite(smallestRepeated) ? smallestRepeated : smallest;
        nz = static_cast<int>(std::floor(stackMm / stepMm + 1e-6)) + 1;
    }
    // Output in-plane grid: the union of the shifted slices (identical to a slice without tilt).
    double uMin = 0.0;
    double vMin = 0.0;
    int outNx = nx;
    int outNy = ny;
    if (tilted) {
        const auto [uLo, uHi] = std::minmax_element(du.begin(), du.end());
        const auto [vLo, vHi] = std::minmax_element(dv.begin(), dv.end());
        uMin = *uLo;
        vMin = *vLo;
        outNx = nx + static_cast<int>(std::ceil((*uHi - *uLo) / sx - 1e-6));
        outNy = ny + static_cast<int>(std::ceil((*vHi - *vLo) / sy - 1e-6));
    }
    checkAllocation(path, static_cast<std::uint64_t>(outNx), static_cast<std::uint64_t>(outNy),
                    static_cast<std::uint64_t>(nz), 2);
    out.geometry.dims = ivec3(outNx, outNy, nz);
    out.geometry.spacingMm = dvec3(sx, sy, stepMm);
    out.geometry.originMm = slices.front().position + uMin * r + vMin * c;
    out.geometry.direction = dmat3(r, c, n);
    out.info.description = "DICOM " + (first.modality.empty() ? std::string("?") : first.modality) +
                           " series '" + first.seriesDescription + "', " + std::to_string(count) +
                           " slices";
    const std::size_t slicePixels = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    const std::size_t outSlice = static_cast<std::size_t>(outNx) * static_cast<std::size_t>(outNy);
    Sink sink(outSlice * static_cast<std::size_t>(nz));
    const bool needStack = tilted || !uniform || (!isCt && first.hasPadding);
    auto progressAt = [&](std::size_t k) {
        reportProgress(options.progress,
                       0.4 + 0.55 * static_cast<double>(k) / static_cast<double>(count),
                       "decoding DICOM slices");
    };
    Scratch scratch;
    if (!needStack) {
        for (std::size_t k = 0; k < count; ++k) {
            progressAt(k);
            std::vector<float>& v = decodeSlice(slices[k], scratch);
            unpad(slices[k], v, air);
            for (std::size_t p = 0; p < slicePixels; ++p) {
                sink.put(k * slicePixels + p, v[p]);
            }
        }
    } else {
        checkAllocation(path, static_cast<std::uint64_t>(nx), static_cast<std::uint64_t>(ny),
                        static_cast<std::uint64_t>(count) + static_cast<std::uint64_t>(nz) * 2u, 4);
        std::vector<std::vector<float>> stack(count);
        bool integerSource = true;
        float lowest = std::numeric_limits<float>::infinity();
        for (std::size_t k = 0; k < count; ++k) {
            progressAt(k);
            integerSource = integerSource && isIntegerComponent(slices[k].component);
            stack[k] = decodeSlice(slices[k], scratch);
            unpad(slices[k], stack[k], isCt ? air : sentinel);
            for (const float x : stack[k]) {
                lowest = std::isnan(x) ? lowest : std::min(lowest, x);
            }
        }
        const float outside = isCt ? air : lowest;
        if (!isCt) {
            for (auto& v : stack) {
                std::replace_if(
                    v.begin(), v.end(), [](float x) { return std::isnan(x); }, outside);
            }
        }
        // Bilinear sample of input slice k at in-plane output index (i, j), air outside its field.
        auto sampleSlice = [&](std::size_t k, int i, int j) -> double {
            const double x = (uMin + i * sx - du[k]) / sx;
            const double y = (vMin + j * sy - dv[k]) / sy;
            if (x < -1e-6 || y < -1e-6 || x > nx - 1 + 1e-6 || y > ny - 1 + 1e-6) {
                return outside;
            }
            const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, std::max(nx - 2, 0));
            const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, std::max(ny - 2, 0));
            const double tx = std::clamp(x - x0, 0.0, 1.0);
            const double ty = std::clamp(y - y0, 0.0, 1.0);
            const int x1 = std::min(x0 + 1, nx - 1);
            const int y1 = std::min(y0 + 1, ny - 1);
            const auto& v = stack[k];
            auto at = [&](int xi, int yi) {
                return static_cast<double>(
                    v[static_cast<std::size_t>(yi) * static_cast<std::size_t>(nx) +
                      static_cast<std::size_t>(xi)]);
            };
            const double a = at(x0, y0) + tx * (at(x1, y0) - at(x0, y0));
            const double b = at(x0, y1) + tx * (at(x1, y1) - at(x0, y1));
            return a + ty * (b - a);
        };
        std::size_t below = 0;
        for (int kOut = 0; kOut < nz; ++kOut) {
            reportProgress(options.progress, 0.95 + 0.05 * kOut / nz, "resampling slices");
            const double z = slices.front().along + kOut * stepMm;
            while (below + 2 < count && slices[below + 1].along <= z + 1e-9) {
                ++below;
            }
            const std::size_t above = std::min(below + 1, count - 1);
            const double span = slices[above].along - slices[below].along;
            const double t =
                span > 0.0 ? std::clamp((z - slices[below].along) / span, 0.0, 1.0) : 0.0;
            for (int j = 0; j < outNy; ++j) {
                for (int i = 0; i < outNx; ++i) {
                    const double a = sampleSlice(below, i, j);
                    const double b = t > 0.0 ? sampleSlice(above, i, j) : a;
                    double value = a + t * (b - a);
                    if (integerSource) {
                        value = std::nearbyint(value);
                    }
                    sink.put(static_cast<std::size_t>(kOut) * outSlice +
                                 static_cast<std::size_t>(j) * static_cast<std::size_t>(outNx) +
                                 static_cast<std::size_t>(i),
                             static_cast<float>(value));
                }
            }
        }
    }
    if (tilted) {
        out.info.warnings.push_back("gantry tilt " + num(tiltDeg, 3) +
                                    " deg detected (sheared slices); de-sheared by shifting each "
                                    "slice in-plane onto a " +
                                    std::to_string(outNx) + " x " + std::to_string(outNy) +
                                    " grid");
    }
    if (!uniform) {
        out.info.warnings.push_back("non-uniform slice spacing (gaps: " + groupText +
                                    "); resampled onto " + std::to_string(nz) + " slices at " +
                                    num(stepMm, 4) + " mm");
    }
    if (paddedVoxels > 0) {
        out.info.warnings.push_back(
            std::to_string(paddedVoxels) + " Pixel Padding Value voxels (" + num(first.paddingLo) +
            ") set to air (" +
            (isCt ? std::string("-1024 HU") : std::string("the volume minimum")) + ")");
    }
    reportProgress(options.progress, 1.0, "decoding DICOM slices");
    sink.moveInto(out);
    return finish(path, std::move(out), options);
}

std::string otherSeriesText(const Scan& scan, const std::string& chosen) {
    if (scan.series.size() < 2) {
        return {};
    }
    std::string text = "folder holds " + std::to_string(scan.series.size()) + " series; loaded " +
                       chosen + "; others:";
    for (const SeriesInfo& s : summarize(scan)) {
        if (s.uid != chosen) {
            text += " " + s.uid + " (" + s.description + ")";
        }
    }
    return text;
}

}  // namespace

VolumePtr loadDicom(const std::string& path, bool isFile, const LoadOptions& options) {
    reportProgress(options.progress, 0.0, "reading DICOM headers");
    std::string wanted = options.seriesUid;
    std::string folder = path;
    if (isFile) {
        Slice probe;
        if (!readSliceHeader(path, probe)) {
            throw IoError(path, "not a readable DICOM image");
        }
        if (probe.frames > 1) {
            std::vector<Slice> one;
            one.push_back(std::move(probe));
            return assemble(path, one, {}, 0, options);
        }
        // A single slice stands for its series: load the files of that series beside it.
        wanted = probe.seriesUid;
        folder = fs::path(path).parent_path().string();
        if (folder.empty()) {
            folder = ".";
        }
    }
    Scan scan = scanFolder(folder, options.progress, 0.4);
    std::string chosen;
    if (!wanted.empty()) {
        if (scan.series.count(wanted) == 0) {
            std::string found;
            for (const SeriesInfo& s : summarize(scan)) {
                found += " " + s.uid + " (" + s.description + ")";
            }
            throw IoError(path, "series " + wanted + " not found; the folder holds:" + found);
        }
        chosen = wanted;
    } else {
        chosen = summarize(scan).front().uid;
    }
    const std::string others = isFile ? std::string() : otherSeriesText(scan, chosen);
    std::vector<Slice> slices = std::move(scan.series[chosen]);
    const int skipped = scan.skipped;
    scan.series.clear();
    return assemble(path, slices, others, skipped, options);
}

}  // namespace detail

std::vector<SeriesInfo> listDicomSeries(const std::string& directory) {
    // A listing is no load: what GDCM prints while scanning headers is captured and dropped.
    detail::ReaderMessageCapture quiet;
    if (detail::classifyPath(directory) != detail::PathKind::Directory) {
        throw IoError(directory, "is a file, not a DICOM folder");
    }
    return detail::summarize(detail::scanFolder(directory, {}, 1.0));
}

}  // namespace focal::io
