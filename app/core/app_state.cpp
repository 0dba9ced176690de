// AppState transitions (docs/GUI.md). The cursor is clamped to the volume box in index space
// so that a click outside the image cannot push the slices outside the data.
// METHOD §0: indexFromWorld / worldFromIndex of the volume.
#include "app/core/app_state.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>

namespace focal::app {

void installVolume(AppState& state, LoadedVolume loaded) {
    state.data = std::move(loaded);
    state.labelRequest.reset();  // a session's label file was asked for the previous volume
    state.measurements.clear();  // world points of the previous volume
    state.ruler.firstMm.reset();
    const Volume& volume = *state.data.volume;
    state.edit.window = defaultWindow(volume, state.data.histogram);
    for (SliceView v : kSliceViews) {
        state.sliceState(v) = SliceViewState{};
    }
    setCursor(state, volume.centreWorld());
    state.orbit.reset(volume.centreWorld(), volume.boundingRadiusMm());
    // A focal sphere of 1/4 of the volume's diameter at the centre: visible on any volume.
    Pose pose = state.edit.scene.focal.pose();
    pose.centreMm = volume.centreWorld();
    pose.sizeMm = dvec3(0.5 * volume.boundingRadiusMm());
    state.edit.scene.focal.setPose(pose);
    ++state.sceneVersion;
    auto& recent = state.recentFiles;
    recent.erase(std::remove(recent.begin(), recent.end(), state.data.path), recent.end());
    recent.insert(recent.begin(), state.data.path);
    if (recent.size() > AppState::kMaxRecent) {
        recent.resize(AppState::kMaxRecent);
    }
}

void installLabels(AppState& state, LoadedLabels labels) {
    state.data.labels = std::move(labels);
    ++state.sceneVersion;
}

void clearLabels(AppState& state) {
    state.data.labels = LoadedLabels{};
    ++state.sceneVersion;
}

void setCursor(AppState& state, const dvec3& worldMm) {
    if (!state.hasVolume()) {
        state.edit.cursorWorldMm = worldMm;
        return;
    }
    const Volume& volume = *state.data.volume;
    const Box3 box = volume.indexBox();
    dvec3 index = volume.indexFromWorld(worldMm);
    for (int a = 0; a < 3; ++a) {
        index[a] = std::clamp(index[a], double(box.lo[a]), double(box.hi[a]));
    }
    state.edit.cursorWorldMm = volume.worldFromIndex(index);
    for (SliceView v : kSliceViews) {
        const SliceAxes axes = sliceAxes(volume.geometry(), v);
        state.sliceState(v).slice = sliceContaining(volume, axes, state.edit.cursorWorldMm);
    }
}

void placeFocalAtCursor(AppState& state) {
    Pose pose = state.edit.scene.focal.pose();
    pose.centreMm = state.edit.cursorWorldMm;
    state.edit.scene.focal.setPose(pose);
    ++state.sceneVersion;
}

void moveFocalOnScreen(AppState& state, double dxPx, double dyPx, double viewportHeightPx) {
    if (!(viewportHeightPx > 0.0)) {
        return;
    }
    const OrbitPose& cam = state.orbit.pose();
    Pose pose = state.edit.scene.focal.pose();
    // mm per pixel at the shape centre's depth (perspective) or of the orthographic view.
    const double depth = glm::dot(pose.centreMm - cam.eyeMm(), cam.forward());
    const double heightMm = cam.orthographic
                                ? cam.orthoHeightMm()
                                : 2.0 * std::max(depth, 1e-6) * std::tan(0.5 * cam.fovYRad);
    const double mmPerPx = heightMm / viewportHeightPx;
    pose.centreMm += (dxPx * mmPerPx) * cam.right() - (dyPx * mmPerPx) * cam.up();
    state.edit.scene.focal.setPose(pose);
    ++state.sceneVersion;
}

std::array<dvec3, 6> focalHandlePoints(const FocalShape& shape) {
    const Pose& pose = shape.pose();
    dvec3 half = 0.5 * pose.sizeMm;
    if (shape.kind() == ShapeKind::Sphere) {
        half = dvec3(half.x);
    }
    const dmat3 rot = glm::mat3_cast(pose.rotation);
    std::array<dvec3, 6> out;
    for (int a = 0; a < 3; ++a) {
        out[std::size_t(2 * a)] = pose.centreMm + half[a] * rot[a];
        out[std::size_t(2 * a + 1)] = pose.centreMm - half[a] * rot[a];
    }
    return out;
}

void resizeFocalWithHandle(AppState& state, int handle, double dxPx, double dyPx,
                           const Camera& camera, int widthPx, int heightPx) {
    if (handle < 0 || handle > 5) {
        return;
    }
    FocalShape& shape = state.edit.scene.focal;
    const std::array<dvec3, 6> points = focalHandlePoints(shape);
    const ProjectedPoint c = project(camera, shape.pose().centreMm, widthPx, heightPx);
    const ProjectedPoint h = project(camera, points[std::size_t(handle)], widthPx, heightPx);
    const dvec2 axisPx = h.pixel - c.pixel;
    const double lenPx = glm::length(axisPx);
    if (!c.inFront || !h.inFront || !(lenPx > 1.0)) {
        return;  // the axis points at the viewer: no screen direction to drag along
    }
    Pose pose = shape.pose();
    const int axis = handle / 2;
    const double halfMm = glm::length(points[std::size_t(handle)] - pose.centreMm);
    const double alongPx = glm::dot(dvec2(dxPx, dyPx), axisPx / lenPx);
    const double newHalf = std::max(0.25, halfMm + alongPx * halfMm / lenPx);
    if (shape.kind() == ShapeKind::Sphere) {
        pose.sizeMm = dvec3(2.0 * newHalf);
    } else {
        pose.sizeMm[axis] = 2.0 * newHalf;
    }
    shape.setPose(pose);
    ++state.sceneVersion;
}

void addMessage(AppState& state, std::string message) {
    state.messages.push_back(std::move(message));
    if (state.messages.size() > 200) {
        state.messages.erase(state.messages.begin());
    }
}

}  // namespace focal::app
