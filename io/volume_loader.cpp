// loadVolume's dispatcher (phantom, DICOM folder/file, ITK single files), the path and memory
// checks every reader shares, the NaN/Inf policy and the label-geometry check. No ITK here.
// METHOD §0; choices (docs/IO.md): NaN/Inf -> smallest finite value; floats that are all integers
// in int16 range are stored as int16 (lossless); label geometry tolerance 0.01 voxel at the box
// corners.
#include "io/volume_loader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "io/loader_internal.h"
#include "io/reader_messages.h"
#include "renderer/synthetic/phantom.h"

#if defined(__SANITIZE_ADDRESS__)
// ITK 5.2's NrrdImageIO leaks on its error paths (teem's biff message and the gzip reader are
// never freed when ReadImageInformation/Read throw: measured on truncated and rejected NRRDs).
// These are third-party leaks we cannot free; suppress them so that LeakSanitizer still checks
// ours.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:libITKNrrdIO\n";
}
#endif

namespace focal::io {

namespace {

int defaultOpen(const char* path, int flags) {
    return ::open(path, flags);
}

std::atomic<OpenFunction> g_open{&defaultOpen};

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool hasItkFileSuffix(const std::string& path) {
    const std::string l = lower(path);
    for (const char* suffix : {".nrrd", ".nhdr", ".nii", ".nii.gz", ".mha", ".mhd"}) {
        if (endsWith(l, suffix)) {
            return true;
        }
    }
    return false;
}

VolumePtr loadPhantom(const std::string& spec) {
    synthetic::PhantomOptions options;
    if (spec.size() > 7) {
        if (spec[7] != ':') {
            throw IoError(spec, "unknown built-in volume (expected phantom or phantom:WxHxD)");
        }
        int w = 0;
        int h = 0;
        int d = 0;
        char tail = 0;
        if (std::sscanf(spec.c_str() + 8, "%dx%dx%d%c", &w, &h, &d, &tail) != 3) {
            throw IoError(spec, "phantom size must be WxHxD, e.g. phantom:128x128x30");
        }
        if (w < 8 || h < 8 || d < 2 || w > 2048 || h > 2048 || d > 2048) {
            throw IoError(spec, "phantom size must be 8..2048 x 8..2048 x 2..2048 voxels");
        }
        options.dims = ivec3(w, h, d);
        // Keep the physical size of the default phantom (256 x 256 x 60 at 0.7 x 0.7 x 2.5 mm).
        options.spacingMm = dvec3(0.7 * 256.0 / w, 0.7 * 256.0 / h, 2.5 * 60.0 / d);
    }
    return synthetic::makeAbdominalPhantom(options).ct;
}

}  // namespace

OpenFunction setOpenFunctionForTesting(OpenFunction open) {
    return g_open.exchange(open != nullptr ? open : &defaultOpen);
}

namespace detail {

std::string num(double value, int digits) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
    return buffer;
}

PathKind classifyPath(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        const int err = errno;
        if (err == ENOENT) {
            throw IoError(path, "not found (no such file or directory)");
        }
        if (err == ENOTDIR) {
            throw IoError(path, "not found: a part of the path is a file, not a directory");
        }
        throw IoError(path, std::string("cannot access: ") + std::strerror(err));
    }
    if (S_ISDIR(st.st_mode)) {
        return PathKind::Directory;
    }
    if (S_ISREG(st.st_mode)) {
        return PathKind::RegularFile;
    }
    if (S_ISFIFO(st.st_mode)) {
        throw IoError(path, "is a FIFO (named pipe), not a regular file; refusing to read it");
    }
    if (S_ISSOCK(st.st_mode)) {
        throw IoError(path, "is a socket, not a regular file");
    }
    throw IoError(path, "is a device or special file, not a regular file");
}

void checkReadable(const std::string& path) {
    errno = 0;
    const int fd = g_open.load()(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        const int err = errno;
        if (err == EACCES || err == EPERM) {
            throw IoError(path, "not readable: permission denied (EACCES)");
        }
        throw IoError(path, std::string("cannot open for reading: ") + std::strerror(err));
    }
    ::close(fd);
}

std::uint64_t availableMemoryBytes() {
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    while (meminfo >> key) {
        if (key == "MemAvailable:") {
            std::uint64_t kib = 0;
            meminfo >> kib;
            return kib * 1024u;
        }
        std::string rest;
        std::getline(meminfo, rest);
    }
    const long pages = ::sysconf(_SC_PHYS_PAGES);
    const long pageSize = ::sysconf(_SC_PAGE_SIZE);
    return pages > 0 && pageSize > 0
               ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(pageSize)
               : std::numeric_limits<std::uint64_t>::max();
}

