// Features, Transfer functions, Presets and A/B panels (docs/GUI.md): edit RenderScene
// (features, TFs), load and save presets/sessions (label volume included) through app/core/session,
// and set up the A/B comparison. Tooltips name unit and METHOD section; paper figures come first.
#include <imgui.h>

#include <algorithm>
#include <string>

#include "app/core/session.h"
#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"
#include "io/io_error.h"
#include "io/preset_io.h"
#include "renderer/features/noise_estimate.h"

namespace focal::app {

namespace {

bool isPaperFigure(const std::filesystem::path& p) {
    return p.filename().string().rfind("paper-fig", 0) == 0;
}

// The automatic tau of the current volume and settings, as the feature build computes it (the
// same function): worked out again only when they change, since the noise estimate reads the
// whole volume (tens of ms on a CT), not every frame.
const AutoTau& shownAutoTau(const VolumePtr& volume, const FeatureSettings& f) {
    static VolumePtr forVolume;
    static FeatureSettings forSettings;
    static AutoTau value;
    if (volume != forVolume || !(f == forSettings)) {
        forVolume = volume;
        forSettings = f;
        value = volume ? autoTau(*volume, f) : AutoTau{};
    }
    return value;
}

}  // namespace

bool drawFeaturesPanel(AppState& state) {
    FeatureSettings& f = state.edit.scene.features;
    bool changed = enumCombo(
        "operator", f.gradientOperator,
        {GradientOperator::ZuckerHummel, GradientOperator::Central, GradientOperator::Sobel});
    itemTooltip("3x3x3 gradient operator: zh (Zucker-Hummel), central, sobel (METHOD §2).");
    changed |= ImGui::DragScalar("sigma mm", ImGuiDataType_Double, &f.sigmaMm, 0.02f, nullptr,
                                 nullptr, "%.2f");
    f.sigmaMm = std::clamp(f.sigmaMm, 0.0, 100.0);
    itemTooltip("Gaussian pre-smoothing scale in mm; 0 = off (METHOD §2).");
    changed |=
        enumCombo("tau mode", f.tauMode, {TauMode::Absolute, TauMode::Percentile, TauMode::Auto});
    itemTooltip(
        "tau as value/mm (absolute), a percentile of |g|, or (auto) k times the estimated noise "
        "of |g|: tau = k * sigma_n * operator gain (METHOD §2, docs/FEATURES.md).");
    const double tauMax = f.tauMode == TauMode::Percentile ? 100.0 : 1.0e6;
    changed |=
        ImGui::DragScalar("tau", ImGuiDataType_Double, &f.tau, 0.5f, nullptr, nullptr, "%.2f");
    f.tau = std::clamp(f.tau, 0.0, tauMax);
    itemTooltip(
        "Boundary threshold on |g|: HU/mm, a percentile, or (auto) k, 0 = the default k; 0 "
        "absolute reproduces the paper (METHOD §2 mask).");
    if (f.tauMode == TauMode::Auto && state.data.volume) {
        const AutoTau& a = shownAutoTau(state.data.volume, f);
        const char* unit = state.data.volume->info().valueUnit.c_str();
        ImGui::Text("noise %.3g %s -> tau %.3g %s/mm", a.noise.sigma, unit, a.tauHigh, unit);
        itemTooltip(
            "sigma_n: the estimated image noise (in-plane voxel pairs >= 3 mm apart, soft "
            "tissue); tau = k * sigma_n * the operator's noise gain at this sigma and spacing.");
        if (f.hysteresis) {
            ImGui::Text("tau low %.3g %s/mm", a.tauLow, unit);
        }
    }
    changed |= ImGui::Checkbox("hysteresis", &f.hysteresis);
    itemTooltip("Two thresholds: voxels above tau_low connected to ones above tau (METHOD §2).");
    if (f.hysteresis) {
        changed |= ImGui::DragScalar("tau low", ImGuiDataType_Double, &f.tauLow, 0.5f, nullptr,
                                     nullptr, "%.2f");
        f.tauLow = std::clamp(f.tauLow, 0.0, f.tau);
        itemTooltip("Hysteresis low threshold, same unit as tau (METHOD §2).");
    }
    changed |= enumCombo("contour source", f.contourSource,
                         {ContourSource::Value, ContourSource::GradientMagnitude});
    itemTooltip("What the dmip contour volume holds on the mask: the value or |g| (METHOD §2).");
    return changed;
}

bool drawTfPanel(AppState& state, TfPanelState& ui) {
    ImGui::RadioButton("context TF", &ui.tab, 0);
    ImGui::SameLine();
    ImGui::RadioButton("focal TF", &ui.tab, 1);
    itemTooltip(
        "Separate transfer functions outside and inside the focal region (METHOD §3, "
        "§6).");
    RenderScene& scene = state.edit.scene;
    const std::vector<LabelCount>* labels =
        state.data.labels.volume ? &state.data.labels.present : nullptr;
    if (ui.tab == 0) {
        return drawTfEditor("ctx", scene.contextTf, state.data.histogram, labels, ui.context);
    }
    return drawTfEditor("focal", scene.focalTf, state.data.histogram, labels, ui.focal);
}

std::string loadPresetFile(AppState& state, const std::filesystem::path& path, double aspect,
                           std::string& warnings) {
    try {
        const io::PresetLoad loaded = io::loadPreset(path);
        std::vector<std::string> w = loaded.warnings;
        for (const std::string& x : applyPreset(state, loaded.preset, aspect)) {
            w.push_back(x);
        }
        // A session's label volume: a failure is reported as the Data panel reports one (volume
        // and labels stay); the settings above are loaded all the same.
        const std::string labelError = applySessionLabels(state, loaded.preset, path);
        if (!labelError.empty()) {
            w.push_back(labelError);
        }
        warnings.clear();
        for (const std::string& x : w) {
            warnings += (warnings.empty() ? "" : "\n") + x;
            addMessage(state, "warning: " + x);  // the status line and its log
        }
        return "";
    } catch (const std::exception& e) {
        return e.what();
    }
}

bool drawPresetsPanel(AppState& state, PresetsPanelState& ui, double nowS) {
    if (nowS - ui.listedAtS > 3.0) {  // presets/*.json as they are now (others add files)
        ui.presets.clear();
        for (const auto& dir : ui.presetDirs) {
            for (const auto& p : listPresetFiles(dir)) {
                ui.presets.push_back(p);
            }
        }
        std::stable_partition(ui.presets.begin(), ui.presets.end(), isPaperFigure);
        ui.listedAtS = nowS;
    }
    bool changed = false;
    const double aspect = double(ui.viewportW) / double(std::max(1, ui.viewportH));
    auto load = [&](const std::filesystem::path& p) {
        std::string warnings;
        const std::string error = loadPresetFile(state, p, aspect, warnings);
        ui.messageIsError = !error.empty();
        ui.message = error.empty() ? "loaded " + p.filename().string() +
                                         (warnings.empty() ? "" : "\n" + warnings)
                                   : error;
        changed = error.empty();
    };
    if (!state.hasVolume()) {
        ImGui::TextDisabled("load a volume first");
    }
    ImGui::BeginDisabled(!state.hasVolume());
    int shown = 0;
    for (const auto& p : ui.presets) {
        const std::string stem = p.stem().string();
        if (isPaperFigure(p)) {
            if (shown++ % 3 != 0) {
                ImGui::SameLine();
            }
            if (ImGui::Button(stem.c_str())) {
                load(p);
            }
            itemTooltip(p.string().c_str());
        }
    }
    for (const auto& p : ui.presets) {
        if (!isPaperFigure(p)) {
            if (ImGui::Selectable(p.filename().string().c_str())) {
                load(p);
            }
            itemTooltip(p.string().c_str());
        }
    }
    if (ui.presets.empty()) {
        ImGui::TextDisabled("no presets/*.json found");
    }
    ImGui::Separator();
    ImGui::InputText("session", ui.sessionPath, sizeof ui.sessionPath);
    itemTooltip(
        "A session JSON: every setting, the features, the camera (world mm, METHOD §0) and the "
        "label volume (session.label_volume; loading it loads those labels).");
    if (ImGui::Button("load session")) {
        load(ui.sessionPath);
    }
    ImGui::SameLine();
    if (ImGui::Button("save session")) {
        try {
            // sessionPreset records the label volume too (sessionLabels), as exports do.
            io::savePreset(ui.sessionPath,
                           sessionPreset(state, ui.viewportW, ui.viewportH, kViewBackground));
            ui.message = std::string("saved ") + ui.sessionPath;
            ui.messageIsError = false;
        } catch (const std::exception& e) {
            ui.message = e.what();
            ui.messageIsError = true;
        }
    }
    itemTooltip("`focal render VOLUME --preset FILE` renders this view.");
    ImGui::EndDisabled();
    if (!ui.message.empty()) {
        if (ui.messageIsError) {
            ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.4f, 1.0f), "%s", ui.message.c_str());
        } else {
            ImGui::TextWrapped("%s", ui.message.c_str());
        }
    }
    return changed;
}

