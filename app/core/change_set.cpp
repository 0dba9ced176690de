// ChangeSet classification (METHOD §7). The renderer's per-pixel code reads the focal shape,
// focal TF and focal settings only on rays that meet the focal shape (segments, focal mode,
// outline rim), so those changes are FocalOnly; every other input can change any pixel.
#include "app/core/change_set.h"

namespace focal::app {

std::string_view toString(ChangeKind k) {
    switch (k) {
        case ChangeKind::Nothing:
            return "nothing";
        case ChangeKind::FocalOnly:
            return "focal";
        case ChangeKind::Everything:
            break;
    }
    return "everything";
}

std::optional<FocalShape> drawnShape(const RenderRequest& r) {
    if (!r.scene.settings.focal.enabled || r.scene.focal.isEmpty()) {
        return std::nullopt;
    }
    return r.scene.focal;
}

ChangeSet diffRequests(const RenderRequest& before, const RenderRequest& after) {
    ChangeSet out;
    const RenderSettings& a = before.scene.settings;
    const RenderSettings& b = after.scene.settings;
    const char* reason = nullptr;
    if (before.volume != after.volume) {
        reason = "volume";
    } else if (before.labels != after.labels) {
        reason = "labels";  // label objects of either TF may now match other voxels
    } else if (before.width != after.width || before.height != after.height) {
        reason = "image size";
    } else if (!(before.camera == after.camera)) {
        reason = "camera";
    } else if (!(before.scene.features == after.scene.features)) {
        reason = "features";
    } else if (!(a.sampling == b.sampling)) {
        reason = "sampling";
    } else if (!(a.context == b.context)) {
        reason = "context";
    } else if (!(a.skip == b.skip)) {
        reason = "skip";
    } else if (!(a.lighting == b.lighting)) {
        reason = "lighting";
    } else if (a.debug != b.debug) {
        reason = "debug view";
    } else if (!sameForRendering(before.scene.contextTf, after.scene.contextTf)) {
        reason = "context tf";
    }
    if (reason != nullptr) {
        out.reason = reason;
        return out;
    }
    out.oldShape = drawnShape(before);
    out.newShape = drawnShape(after);
    const bool focalChanged = !(a.focal == b.focal) || !(before.scene.focal == after.scene.focal) ||
                              !sameForRendering(before.scene.focalTf, after.scene.focalTf);
    // With no focal region before or after, focal edits reach no pixel.
    const bool anyShape = out.oldShape.has_value() || out.newShape.has_value();
    out.kind = focalChanged && anyShape ? ChangeKind::FocalOnly : ChangeKind::Nothing;
    if (out.kind == ChangeKind::Nothing) {
        out.oldShape.reset();
        out.newShape.reset();
    }
    return out;
}

}  // namespace focal::app
