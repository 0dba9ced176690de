// Slice view <-> screen <-> world mapping for the slice navigator (paper §6):
// where a view's image sits in its panel, what world point a click hits, where a world point shows.
// The image keeps its mm aspect ratio (spacingU : spacingV) and is centred; zoom 1 fits the panel.
#pragma once

#include <glm/vec2.hpp>

#include "renderer/sampling/slice_sampler.h"

namespace focal::app {

using glm::dvec2;

struct ScreenRect {
    double x = 0.0;
    double y = 0.0;
    double w = 1.0;
    double h = 1.0;
};

// Screen position of image coordinate (u, v) is origin + (u * pxPerU, v * pxPerV).
struct SliceLayout {
    dvec2 originPx{0.0};
    double pxPerU = 1.0;
    double pxPerV = 1.0;
};

// zoom > 1 magnifies about the panel centre; panPx shifts the image.
SliceLayout fitSlice(const SliceAxes& axes, const ScreenRect& panel, double zoom = 1.0,
                     dvec2 panPx = dvec2(0.0));
dvec2 screenFromImage(const SliceLayout& layout, double u, double v);
dvec2 imageFromScreen(const SliceLayout& layout, const dvec2& screenPx);

// The world point (mm) under a screen position on slice `sliceIndex` of the view.
dvec3 worldFromScreen(const Volume& volume, const SliceAxes& axes, const SliceLayout& layout,
                      int sliceIndex, const dvec2& screenPx);
// Where a world point projects in the view (its in-plane index coordinates; the slice coordinate
// is dropped).
dvec2 screenFromWorld(const Volume& volume, const SliceAxes& axes, const SliceLayout& layout,
                      const dvec3& worldMm);
// The world point at fractions (fu, fv) in [0, 1] of the view's image on slice `sliceIndex`
// (scripts address clicks this way, independent of the window size).
dvec3 worldFromImageFraction(const Volume& volume, const SliceAxes& axes, int sliceIndex, double fu,
                             double fv);
// The slice of the view that contains a world point (nearest, clamped to the volume).
int sliceContaining(const Volume& volume, const SliceAxes& axes, const dvec3& worldMm);

}  // namespace focal::app
