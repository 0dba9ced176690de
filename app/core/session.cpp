// Session <-> workbench state (see the header). The sidecar is written in world positions with
// the orbit pose's own camera, so `focal render` gets the same rays and shape bit for bit.
// METHOD §0 (frames), §2 (features), §3 (TFs); the image size is the 3D view's pixel size.
#include "app/core/session.h"

#include <algorithm>
#include <cmath>
#include <system_error>

#ifndef FOCAL_VERSION
#define FOCAL_VERSION "unknown"
#endif

namespace focal::app {

std::string programVersion() {
    return std::string("focal ") + FOCAL_VERSION;
}

io::Preset sessionPreset(const AppState& state, int widthPx, int heightPx, const vec3& background) {
    io::Preset p;
    const RenderScene& scene = state.edit.scene;
    p.name = "workbench session";
    p.description = "written by the workbench; `focal render VOLUME --preset THIS` reproduces it";
    p.settings = scene.settings;
    p.features = scene.features;
    p.contextTf = scene.contextTf;
    p.focalTf = scene.focalTf;
    p.focalShape = scene.focal;
    p.positions = io::PositionFrame::World;
    p.cameraPlacement = CameraPlacement::Explicit;
    p.camera = state.orbit.pose().toCamera();
    p.image.width = std::max(1, widthPx);
    p.image.height = std::max(1, heightPx);
    p.image.background = background;
    io::SessionInfo info;
    info.program = programVersion();
    if (state.hasVolume()) {
        const Volume& v = *state.data.volume;
        info.volumeHash = v.contentHash();
        info.volumeDims = {v.dims().x, v.dims().y, v.dims().z};
        info.volumeSpacingMm = v.spacingMm();
    }
    p.session = info;
    return p;
}

std::vector<std::string> applyPreset(AppState& state, const io::Preset& preset,
                                     double viewportAspect) {
    std::vector<std::string> warnings;
    RenderScene& scene = state.edit.scene;
    scene.settings = preset.settings;
    scene.features = preset.features;
    scene.contextTf = preset.contextTf;
    scene.focalTf = preset.focalTf;
    if (!state.hasVolume()) {
        ++state.sceneVersion;
        return warnings;
    }
    const Volume& volume = *state.data.volume;
    if (std::optional<FocalShape> shape = io::resolveFocalShape(preset, volume)) {
        scene.focal = *shape;
    } else {
        scene.settings.focal.enabled = false;  // a preset without a shape has no focal region
    }
    const double aspect = viewportAspect > 0.0 ? viewportAspect : 1.0;
    const Camera camera = io::resolveCamera(preset, volume, aspect);
    state.orbit.pose() = orbitPoseFromCamera(camera);
    const dvec3 f = camera.viewDirection();
    const dvec3 upOrtho = camera.up - glm::dot(camera.up, f) * f;
    if (glm::length(upOrtho) > 0.0 &&
        glm::dot(glm::normalize(upOrtho), state.orbit.pose().up()) < 0.999) {
        warnings.push_back("the preset's camera is rolled; the workbench keeps up = +z");
    }
    const std::string mismatch = io::checkSessionVolume(preset, volume);
    if (!mismatch.empty()) {
        warnings.push_back(mismatch);
    }
    ++state.sceneVersion;
    return warnings;
}

std::filesystem::path sidecarPath(const std::filesystem::path& png) {
    std::filesystem::path out = png;
    out.replace_extension(".session.json");
    return out;
}

std::vector<std::filesystem::path> listPresetFiles(const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> out;
    std::error_code ec;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        if (it->path().extension() == ".json" && it->is_regular_file(ec)) {
            out.push_back(it->path());
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

double turntableYawRad(double startYawRad, int frame, int frames) {
    constexpr double kTwoPi = 6.283185307179586;
    return startYawRad + kTwoPi * double(frame) / double(std::max(1, frames));
}

}  // namespace focal::app
