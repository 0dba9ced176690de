// Framing a focal shape by bisection on the camera distance (METHOD §6); see focal_framing.h.
#include "renderer/focal/focal_framing.h"

#include <algorithm>
#include <cmath>

namespace focal {

namespace {

// The larger of the width and height fractions of the shape's screen bound (0 when off screen).
double boundFraction(const FocalShape& shape, const Camera& camera, int width, int height) {
    const PixelRect r = shape.screenBounds(camera, width, height);
    return std::max(static_cast<double>(r.width()) / static_cast<double>(width),
                    static_cast<double>(r.height()) / static_cast<double>(height));
}

}  // namespace

Camera frameFocalShape(const Camera& camera, const FocalShape& shape, int width, int height,
                       double fraction) {
    if (shape.isEmpty() || width <= 0 || height <= 0 || camera.validate() ||
        !(fraction > 0.0 && fraction <= 1.0)) {
        return camera;
    }
    const dvec3 centre = shape.pose().centreMm;
    const DBox3 box = shape.worldBounds();
    // Radius of a sphere about the centre holding the shape's box (and so the projected corners).
    double radius = 0.0;
    for (int c = 0; c < 8; ++c) {
        const dvec3 corner((c & 1) != 0 ? box.hi.x : box.lo.x, (c & 2) != 0 ? box.hi.y : box.lo.y,
                           (c & 4) != 0 ? box.hi.z : box.lo.z);
        radius = std::max(radius, glm::length(corner - centre));
    }
    if (!(radius > 0.0) || !std::isfinite(radius)) {
        return camera;
    }
    const dvec3 dir = camera.viewDirection();
    const bool perspective = camera.projection == Projection::Perspective;
    Camera c = camera;
    c.targetMm = centre;
    if (!perspective) {
        c.eyeMm = centre - dir * std::max(camera.distanceMm(), 2.0 * radius);
        c.nearMm = 0.0;
    }
    // s is the eye distance (perspective) or the view height (orthographic); the bound fraction
    // does not increase with s, so bisect (in log s) between s_lo (>= fraction) and s_hi (<).
    const auto withS = [&](double s) {
        Camera k = c;
        if (perspective) {
            k.eyeMm = centre - dir * s;
        } else {
            k.orthoHeightMm = s;
        }
        return k;
    };
    const auto frac = [&](double s) { return boundFraction(shape, withS(s), width, height); };
    double sLo = perspective ? radius * (1.0 + 1e-9) : radius * 1e-6;
    double sHi = perspective ? radius * 4.0 : radius * 2.0;
    if (frac(sLo) < fraction) {
        return withS(sLo);  // even the nearest framing is smaller (a vanishing fov)
    }
    for (int i = 0; i < 200 && frac(sHi) >= fraction; ++i) {
        sLo = sHi;
        sHi *= 2.0;
    }
    if (frac(sHi) >= fraction) {
        return withS(sHi);  // the bound never gets smaller (an image of a few pixels)
    }
    for (int i = 0; i < 64 && sHi > sLo * (1.0 + 1e-12); ++i) {
        const double mid = std::sqrt(sLo * sHi);
        (frac(mid) >= fraction ? sLo : sHi) = mid;
    }
    return std::abs(frac(sLo) - fraction) <= std::abs(frac(sHi) - fraction) ? withS(sLo)
                                                                            : withS(sHi);
}

}  // namespace focal