void checkAllocation(const std::string& path, std::uint64_t nx, std::uint64_t ny, std::uint64_t nz,
                     std::uint64_t bytesPerVoxel) {
    std::uint64_t count = 0;
    std::uint64_t bytes = 0;
    const std::string dims =
        std::to_string(nx) + " x " + std::to_string(ny) + " x " + std::to_string(nz);
    if (__builtin_mul_overflow(nx, ny, &count) || __builtin_mul_overflow(count, nz, &count) ||
        __builtin_mul_overflow(count, bytesPerVoxel, &bytes) ||
        count > static_cast<std::uint64_t>(std::numeric_limits<std::ptrdiff_t>::max())) {
        throw IoError(path,
                      "header claims " + dims + " voxels: too many for memory (overflows 64 bits)");
    }
    const std::uint64_t available = availableMemoryBytes();
    if (bytes > available) {
        throw IoError(path, "header claims " + dims + " voxels, needing " +
                                num(static_cast<double>(bytes) / 1073741824.0, 4) +
                                " GiB, more than the memory available (" +
                                num(static_cast<double>(available) / 1073741824.0, 4) +
                                " GiB); not allocating");
    }
}

bool looksLikeDicomFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    char buffer[132] = {};
    in.read(buffer, sizeof buffer);
    return in.gcount() == 132 && std::memcmp(buffer + 128, "DICM", 4) == 0;
}

bool looksLikeRawDicom(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char b[4] = {};
    in.read(reinterpret_cast<char*>(b), sizeof b);
    return in.gcount() == 4 && (b[0] == 0x08 || b[0] == 0x02) && b[1] == 0x00 && b[3] == 0x00;
}

bool isDicomDirectory(const std::string& path) {
    std::string name =
        path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
    if (lower(name) == "dicomdir") {
        return true;
    }
    if (!looksLikeDicomFile(path)) {
        return false;
    }
    std::ifstream in(path, std::ios::binary);
    std::string head(1024, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    return head.find("1.2.840.10008.1.3.10") != std::string::npos;
}

bool checkDicomPixelDataLength(const std::string& path, std::uint64_t expectedBytes,
                               std::string& problem) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) {
        problem = "cannot open to check its pixel data";
        return false;
    }
    const auto fileSize = static_cast<std::uint64_t>(in.tellg());
    in.seekg(0);
    // The first (7FE0,0010) tag in the byte stream: the header before it is small and holds no
    // pixel data, so a false match there would need a private binary element with those bytes.
    const unsigned char tag[4] = {0xE0, 0x7F, 0x10, 0x00};
    std::vector<unsigned char> chunk(1u << 16);
    std::uint64_t chunkStart = 0;
    std::vector<unsigned char> carry;
    while (in) {
        in.read(reinterpret_cast<char*>(chunk.data()), static_cast<std::streamsize>(chunk.size()));
        const auto got = static_cast<std::size_t>(in.gcount());
        if (got == 0) {
            break;
        }
        std::vector<unsigned char> window = carry;
        window.insert(window.end(), chunk.begin(),
                      chunk.begin() + static_cast<std::ptrdiff_t>(got));
        const std::uint64_t windowStart = chunkStart - carry.size();
        for (std::size_t p = 0; p + 12 <= window.size(); ++p) {
            if (std::memcmp(window.data() + p, tag, 4) != 0) {
                continue;
            }
            const unsigned char* v = window.data() + p + 4;
            std::uint64_t length = 0;
            std::uint64_t headerBytes = 0;
            if ((v[0] == 'O' && (v[1] == 'W' || v[1] == 'B')) && v[2] == 0 && v[3] == 0) {
                length = static_cast<std::uint64_t>(v[4]) | static_cast<std::uint64_t>(v[5]) << 8 |
                         static_cast<std::uint64_t>(v[6]) << 16 |
                         static_cast<std::uint64_t>(v[7]) << 24;
                headerBytes = 12;
            } else {
                length = static_cast<std::uint64_t>(v[0]) | static_cast<std::uint64_t>(v[1]) << 8 |
                         static_cast<std::uint64_t>(v[2]) << 16 |
                         static_cast<std::uint64_t>(v[3]) << 24;
                headerBytes = 8;
            }
            if (length == 0xFFFFFFFFu) {
                return true;  // encapsulated (compressed): the decoder checks its fragments
            }
            const std::uint64_t dataStart = windowStart + p + headerBytes;
            if (dataStart + length > fileSize) {
                problem = "truncated: its pixel data element declares " + std::to_string(length) +
                          " bytes but the file ends after " + std::to_string(fileSize - dataStart);
                return false;
            }
            if (length < expectedBytes) {
                problem = "truncated: its pixel data holds " + std::to_string(length) +
                          " bytes but the image needs " + std::to_string(expectedBytes);
                return false;
            }
            return true;
        }
        const std::size_t keep = std::min<std::size_t>(window.size(), 11);
        carry.assign(window.end() - static_cast<std::ptrdiff_t>(keep), window.end());
        chunkStart += got;
    }
    problem = "truncated or corrupt: it has no pixel data element (7FE0,0010)";
    return false;
}

