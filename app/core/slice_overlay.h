// The focal shape's outline in a slice view (paper §6): slice pixels whose voxel centre the
// shape contains() while a 4-neighbour's centre it does not. Display work per slice pixel.
// METHOD §6 contains(); nearest pixel centres, so the outline is exact to half a pixel.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/focal/focal_shape.h"
#include "renderer/sampling/slice_sampler.h"

namespace focal::app {

// Per pixel (row-major, dimU x dimV) 1 on the outline, else 0.
std::vector<std::uint8_t> focalOutlineMask(const Volume& volume, const SliceAxes& axes, int slice,
                                           const FocalShape& shape);
// Paints the outline pixels of an RGBA8 slice image in `rgb`.
void paintMask(const std::vector<std::uint8_t>& mask, std::vector<std::uint8_t>& rgba,
               std::uint8_t r, std::uint8_t g, std::uint8_t b);

}  // namespace focal::app
