// Public loading API: DICOM series / single DICOM, NRRD + NHDR, NIfTI, MetaImage, and the word
// `phantom[:WxHxD]`, all into our own Volume (METHOD §0 frames and units). No ITK type appears
// here. Every failure is an IoError naming the file and the problem; cancellation throws
// focal::Cancelled.
#pragma once

#include <string>
#include <vector>

#include "io/io_error.h"
#include "renderer/core/progress.h"
#include "renderer/core/volume.h"

namespace focal::io {

// What to do with NaN/Inf voxels in float inputs (they are counted and reported either way).
enum class NonFinitePolicy { ReplaceWithMin, Refuse };

struct LoadOptions {
    std::string seriesUid;  // DICOM folder: pick this series (default: the one with most slices)
    bool strict = false;    // refuse gantry tilt and non-uniform spacing instead of correcting them
    NonFinitePolicy nonFinite = NonFinitePolicy::ReplaceWithMin;
    ProgressCallback progress;  // may be empty
};

// One DICOM series found in a folder. No patient identifiers.
struct SeriesInfo {
    std::string uid;
    std::string description;  // modality + series description + slice count
    std::string modality;
    int sliceCount = 0;
};

// Loads a volume. `path` is a file, a DICOM folder, or `phantom` / `phantom:WxHxD`.
VolumePtr loadVolume(const std::string& path, const LoadOptions& options = {});

// Lists the DICOM series in a folder, most slices first.
std::vector<SeriesInfo> listDicomSeries(const std::string& directory);

// Loads a label / mask volume for object colours; refuses it (IoError with the numbers) when its
// geometry differs from `ct` by more than 0.01 voxel.
VolumePtr loadLabelVolume(const std::string& path, const Volume& ct,
                          const LoadOptions& options = {});

// One line for what ITK and GDCM printed during the load (VolumeInfo::readerWarnings), e.g.
// `12 reader warnings (2 different), e.g. "Missing dict entry ..."; --verbose lists them`, where
// `whereListed` ("--verbose lists them") says how to see them all. "" when there were none.
std::string readerWarningSummary(const VolumeInfo& info, const std::string& whereListed);

// Writes any volume as NRRD (gzip) with its geometry, through ITK.
void writeNrrd(const Volume& volume, const std::string& path);

// Test seam: the function io calls to check that a user file can be opened (default ::open).
// Tests run as root, where chmod 000 proves nothing; they inject EACCES here instead.
using OpenFunction = int (*)(const char* path, int flags);
OpenFunction setOpenFunctionForTesting(OpenFunction open);  // returns the previous one

}  // namespace focal::io