void checkDicomFileStructure(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    const auto fileSize = static_cast<std::uint64_t>(in.tellg());
    in.seekg(132);
    unsigned char e[12] = {};
    in.read(reinterpret_cast<char*>(e), sizeof e);
    if (in.gcount() < 12) {
        throw IoError(path, "DICOM file truncated or corrupt: it ends inside its file meta header");
    }
    // (0002,0000) UL group length, explicit VR little endian, as PS3.10 requires.
    if (e[0] == 0x02 && e[1] == 0x00 && e[2] == 0x00 && e[3] == 0x00 && e[4] == 'U' &&
        e[5] == 'L') {
        const std::uint64_t groupLength =
            static_cast<std::uint64_t>(e[8]) | static_cast<std::uint64_t>(e[9]) << 8 |
            static_cast<std::uint64_t>(e[10]) << 16 | static_cast<std::uint64_t>(e[11]) << 24;
        if (144 + groupLength > fileSize) {
            throw IoError(path, "DICOM file truncated or corrupt: its file meta header needs " +
                                    std::to_string(144 + groupLength) + " bytes, the file has " +
                                    std::to_string(fileSize));
        }
    }
    std::string problem;
    if (!checkDicomPixelDataLength(path, 0, problem)) {
        throw IoError(path, "DICOM file " + problem);
    }
}

VolumePtr finish(const std::string& path, Decoded decoded, const LoadOptions& options) {
    if (!decoded.f32.empty()) {
        std::uint64_t nonFinite = 0;
        float lo = std::numeric_limits<float>::infinity();
        bool integral = true;
        for (const float v : decoded.f32) {
            if (!std::isfinite(v)) {
                ++nonFinite;
                continue;
            }
            lo = std::min(lo, v);
            integral = integral && v == std::nearbyint(v) && v >= -32768.0f && v <= 32767.0f;
        }
        if (nonFinite > 0) {
            if (nonFinite == decoded.f32.size()) {
                throw IoError(path,
                              "every voxel is NaN or Inf (" + std::to_string(nonFinite) + ")");
            }
            if (options.nonFinite == NonFinitePolicy::Refuse) {
                throw IoError(path, "has " + std::to_string(nonFinite) +
                                        " NaN/Inf voxels (refused by the non-finite policy)");
            }
            for (float& v : decoded.f32) {
                if (!std::isfinite(v)) {
                    v = lo;
                }
            }
            decoded.info.nonFiniteReplaced = nonFinite;
            decoded.info.warnings.push_back(
                std::to_string(nonFinite) +
                " NaN/Inf voxels replaced by the smallest finite value " + num(lo));
        }
        if (integral) {
            decoded.i16.resize(decoded.f32.size());
            std::transform(decoded.f32.begin(), decoded.f32.end(), decoded.i16.begin(),
                           [](float v) { return static_cast<std::int16_t>(v); });
            std::vector<float>().swap(decoded.f32);
        }
    }
    attachReaderWarnings(decoded.info);
    try {
        if (!decoded.i16.empty()) {
            return Volume::fromInt16(decoded.geometry, std::move(decoded.i16),
                                     std::move(decoded.info));
        }
        return Volume::fromFloat(decoded.geometry, std::move(decoded.f32), std::move(decoded.info));
    } catch (const std::invalid_argument& e) {
        throw IoError(path, std::string("unusable geometry: ") + e.what());
    }
}

}  // namespace detail