void drawAbPanel(AppState& state, AbPanelState& ui) {
    ImGui::BeginDisabled(!state.hasVolume());
    if (ImGui::Button("B = current settings")) {
        ui.b = state.edit.scene;
        ui.haveB = true;
        ui.bName = "snapshot";
    }
    itemTooltip("Keep the current render settings as B; then edit A (the live settings).");
    ImGui::SameLine();
    if (ImGui::Button("swap A/B") && ui.haveB) {
        std::swap(ui.b, state.edit.scene);
        ++state.sceneVersion;
    }
    ImGui::EndDisabled();
    if (ui.haveB) {
        ImGui::TextDisabled("B: %s (%s context, %s focal)", ui.bName.c_str(),
                            std::string(toString(ui.b.settings.context.mode)).c_str(),
                            std::string(toString(ui.b.settings.focal.mode)).c_str());
    }
    ImGui::RadioButton("side by side", &ui.mode, 0);
    ImGui::SameLine();
    ImGui::RadioButton("split screen", &ui.mode, 1);
    if (ui.mode == 1) {
        ImGui::SliderFloat("split", &ui.split, 0.0f, 1.0f, "%.2f");
        itemTooltip("Fraction of the width showing A; B on the right (one camera).");
    }
    ImGui::SliderFloat("diff gain", &ui.gain, 1.0f, 100.0f, "%.0f", ImGuiSliderFlags_Logarithmic);
    itemTooltip(
        "Scale of the viewable difference (red A > B, blue A < B), as `focal compare "
        "--gain` (METHOD §4).");
    ImGui::BeginDisabled(!ui.haveB || !state.hasVolume());
    if (ImGui::Button(ui.open ? "recompute A/B" : "show A/B")) {
        ui.open = true;
        ui.requested = true;
    }
    itemTooltip(
        "Renders A and B with the 3D view's camera through `focal compare`'s code: "
        "RMSE and max |error| on premultiplied RGBA over covered pixels (METHOD §4).");
    ImGui::EndDisabled();
}

}  // namespace focal::app
