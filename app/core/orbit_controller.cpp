// OrbitController math. Angles in radians, lengths in mm.
// Pitch clamped to +-89.9 deg: at the pole `up` would be undefined (looking along +-z).
// Pan scale: mm per pixel at the target's depth = visible height at that depth / viewport height.
#include "app/core/orbit_controller.h"

#include <algorithm>
#include <cmath>

namespace focal::app {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxPitch = 89.9 * kPi / 180.0;
}  // namespace

const char* toString(StandardView view) {
    switch (view) {
        case StandardView::Anterior:
            return "anterior";
        case StandardView::Posterior:
            return "posterior";
        case StandardView::Left:
            return "left";
        case StandardView::Right:
            return "right";
        case StandardView::Superior:
            return "superior";
        case StandardView::Inferior:
            return "inferior";
    }
    return "anterior";
}

double OrbitPose::orthoHeightMm() const {
    return 2.0 * distanceMm * std::tan(0.5 * fovYRad);
}

dvec3 OrbitPose::forward() const {
    // Eye direction from the target: yaw 0 puts the eye at -y (anterior in LPS).
    const dvec3 fromTarget(std::sin(yawRad) * std::cos(pitchRad),
                           -std::cos(yawRad) * std::cos(pitchRad), std::sin(pitchRad));
    return -fromTarget;
}

dvec3 OrbitPose::eyeMm() const {
    return targetMm - distanceMm * forward();
}

dvec3 OrbitPose::right() const {
    const dvec3 f = forward();
    return glm::normalize(glm::cross(f, dvec3(0.0, 0.0, 1.0)));
}

dvec3 OrbitPose::up() const {
    return glm::normalize(glm::cross(right(), forward()));
}

Camera OrbitPose::toCamera() const {
    Camera camera;
    camera.projection = orthographic ? Projection::Orthographic : Projection::Perspective;
    camera.eyeMm = eyeMm();
    camera.targetMm = targetMm;
    camera.up = up();
    camera.fovYDeg = fovYRad * 180.0 / kPi;
    camera.orthoHeightMm = orthoHeightMm();
    // Orthographic rays start behind the target far enough to see the whole volume.
    camera.nearMm = 0.0;
    return camera;
}

OrbitPose orbitPoseFromCamera(const Camera& camera) {
    OrbitPose pose;
    pose.targetMm = camera.targetMm;
    pose.distanceMm = std::max(camera.distanceMm(), 1e-3);
    const dvec3 fromTarget = -camera.viewDirection();
    pose.pitchRad =
        std::clamp(std::asin(std::clamp(fromTarget.z, -1.0, 1.0)), -kMaxPitch, kMaxPitch);
    pose.yawRad = std::atan2(fromTarget.x, -fromTarget.y);
    pose.orthographic = camera.projection == Projection::Orthographic;
    pose.fovYRad = pose.orthographic ? 2.0 * std::atan(0.5 * camera.orthoHeightMm / pose.distanceMm)
                                     : camera.fovYDeg * kPi / 180.0;
    return pose;
}

void OrbitController::orbit(double dxPx, double dyPx) {
    m_pose.yawRad -= dxPx * m_limits.radiansPerPixel;
    m_pose.yawRad = std::remainder(m_pose.yawRad, 2.0 * kPi);
    m_pose.pitchRad =
        std::clamp(m_pose.pitchRad + dyPx * m_limits.radiansPerPixel, -kMaxPitch, kMaxPitch);
}

void OrbitController::zoom(double steps) {
    const double d = m_pose.distanceMm * std::pow(m_limits.zoomPerWheelStep, steps);
    m_pose.distanceMm = std::clamp(d, m_limits.minDistanceMm, m_limits.maxDistanceMm);
}

void OrbitController::pan(double dxPx, double dyPx, double viewportHeightPx) {
    if (!(viewportHeightPx > 0.0)) {
        return;
    }
    const double mmPerPx = m_pose.orthoHeightMm() / viewportHeightPx;
    // Dragging right moves the scene right: the target moves left.
    m_pose.targetMm += (-dxPx * mmPerPx) * m_pose.right() + (dyPx * mmPerPx) * m_pose.up();
}

void OrbitController::reset(const dvec3& centreMm, double radiusMm) {
    const double r = std::max(radiusMm, 1.0);
    m_pose.targetMm = centreMm;
    m_pose.distanceMm = std::clamp(r / std::sin(0.5 * m_pose.fovYRad), m_limits.minDistanceMm,
                                   m_limits.maxDistanceMm);
    m_pose.yawRad = 0.0;
    m_pose.pitchRad = 0.0;
}

void OrbitController::setStandardView(StandardView view) {
    switch (view) {
        case StandardView::Anterior:
            m_pose.yawRad = 0.0;
            m_pose.pitchRad = 0.0;
            break;
        case StandardView::Posterior:
            m_pose.yawRad = kPi;
            m_pose.pitchRad = 0.0;
            break;
        case StandardView::Left:  // eye at +x (patient left)
            m_pose.yawRad = 0.5 * kPi;
            m_pose.pitchRad = 0.0;
            break;
        case StandardView::Right:
            m_pose.yawRad = -0.5 * kPi;
            m_pose.pitchRad = 0.0;
            break;
        case StandardView::Superior:
            m_pose.yawRad = 0.0;
            m_pose.pitchRad = kMaxPitch;
            break;
        case StandardView::Inferior:
            m_pose.yawRad = 0.0;
            m_pose.pitchRad = -kMaxPitch;
            break;
    }
}

}  // namespace focal::app