VolumePtr loadVolume(const std::string& path, const LoadOptions& options) {
    using namespace detail;
    if (path.empty()) {
        throw IoError("(empty path)", "no input given");
    }
    if (path == "phantom" || path.rfind("phantom:", 0) == 0) {
        reportProgress(options.progress, 0.0, "building phantom");
        VolumePtr v = loadPhantom(path);
        reportProgress(options.progress, 1.0, "building phantom");
        return v;
    }
    const PathKind kind = classifyPath(path);
    // ITK and GDCM print to stderr; for the load, their messages go to the volume's info instead.
    ReaderMessageCapture capture;
    if (kind == PathKind::Directory) {
        std::string trimmed = path;
        while (trimmed.size() > 1 && trimmed.back() == '/') {
            trimmed.pop_back();
        }
        if (hasItkFileSuffix(trimmed)) {
            throw IoError(path, "is a directory, not a volume file (its name ends like one)");
        }
        return loadDicom(path, false, options);
    }
    checkReadable(path);
    if (hasItkFileSuffix(path)) {
        return loadItkFile(path, options);
    }
    if (lower(path).ends_with(".dcm") || looksLikeDicomFile(path)) {
        return loadDicom(path, true, options);
    }
    throw IoError(path,
                  "unrecognised format: expected a DICOM file or folder, .nrrd, .nhdr, .nii, "
                  ".nii.gz, .mha or .mhd");
}

std::string readerWarningSummary(const VolumeInfo& info, const std::string& whereListed) {
    if (info.readerWarnings.empty()) {
        return {};
    }
    std::uint64_t total = 0;
    for (const ReaderWarning& w : info.readerWarnings) {
        total += w.count;
    }
    // One example keeps the line short; the first one seen is the one a reader sees first too.
    constexpr std::size_t kExampleChars = 80;
    std::string example = info.readerWarnings.front().text;
    if (example.size() > kExampleChars) {
        example = example.substr(0, kExampleChars - 3) + "...";
    }
    std::string line =
        std::to_string(total) + (total == 1 ? " reader warning" : " reader warnings");
    if (info.readerWarnings.size() > 1) {
        line += " (" + std::to_string(info.readerWarnings.size()) + " different)";
    }
    line += ", e.g. \"" + example + "\"";
    if (!whereListed.empty()) {
        line += "; " + whereListed;
    }
    return line;
}

VolumePtr loadLabelVolume(const std::string& path, const Volume& ct, const LoadOptions& options) {
    VolumePtr labels = loadVolume(path, options);
    if (labels->voxelType() != VoxelType::Int16) {
        throw IoError(path, "label volume holds non-integer values (range " +
                                detail::num(labels->minValue()) + " .. " +
                                detail::num(labels->maxValue()) + "); labels must be integers");
    }
    const ivec3 dl = labels->dims();
    const ivec3 dc = ct.dims();
    if (dl != dc) {
        throw IoError(path, "label grid is " + std::to_string(dl.x) + " x " + std::to_string(dl.y) +
                                " x " + std::to_string(dl.z) + " but the CT is " +
                                std::to_string(dc.x) + " x " + std::to_string(dc.y) + " x " +
                                std::to_string(dc.z));
    }
    // The largest distance, in CT voxels, between where the two volumes put the same index at the
    // eight corners of the grid: this covers origin, spacing and direction differences together.
    double worst = 0.0;
    for (int c = 0; c < 8; ++c) {
        const dvec3 index((c & 1) ? dc.x - 1 : 0, (c & 2) ? dc.y - 1 : 0, (c & 4) ? dc.z - 1 : 0);
        const dvec3 delta =
            ct.indexFromWorldLinear() * (labels->worldFromIndex(index) - ct.worldFromIndex(index));
        worst = std::max({worst, std::abs(delta.x), std::abs(delta.y), std::abs(delta.z)});
    }
    if (!(worst <= 0.01)) {
        const dvec3 so = labels->spacingMm();
        const dvec3 sc = ct.spacingMm();
        const dvec3 oo = labels->geometry().originMm;
        const dvec3 oc = ct.geometry().originMm;
        using detail::num;
        throw IoError(path, "label geometry differs from the CT by " + num(worst, 4) +
                                " voxel (> 0.01): spacing " + num(so.x) + " x " + num(so.y) +
                                " x " + num(so.z) + " mm vs " + num(sc.x) + " x " + num(sc.y) +
                                " x " + num(sc.z) + " mm, origin (" + num(oo.x) + ", " + num(oo.y) +
                                ", " + num(oo.z) + ") vs (" + num(oc.x) + ", " + num(oc.y) + ", " +
                                num(oc.z) + ") mm");
    }
    return labels;
}

}  // namespace focal::io
