// Session <-> workbench state (see the header). The sidecar is written in world positions with
// the orbit pose's own camera and names its label volume, so `focal render` gets the same rays,
// shape and labels bit for bit; loading one brings its labels back. METHOD §0, §2, §3.
#include "app/core/session.h"

#include <algorithm>
#include <cmath>
#include <system_error>

#include "app/core/load_task.h"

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
    info.labels = sessionLabels(state);
    info.measurements = state.measurements;
    p.session = info;
    return p;
}

io::SessionInfo::Render sessionRender(RenderBackend asked, const std::string& drawnBy,
                                      const std::string& glRenderer) {
    io::SessionInfo::Render r;
    r.backend = toString(asked);
    r.drawnBy = glRenderer.empty() ? drawnBy : drawnBy + " (" + glRenderer + ")";
    return r;
}

io::SessionLabels sessionLabels(const AppState& state) {
    io::SessionLabels out;
    const LoadedLabels& labels = state.data.labels;
    if (!labels.volume) {
        return out;
    }
    if (labels.path.empty()) {
        // Built-in labels come only with the phantom (load_task's builtInLabels); `focal render`
        // rebuilds them from the phantom volume. Anything else without a file has no record.
        if (isBuiltInPhantom(state.data.path)) {
            out.source = io::SessionLabels::Source::Phantom;
        }
        return out;
    }
    // The content hash only, no path: a path can carry patient identifiers, like
    // the volume's, which is not recorded either. `focal render --labels FILE` and the Data panel
    // give the file; the hash checks it.
    out.source = io::SessionLabels::Source::File;
    out.contentHash = labels.volume->contentHash();
    return out;
}

std::string applySessionLabels(AppState& state, const io::Preset& preset,
                               const std::filesystem::path& presetPath) {
    if (!preset.session || !preset.session->labels) {
        return "";
    }
    const io::SessionLabels& record = *preset.session->labels;
    const std::string field = presetPath.string() + ": session.label_volume";
    // As applyLabelLoad reports a failed label load: volume and labels stay as they are.
    auto refuse = [&state](const std::string& why) {
        state.lastError = "labels not loaded: " + why;
        return state.lastError;
    };
    if (!state.hasVolume()) {
        return refuse(field + ": no volume is loaded to put the labels on");
    }
    const LoadedLabels& current = state.data.labels;
    const bool builtInNow = current.volume && current.path.empty();
    switch (record.source) {
        case io::SessionLabels::Source::None:
            state.labelRequest.reset();
            if (current.volume) {
                clearLabels(state);
                addMessage(state, "labels cleared (the session has none)");
            }
            return "";
        case io::SessionLabels::Source::Phantom: {
            state.labelRequest.reset();
            if (builtInNow) {
                return "";  // the phantom's own labels are current already
            }
            LoadedLabels labels = builtInLabels(state.data.path, state.data.volume);
            if (!labels.volume) {
                return refuse(field +
                              ".source \"phantom\": the built-in labels belong to the built-in "
                              "volume (phantom or phantom:WxHxD), but the volume is " +
                              state.data.name);
            }
            installLabels(state, std::move(labels));
            state.lastError.clear();
            addMessage(state, "labels: phantom labels (from the session)");
            return "";
        }
        case io::SessionLabels::Source::File:
            break;
    }
    if (record.path.empty()) {
        // A sidecar names the file by its content hash only: the current labels, or ask.
        if (current.volume && !builtInNow && current.volume->contentHash() == record.contentHash) {
            state.labelRequest.reset();
            return "";
        }
        return refuse(field + ": the session used the label volume with content hash " +
                      io::hashToHex(record.contentHash) +
                      "; load that file in the Data panel (sessions record no paths)");
    }
    const std::filesystem::path file = io::sessionLabelFile(presetPath, record);
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) {
        return refuse(field + ".path: the label file " + file.string() +
                      " does not exist (the session was saved with it)");
    }
    if (current.volume && !builtInNow && record.contentHash != 0 &&
        current.volume->contentHash() == record.contentHash &&
        std::filesystem::equivalent(current.path, file, ec)) {
        state.labelRequest.reset();
        return "";  // these labels are current already
    }
    state.labelRequest = LabelFileRequest{file.string(), record.contentHash, presetPath.string()};
    return "";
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
    if (preset.session) {  // a session brings its rulers (none in older sidecars); a preset keeps
        state.measurements = preset.session->measurements;
        state.ruler.firstMm.reset();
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
