// OrbitController: mouse/keyboard gestures -> an orbit camera pose (target, distance, yaw, pitch),
// plus reset and the six standard patient views. No ImGui inside, so the math is unit-tested.
// LPS world; yaw about +z (superior), pitch towards +z clamped to +-89.9 deg so `up` stays defined.
#pragma once

#include "renderer/core/camera.h"
#include "renderer/core/math.h"

namespace focal::app {

enum class StandardView { Anterior, Posterior, Left, Right, Superior, Inferior };
const char* toString(StandardView view);

struct OrbitPose {
    dvec3 targetMm{0.0};
    double distanceMm = 500.0;
    double yawRad = 0.0;    // 0: eye on the anterior side (-y), looking towards +y
    double pitchRad = 0.0;  // > 0: eye above the target (+z)
    bool orthographic = false;
    double fovYRad = 0.5235987755982988;  // 30 deg
    // Orthographic: the visible height follows the distance so zoom works the same in both.
    double orthoHeightMm() const;
    dvec3 eyeMm() const;
    dvec3 forward() const;  // unit, eye -> target
    dvec3 up() const;       // unit, orthogonal to forward
    dvec3 right() const;    // unit, forward x up
    // The renderer's camera for this pose (renderer/core/camera.h).
    Camera toCamera() const;
    bool operator==(const OrbitPose&) const = default;
};

// The orbit pose closest to `camera` (loading a preset): same target, distance, view direction,
// projection and visible height; the turntable keeps up = +z, so a camera roll is dropped.
OrbitPose orbitPoseFromCamera(const Camera& camera);

struct OrbitLimits {
    double radiansPerPixel = 0.01;
    double zoomPerWheelStep = 0.9;  // distance factor per wheel notch towards the target
    double minDistanceMm = 1.0;
    double maxDistanceMm = 1.0e5;
};

class OrbitController {
public:
    OrbitPose& pose() { return m_pose; }
    const OrbitPose& pose() const { return m_pose; }
    const OrbitLimits& limits() const { return m_limits; }

    // Left drag: screen x turns about world +z, screen y tilts.
    void orbit(double dxPx, double dyPx);
    // Wheel: steps > 0 move the eye closer (geometric, so n steps in and n out cancel).
    void zoom(double steps);
    // Middle/right drag: the target follows the cursor, so a point at the target's depth stays
    // under the mouse (perspective) or exactly under it (orthographic).
    void pan(double dxPx, double dyPx, double viewportHeightPx);
    // Frames a sphere of radius `radiusMm` around `centreMm` so that it fills the view height.
    void reset(const dvec3& centreMm, double radiusMm);
    void setStandardView(StandardView view);

private:
    OrbitPose m_pose;
    OrbitLimits m_limits;
};

}  // namespace focal::app
