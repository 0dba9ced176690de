// Internal seams between the io translation units: path checks, the decoded buffer every reader
// fills, and the finishing step (NaN policy, int16-if-lossless). No ITK type; not installed.
// METHOD §0 (frames, units); numerical choices: docs/IO.md (padding -> air, NaN -> min, rounding).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/volume_loader.h"

namespace focal::io::detail {

// What a path names, after following links. Never opens FIFOs or devices.
enum class PathKind { RegularFile, Directory };

// stat()s the path and refuses (IoError) what is not a regular file or directory: not found,
// a FIFO, a socket, a device, a file used as a directory (ENOTDIR).
PathKind classifyPath(const std::string& path);

// Opens the file through the test seam (O_RDONLY | O_NONBLOCK) and closes it; refuses with the
// errno text (EACCES -> "permission denied").
void checkReadable(const std::string& path);

// Refuses a grid whose voxel count overflows or whose buffers (bytesPerVoxel, including any
// conversion copy) would not fit in the memory available now. Called before allocating.
void checkAllocation(const std::string& path, std::uint64_t nx, std::uint64_t ny, std::uint64_t nz,
                     std::uint64_t bytesPerVoxel);

// Bytes of memory the process can still get (MemAvailable, else physical memory).
std::uint64_t availableMemoryBytes();

// For an uncompressed DICOM file: the declared length of the (7FE0,0010) pixel data element and
// whether the file holds that many bytes. Returns false with `problem` set when it is truncated.
bool checkDicomPixelDataLength(const std::string& path, std::uint64_t expectedBytes,
                               std::string& problem);

// Before GDCM sees a file with the DICM preamble: the file meta group and the pixel data element
// must lie within the file. GDCM asserts (aborts) on some truncated meta headers and silently
// zero-fills truncated pixel data, so both are refused here with an IoError.
void checkDicomFileStructure(const std::string& path);

// Every reader fills exactly one of i16 / f32 (f32 may hold NaN/Inf; finish() handles them).
struct Decoded {
    VolumeGeometry geometry;
    VolumeInfo info;
    std::vector<std::int16_t> i16;
    std::vector<float> f32;
};

// NaN/Inf policy, int16 when every float is an integer within range, then Volume::from*.
VolumePtr finish(const std::string& path, Decoded decoded, const LoadOptions& options);

// Reader entry points (ITK translation units).
VolumePtr loadItkFile(const std::string& path, const LoadOptions& options);
VolumePtr loadDicom(const std::string& path, bool isFile, const LoadOptions& options);
bool looksLikeDicomFile(const std::string& path);  // 128-byte preamble + "DICM"
// No preamble, but starts with a group 0002 or 0008 element (old raw DICOM files).
bool looksLikeRawDicom(const std::string& path);
// A DICOMDIR (named so, or Media Storage Directory Storage in its meta header).
bool isDicomDirectory(const std::string& path);

// Formats a double with up to `digits` significant digits ("%.*g").
std::string num(double value, int digits = 6);

}  // namespace focal::io::detail
