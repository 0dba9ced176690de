// Camera: pose + perspective/orthographic intrinsics as plain data; rays through pixel centres,
// projection of world points to pixels, orbit/zoom/pan/placement (METHOD §0-§1,
// §6). Choices: pixel (0,0) is the top-left pixel; rays are built in double and rounded once to
// float.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "renderer/core/math.h"

namespace focal {

enum class Projection : std::uint8_t { Perspective, Orthographic };
std::string_view toString(Projection p);  // "perspective", "orthographic"
std::optional<Projection> projectionFromString(std::string_view s);

// How a preset places its camera relative to the volume (resolved by placeCamera()).
// Explicit: eye/target/up as given (relative to the volume centre in presets). Anchor: the
// VTK-parity anchor frame (anchorCamera). Fit: keep the view direction, fov and projection;
// choose the distance so the volume's bounding sphere fills the view.
enum class CameraPlacement : std::uint8_t { Explicit, Anchor, Fit };
std::string_view toString(CameraPlacement p);  // "explicit", "anchor", "fit"
std::optional<CameraPlacement> cameraPlacementFromString(std::string_view s);

// All positions in world mm (patient frame, LPS). The view direction is target - eye.
struct Camera {
    Projection projection = Projection::Perspective;
    dvec3 eyeMm{0.0, -500.0, 0.0};
    dvec3 targetMm{0.0, 0.0, 0.0};
    dvec3 up{0.0, 0.0, 1.0};     // need not be orthogonal to the view direction
    double fovYDeg = 30.0;       // perspective: full vertical view angle, (0, 180)
    double orthoHeightMm = 200;  // orthographic: full vertical extent of the view, > 0
    // Orthographic: rays start on the plane eye + nearMm * forward and t is measured from it.
    // Perspective: rays start at the eye (t = distance from the eye); nearMm is not used.
    double nearMm = 0.0;

    // Unit vector from eye to target (+y when eye == target).
    dvec3 viewDirection() const;
    double distanceMm() const;  // |target - eye|

    // Ray through the centre of pixel (px, py) of a width x height image: screen position
    // (px + 0.5, py + 0.5), x to the right, y downwards (row 0 = top row). |d| = 1.
    // Non-integer px/py address sub-pixel positions (px = -0.5 is the left image edge).
    Ray generateRay(float px, float py, int width, int height) const;
    Ray generateRay(int px, int py, int width, int height) const;
    DRay generateRay(double px, double py, int width, int height) const;  // reference mode

    // Empty when the camera is unusable (zero view direction, up parallel to it, bad fov/height,
    // non-finite values).
    std::optional<std::string> validate() const;
    bool operator==(const Camera&) const = default;
};

// Orthonormal camera frame and the per-image constants, precomputed once per frame so that a
// renderer builds each pixel's ray with a few multiply-adds. Built by Camera::frame().
struct CameraFrame {
    Projection projection = Projection::Perspective;
    dvec3 eyeMm{0.0};
    dvec3 forward{0.0, 1.0, 0.0};
    dvec3 right{1.0, 0.0, 0.0};
    dvec3 upOrtho{0.0, 0.0, 1.0};
    double halfHeight = 1.0;  // tan(fovY/2) (perspective) or orthoHeight/2 mm (orthographic)
    double halfWidth = 1.0;   // halfHeight * width / height
    double nearMm = 0.0;
    int width = 1;
    int height = 1;

    // Screen offsets of pixel position (px + 0.5, py + 0.5) in [-1, 1].
    DRay rayD(double px, double py) const {
        const double sx = 2.0 * (px + 0.5) / width - 1.0;
        const double sy = 1.0 - 2.0 * (py + 0.5) / height;
        if (projection == Projection::Orthographic) {
            DRay r;
            r.origin =
                eyeMm + nearMm * forward + (sx * halfWidth) * right + (sy * halfHeight) * upOrtho;
            r.direction = forward;
            return r;
        }
        DRay r;
        r.origin = eyeMm;
        r.direction =
            glm::normalize(forward + (sx * halfWidth) * right + (sy * halfHeight) * upOrtho);
        return r;
    }
    Ray ray(double px, double py) const {
        const DRay d = rayD(px, py);
        return Ray{vec3(d.origin), vec3(d.direction)};
    }
};

CameraFrame cameraFrame(const Camera& camera, int width, int height);

// A world point on screen: pixel coordinates in the convention of generateRay (the centre of
// pixel (i, j) is at (i + 0.5, j + 0.5)), and the ray parameter t of the point along the ray
// through that pixel (mm; from the eye or the orthographic near plane). inFront is false for a
// perspective point at or behind the eye plane (its pixel is then meaningless).
struct ProjectedPoint {
    glm::dvec2 pixel{0.0};
    double tMm = 0.0;
    bool inFront = false;
};
ProjectedPoint project(const Camera& camera, const dvec3& worldMm, int width, int height);

// ---- Parameter helpers (pure math; the GUI's controller maps mouse input onto them) ----

// Turntable orbit about the target: yaw about the camera's up axis, pitch about the screen
// right axis, both in radians. Pitch is clamped so the view direction stays at least 0.5 deg
// from +-up (no flip). Distance, target, up and intrinsics are unchanged.
Camera orbit(const Camera& camera, double yawRad, double pitchRad);
// Move the eye along the view direction: distance *= factor (factor > 0; < 1 moves closer).
// Orthographic cameras scale orthoHeightMm by the same factor (the same apparent zoom).
Camera dolly(const Camera& camera, double factor);
// Lens zoom (VTK's Zoom): fovY /= factor (clamped to (0.01, 179) deg); orthographic cameras
// divide orthoHeightMm by factor. The eye does not move.
Camera zoom(const Camera& camera, double factor);
// Translate eye and target in the screen plane so that the point at the target's depth moves
// by (dxPixels, dyPixels) on a width x height image (x right, y down): "grab and drag".
Camera pan(const Camera& camera, double dxPixels, double dyPixels, int width, int height);

// The VTK-parity anchor camera: perspective, looking at centreMm from
// distance radiusMm / sin(15 deg) * 1.02 along (sin a cos e, -cos a cos e, sin e), a = 30 deg,
// e = 20 deg, up +z, view angle 30 deg zoomed by 1.5 (fovY = 20 deg).
Camera anchorCamera(const dvec3& centreMm, double radiusMm);
// Keep the view direction, up, projection and fov of `camera`, aim it at centreMm and choose the
// distance (perspective) or orthoHeightMm (orthographic) so that a sphere of radiusMm fits the
// smaller of the vertical and horizontal view with marginFactor (>= 1) to spare.
Camera fitCamera(const Camera& camera, const dvec3& centreMm, double radiusMm, double aspect,
                 double marginFactor = 1.05);
// Resolve a preset camera: `relative` has eye/target relative to the volume centre.
// Explicit adds centreMm; Anchor ignores `relative`; Fit uses its direction, up and intrinsics.
Camera placeCamera(CameraPlacement placement, const Camera& relative, const dvec3& centreMm,
                   double radiusMm, double aspect);

}  // namespace focal
