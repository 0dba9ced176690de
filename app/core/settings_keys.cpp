// Script `set` keys (docs/GUI.md). Numbers must parse whole and be finite; angles are degrees in
// the script and radians inside. Booleans: on/off, true/false, 1/0.
// METHOD: none (plumbing to AppState).
#include "app/core/settings_keys.h"

#include <cmath>
#include <sstream>

#include "app/core/window_presets.h"
#include "io/nearest_name.h"

namespace focal::app {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

bool parseNumber(const std::string& text, double& out) {
    std::size_t used = 0;
    try {
        out = std::stod(text, &used);
    } catch (const std::exception&) {
        return false;
    }
    return used == text.size() && std::isfinite(out);
}

bool parseBool(const std::string& text, bool& out) {
    if (text == "on" || text == "true" || text == "1") {
        out = true;
        return true;
    }
    if (text == "off" || text == "false" || text == "0") {
        out = false;
        return true;
    }
    return false;
}

}  // namespace

std::vector<std::string> settingKeys() {
    return {
        "window",       "window.width", "window.level",    "camera.view",     "camera.projection",
        "camera.yaw",   "camera.pitch", "camera.zoom",     "ui.presentation", "ui.overlays",
        "context.mode", "focal.mode",   "focal.shape",     "focal.size_mm",   "focal.enabled",
        "focal.tf",     "context.tf",   "sampling.step_mm"};
}

std::string applySetting(AppState& state, const std::string& key, const std::string& value) {
    double number = 0.0;
    if (key == "window") {
        if (const WindowPreset* preset = findWindowPreset(value)) {
            state.edit.window = preset->window;
            return "";
        }
        std::istringstream in(value);
        std::string w, l, extra;
        double width = 0.0, level = 0.0;
        if ((in >> w >> l) && !(in >> extra) && parseNumber(w, width) && parseNumber(l, level) &&
            width > 0.0) {
            state.edit.window = {width, level};
            return "";
        }
        return "window: expected a preset (abdomen, liver, bone, lung) or `WIDTH LEVEL` with "
               "WIDTH > 0, got `" +
               value + "`";
    }
    if (key == "window.width" || key == "window.level") {
        if (!parseNumber(value, number) || (key == "window.width" && !(number > 0.0))) {
            return key + ": expected a finite number" +
                   (key == "window.width" ? std::string(" > 0") : std::string()) + ", got `" +
                   value + "`";
        }
        (key == "window.width" ? state.edit.window.width : state.edit.window.level) = number;
        return "";
    }
    if (key == "camera.view") {
        for (StandardView v :
             {StandardView::Anterior, StandardView::Posterior, StandardView::Left,
              StandardView::Right, StandardView::Superior, StandardView::Inferior}) {
            if (value == toString(v)) {
                state.orbit.setStandardView(v);
                return "";
            }
        }
        return "camera.view: expected anterior, posterior, left, right, superior or inferior, got "
               "`" +
               value + "`";
    }
    if (key == "camera.projection") {
        const auto p = projectionFromString(value);
        if (!p) {
            return "camera.projection: expected perspective or orthographic, got `" + value + "`";
        }
        state.orbit.pose().orthographic = *p == Projection::Orthographic;
        return "";
    }
    if (key == "camera.yaw" || key == "camera.pitch" || key == "camera.zoom") {
        if (!parseNumber(value, number)) {
            return key + ": expected a finite number, got `" + value + "`";
        }
        if (key == "camera.zoom") {
            state.orbit.zoom(number);
        } else if (key == "camera.yaw") {
            state.orbit.pose().yawRad = number * kDegToRad;
        } else {
            state.orbit.pose().pitchRad = 0.0;
            state.orbit.orbit(0.0, number * kDegToRad / state.orbit.limits().radiansPerPixel);
        }
        return "";
    }
    if (key == "ui.presentation" || key == "ui.overlays") {
        bool on = false;
        if (!parseBool(value, on)) {
            return key + ": expected on or off, got `" + value + "`";
        }
        (key == "ui.presentation" ? state.ui.presentation : state.ui.overlays) = on;
        return "";
    }
    RenderScene& scene = state.edit.scene;
    if (key == "context.mode") {
        const auto m = contextModeFromString(value);
        if (!m) {
            return key + ": expected one of " + validNames<ContextMode>() + ", got `" + value + "`";
        }
        scene.settings.context.mode = *m;
        ++state.sceneVersion;
        return "";
    }
    if (key == "focal.mode") {
        const auto m = focalModeFromString(value);
        if (!m) {
            return key + ": expected one of " + validNames<FocalMode>() + ", got `" + value + "`";
        }
        scene.settings.focal.mode = *m;
        ++state.sceneVersion;
        return "";
    }
    if (key == "focal.shape") {
        const auto k = shapeKindFromString(value);
        if (!k) {
            return key + ": expected sphere, ellipsoid, box, cylinder or wedge, got `" + value +
                   "`";
        }
        ShapeParams params = shapeParamsFor(*k);
        scene.focal.setParams(params);
        ++state.sceneVersion;
        return "";
    }
    if (key == "sampling.step_mm" && value == "auto") {
        scene.settings.sampling.stepAuto = true;
        ++state.sceneVersion;
        return "";
    }
    if (key == "focal.size_mm" || key == "sampling.step_mm") {
        if (!parseNumber(value, number) || !(number > 0.0)) {
            return key + ": expected a number > 0 (mm)" +
                   (key == "sampling.step_mm" ? std::string(" or auto") : std::string()) +
                   ", got `" + value + "`";
        }
        if (key == "focal.size_mm") {
            Pose pose = scene.focal.pose();
            pose.sizeMm = dvec3(number);
            scene.focal.setPose(pose);
        } else {
            scene.settings.sampling.stepMm = float(number);
            scene.settings.sampling.stepAuto = false;
        }
        ++state.sceneVersion;
        return "";
    }
    if (key == "focal.tf" || key == "context.tf") {
        TransferFunction tf;
        if (value == "soft-tissue") {
            tf = tfPresetSoftTissue();
        } else if (value == "vessels") {
            tf = tfPresetContrastVessels();
        } else if (value == "bone") {
            tf = tfPresetBone();
        } else {
            return key + ": expected soft-tissue, vessels or bone, got `" + value + "`";
        }
        (key == "focal.tf" ? scene.focalTf : scene.contextTf) = tf;
        ++state.sceneVersion;
        return "";
    }
    if (key == "focal.enabled") {
        bool on = false;
        if (!parseBool(value, on)) {
            return key + ": expected on or off, got `" + value + "`";
        }
        scene.settings.focal.enabled = on;
        ++state.sceneVersion;
        return "";
    }
    std::string keys;
    for (const std::string& k : settingKeys()) {
        keys += (keys.empty() ? "" : ", ") + k;
    }
    return "unknown setting `" + key + "`" + io::didYouMean(key, settingKeys()) +
           " (known: " + keys + ")";
}

}  // namespace focal::app
