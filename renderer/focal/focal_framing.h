// Framing a focal shape: the camera that makes the shape's screen bound cover a given fraction of
// the image (paper Fig. 6, the enlarged focal region; METHOD §6). Choices: bisection in log of the
// eye distance or view height; the bound is whole pixels, so the closer of the two brackets wins.
#pragma once

#include "renderer/core/camera.h"
#include "renderer/focal/focal_shape.h"

namespace focal {

// Frame a focal shape (paper Fig. 6's enlarged focal region): keep the view
// direction, up, projection and fov of `camera`, aim it at the shape's centre and choose the
// distance (perspective) or orthoHeightMm (orthographic, eye 2 bounding radii back, nearMm 0) so
// that shape.screenBounds() on a width x height image covers `fraction` of the image, measured as
// the larger of its width and height fractions. The bound is whole pixels, so the result is the
// closer of the two cameras on either side of the fraction (within a pixel or two of it; on images
// of a few pixels the fraction may be out of reach). An empty shape or an unusable camera or size
// returns `camera` unchanged.
inline constexpr double kFocalFrameFraction = 0.8;
Camera frameFocalShape(const Camera& camera, const FocalShape& shape, int width, int height,
                       double fraction = kFocalFrameFraction);

}  // namespace focal
