// Slice views of a Volume for display: which index axes a view shows, the image <-> index mapping,
// window/level to grey, the value histogram and its default window (paper §6; METHOD §0).
// Views are index-aligned planes chosen from the direction matrix; nearest voxel, no interpolation.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/core/volume.h"

namespace focal {

enum class SliceView : std::uint8_t { Axial = 0, Coronal = 1, Sagittal = 2 };
inline constexpr std::array<SliceView, 3> kSliceViews{SliceView::Axial, SliceView::Coronal,
                                                      SliceView::Sagittal};
const char* toString(SliceView view);
// Accepts "axial", "coronal", "sagittal" (lower case); false when the word is none of them.
bool fromString(std::string_view word, SliceView& view);

// How one view lays the index grid on its image: image column u runs along index axis uAxis,
// image row v (downwards) along vAxis; a flip means the index decreases as u (or v) grows.
// Radiological convention (LPS world): axial shows patient left on image right and anterior on
// top; coronal left on the right and superior on top; sagittal anterior on the left, superior on
// top.
struct SliceAxes {
    int sliceAxis = 2;
    int uAxis = 0;
    int vAxis = 1;
    bool uFlip = false;
    bool vFlip = false;
    int dimU = 1;
    int dimV = 1;
    int sliceCount = 1;
    double spacingU = 1.0;  // mm per image column
    double spacingV = 1.0;  // mm per image row
};

// The index axis each patient axis (x = L, y = P, z = S) is closest to, as a permutation that
// maximises the summed |direction| entries (ties: the first permutation found).
std::array<int, 3> indexAxisForWorldAxis(const dmat3& direction);
SliceAxes sliceAxes(const VolumeGeometry& geometry, SliceView view);

// Continuous image coordinates: pixel (p, q) covers [p, p+1) x [q, q+1); its centre is the voxel.
dvec3 indexFromImage(const SliceAxes& axes, double u, double v, double sliceIndex);
// Inverse of indexFromImage: .x = u, .y = v, .z = the slice index coordinate.
dvec3 imageFromIndex(const SliceAxes& axes, const dvec3& index);

// Patient-direction letters (L/R, P/A, S/I, LPS world) of a world direction: the dominant axis
// first, a second letter when its component exceeds 0.3 (oblique data); "" for a zero vector.
std::string orientationLetters(const dvec3& worldDirection);
// Labels of the image edges of a view: {left, right, top, bottom}.
std::array<std::string, 4> orientationLabels(const VolumeGeometry& geometry, SliceView view);

// Grey RGBA8 image (dimU x dimV, row-major from the top) of slice `sliceIndex` (clamped) with
// window width/level in the volume's value unit; width <= 0 is treated as the smallest positive.
void sampleSliceRgba8(const Volume& volume, const SliceAxes& axes, int sliceIndex,
                      double windowWidth, double windowLevel, std::vector<std::uint8_t>& rgba);

struct Histogram {
    double lo = 0.0;  // value at the low edge of bin 0
    double hi = 1.0;  // value at the high edge of the last bin
    std::vector<std::uint64_t> counts;
    double binWidth() const { return counts.empty() ? 1.0 : (hi - lo) / double(counts.size()); }
};
// Exact histogram of all finite voxel values over [minValue, maxValue] in `bins` bins.
Histogram computeHistogram(const Volume& volume, int bins = 256);

struct WindowLevel {
    double width = 400.0;
    double level = 40.0;
    bool operator==(const WindowLevel&) const = default;
};
// The header's window when it has one (width > 0); otherwise the 1st..99th percentile of the voxels
// above the lowest 2 % of the value range (air and padding outside the body would dominate).
WindowLevel defaultWindow(const Volume& volume, const Histogram& histogram);

}  // namespace focal
