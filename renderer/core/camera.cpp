// Camera implementation: frame construction, ray generation, projection and the parameter
// helpers (METHOD §0-§1). All math in double; float rays are rounded once at the end.
// Choices: orbit clamped 0.5 deg from the poles; zoom divides the view angle (VTK).
#include "renderer/core/camera.h"

#include <cmath>
#include <numbers>

namespace focal {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

bool finite3(const dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Rodrigues rotation of v about the unit axis k by angle a.
dvec3 rotate(const dvec3& v, const dvec3& k, double a) {
    const double c = std::cos(a);
    const double s = std::sin(a);
    return v * c + glm::cross(k, v) * s + k * (glm::dot(k, v) * (1.0 - c));
}

// Right and orthogonal up for a forward direction; falls back to a perpendicular axis when up
// is parallel to forward so that a frame always exists.
void basis(const dvec3& forward, const dvec3& up, dvec3& right, dvec3& upOrtho) {
    dvec3 r = glm::cross(forward, up);
    if (!(glm::dot(r, r) > 1e-24)) {
        const dvec3 alt = std::abs(forward.z) < 0.9 ? dvec3(0, 0, 1) : dvec3(0, 1, 0);
        r = glm::cross(forward, alt);
    }
    right = glm::normalize(r);
    upOrtho = glm::cross(right, forward);
}

}  // namespace

std::string_view toString(Projection p) {
    switch (p) {
        case Projection::Perspective:
            return "perspective";
        case Projection::Orthographic:
            return "orthographic";
    }
    return "perspective";
}

std::optional<Projection> projectionFromString(std::string_view s) {
    if (s == "perspective") {
        return Projection::Perspective;
    }
    if (s == "orthographic") {
        return Projection::Orthographic;
    }
    return std::nullopt;
}

std::string_view toString(CameraPlacement p) {
    switch (p) {
        case CameraPlacement::Explicit:
            return "explicit";
        case CameraPlacement::Anchor:
            return "anchor";
        case CameraPlacement::Fit:
            return "fit";
    }
    return "explicit";
}

std::optional<CameraPlacement> cameraPlacementFromString(std::string_view s) {
    if (s == "explicit") {
        return CameraPlacement::Explicit;
    }
    if (s == "anchor") {
        return CameraPlacement::Anchor;
    }
    if (s == "fit") {
        return CameraPlacement::Fit;
    }
    return std::nullopt;
}

dvec3 Camera::viewDirection() const {
    return safeNormalize(targetMm - eyeMm, dvec3(0.0, 1.0, 0.0));
}

double Camera::distanceMm() const {
    return glm::length(targetMm - eyeMm);
}

std::optional<std::string> Camera::validate() const {
    if (!finite3(eyeMm) || !finite3(targetMm) || !finite3(up)) {
        return std::string("eye, target and up must be finite");
    }
    const dvec3 d = targetMm - eyeMm;
    if (!(glm::dot(d, d) > 1e-18)) {
        return std::string("eye and target coincide: no view direction");
    }
    if (!(glm::dot(up, up) > 1e-18)) {
        return std::string("up is the zero vector");
    }
    const dvec3 c = glm::cross(glm::normalize(d), glm::normalize(up));
    if (!(glm::dot(c, c) > 1e-12)) {
        return std::string("up is parallel to the view direction");
    }
    if (projection == Projection::Perspective && !(fovYDeg > 0.0 && fovYDeg < 180.0)) {
        return std::string("fovYDeg must be in (0, 180)");
    }
    if (projection == Projection::Orthographic &&
        !(orthoHeightMm > 0.0 && std::isfinite(orthoHeightMm))) {
        return std::string("orthoHeightMm must be > 0");
    }
    if (!std::isfinite(nearMm)) {
        return std::string("nearMm must be finite");
    }
    return std::nullopt;
}

CameraFrame cameraFrame(const Camera& camera, int width, int height) {
    CameraFrame f;
    f.projection = camera.projection;
    f.eyeMm = camera.eyeMm;
    f.forward = camera.viewDirection();
    basis(f.forward, camera.up, f.right, f.upOrtho);
    f.width = std::max(width, 1);
    f.height = std::max(height, 1);
    f.halfHeight = camera.projection == Projection::Perspective
                       ? std::tan(0.5 * camera.fovYDeg * kDegToRad)
                       : 0.5 * camera.orthoHeightMm;
    f.halfWidth = f.halfHeight * static_cast<double>(f.width) / static_cast<double>(f.height);
    f.nearMm = camera.nearMm;
    return f;
}

Ray Camera::generateRay(float px, float py, int width, int height) const {
    return cameraFrame(*this, width, height).ray(static_cast<double>(px), static_cast<double>(py));
}

Ray Camera::generateRay(int px, int py, int width, int height) const {
    return cameraFrame(*this, width, height).ray(static_cast<double>(px), static_cast<double>(py));
}

DRay Camera::generateRay(double px, double py, int width, int height) const {
    return cameraFrame(*this, width, height).rayD(px, py);
}

ProjectedPoint project(const Camera& camera, const dvec3& worldMm, int width, int height) {
    const CameraFrame f = cameraFrame(camera, width, height);
    ProjectedPoint p;
    dvec3 rel = worldMm - f.eyeMm;
    double sx = 0.0;
    double sy = 0.0;
    if (f.projection == Projection::Orthographic) {
        rel -= f.nearMm * f.forward;
        const double z = glm::dot(rel, f.forward);
        sx = glm::dot(rel, f.right) / f.halfWidth;
        sy = glm::dot(rel, f.upOrtho) / f.halfHeight;
        p.tMm = z;
        p.inFront = z >= 0.0;
    } else {
        const double z = glm::dot(rel, f.forward);
        p.inFront = z > 0.0;
        p.tMm = glm::length(rel);
        if (p.inFront) {
            sx = glm::dot(rel, f.right) / (z * f.halfWidth);
            sy = glm::dot(rel, f.upOrtho) / (z * f.halfHeight);
        }
    }
    // Inverse of sx = 2 (px + 0.5) / W - 1 with the pixel position u = px + 0.5.
    p.pixel.x = 0.5 * (sx + 1.0) * f.width;
    p.pixel.y = 0.5 * (1.0 - sy) * f.height;
    return p;
}

Camera orbit(const Camera& camera, double yawRad, double pitchRad) {
    Camera c = camera;
    const dvec3 upAxis = safeNormalize(camera.up, dvec3(0.0, 0.0, 1.0));
    dvec3 offset = camera.eyeMm - camera.targetMm;  // target -> eye
    offset = rotate(offset, upAxis, yawRad);
    // Pitch about the screen right axis, clamped so the angle between offset and +-up stays
    // >= 0.5 deg. Positive pitch raises the eye (looks down more).
    const double len = glm::length(offset);
    if (len > 0.0) {
        const double elev = std::asin(std::clamp(glm::dot(offset / len, upAxis), -1.0, 1.0));
        const double limit = 0.5 * std::numbers::pi - 0.5 * kDegToRad;
        const double newElev = std::clamp(elev + pitchRad, -limit, limit);
        const dvec3 horiz = offset - upAxis * glm::dot(offset, upAxis);
        dvec3 right;
        dvec3 upOrtho;
        basis(-offset / len, upAxis, right, upOrtho);
        const dvec3 h = safeNormalize(horiz, glm::cross(right, upAxis));
        offset = len * (std::cos(newElev) * h + std::sin(newElev) * upAxis);
    }
    c.eyeMm = camera.targetMm + offset;
    return c;
}

Camera dolly(const Camera& camera, double factor) {
    if (!(factor > 0.0) || !std::isfinite(factor)) {
        return camera;
    }
    Camera c = camera;
    c.eyeMm = camera.targetMm + (camera.eyeMm - camera.targetMm) * factor;
    if (c.projection == Projection::Orthographic) {
        c.orthoHeightMm = camera.orthoHeightMm * factor;
    }
    return c;
}

Camera zoom(const Camera& camera, double factor) {
    if (!(factor > 0.0) || !std::isfinite(factor)) {
        return camera;
    }
    Camera c = camera;
    if (c.projection == Projection::Perspective) {
        c.fovYDeg = std::clamp(camera.fovYDeg / factor, 0.01, 179.0);
    } else {
        c.orthoHeightMm = camera.orthoHeightMm / factor;
    }
    return c;
}

Camera pan(const Camera& camera, double dxPixels, double dyPixels, int width, int height) {
    const CameraFrame f = cameraFrame(camera, width, height);
    // World mm per pixel at the target's depth.
    const double perPixel = f.projection == Projection::Perspective
                                ? 2.0 * f.halfHeight * camera.distanceMm() / f.height
                                : 2.0 * f.halfHeight / f.height;
    // The scene follows the mouse: moving it right moves the camera left.
    const dvec3 shift = (-dxPixels * perPixel) * f.right + (dyPixels * perPixel) * f.upOrtho;
    Camera c = camera;
    c.eyeMm += shift;
    c.targetMm += shift;
    return c;
}

Camera anchorCamera(const dvec3& centreMm, double radiusMm) {
    const double a = 30.0 * kDegToRad;
    const double e = 20.0 * kDegToRad;
    const dvec3 dir(std::sin(a) * std::cos(e), -std::cos(a) * std::cos(e), std::sin(e));
    const double distance = radiusMm / std::sin(15.0 * kDegToRad) * 1.02;
    Camera c;
    c.projection = Projection::Perspective;
    c.targetMm = centreMm;
    c.eyeMm = centreMm + distance * dir;
    c.up = dvec3(0.0, 0.0, 1.0);
    c.fovYDeg = 30.0;
    return zoom(c, 1.5);
}

Camera fitCamera(const Camera& camera, const dvec3& centreMm, double radiusMm, double aspect,
                 double marginFactor) {
    Camera c = camera;
    const dvec3 dir = camera.viewDirection();
    const double margin = std::max(marginFactor, 1.0);
    const double r = std::max(radiusMm, 1e-6) * margin;
    const double asp = aspect > 0.0 && std::isfinite(aspect) ? aspect : 1.0;
    c.targetMm = centreMm;
    if (c.projection == Projection::Perspective) {
        const double halfY = 0.5 * camera.fovYDeg * kDegToRad;
        const double halfX = std::atan(std::tan(halfY) * asp);
        const double half = std::min(halfY, halfX);
        c.eyeMm = centreMm - dir * (r / std::sin(half));
    } else {
        // The sphere's diameter must fit the smaller extent: height, or height * aspect.
        c.orthoHeightMm = 2.0 * r / std::min(1.0, asp);
        const double keep = std::max(camera.distanceMm(), 2.0 * r);
        c.eyeMm = centreMm - dir * keep;
        c.nearMm = 0.0;
    }
    return c;
}

Camera placeCamera(CameraPlacement placement, const Camera& relative, const dvec3& centreMm,
                   double radiusMm, double aspect) {
    switch (placement) {
        case CameraPlacement::Anchor:
            return anchorCamera(centreMm, radiusMm);
        case CameraPlacement::Fit:
            return fitCamera(relative, centreMm, radiusMm, aspect);
        case CameraPlacement::Explicit:
            break;
    }
    Camera c = relative;
    c.eyeMm = relative.eyeMm + centreMm;
    c.targetMm = relative.targetMm + centreMm;
    return c;
}

}  // namespace focal
