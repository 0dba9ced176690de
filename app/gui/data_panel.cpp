// Data panel (docs/GUI.md): path / in-app browser / recent files / DICOM series picker, load
// progress with cancel, the last error (the current volume stays), volume facts and warnings, and
// the optional label volume. Folder listings are refreshed only when the folder changes.
#include <imgui.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "app/gui/imgui_helpers.h"
#include "app/gui/panels.h"

namespace focal::app {

namespace {

namespace fs = std::filesystem;

bool inputString(const char* label, std::string& value) {
    char buffer[1024];
    const std::size_t n = std::min(value.size(), sizeof buffer - 1);
    value.copy(buffer, n);
    buffer[n] = '\0';
    if (ImGui::InputText(label, buffer, sizeof buffer, ImGuiInputTextFlags_EnterReturnsTrue)) {
        value = buffer;
        return true;
    }
    if (ImGui::IsItemEdited()) {
        value = buffer;
    }
    return false;
}

void listFolder(DataPanelState& ui) {
    ui.browseEntries.clear();
    ui.browseListedFor = ui.browseDir;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(ui.browseDir, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.empty() || name[0] == '.') {
            continue;
        }
        ui.browseEntries.push_back(entry.is_directory(ec) ? name + "/" : name);
    }
    std::sort(ui.browseEntries.begin(), ui.browseEntries.end());
}

void requestLoad(DataPanelState& ui, const std::string& path, const std::string& seriesUid) {
    ui.loadRequested = true;
    ui.requestPath = path;
    ui.requestOptions = io::LoadOptions{};
    ui.requestOptions.seriesUid = seriesUid;
}

void requestLabelLoad(DataPanelState& ui, const std::string& path) {
    ui.labelLoadRequested = true;
    ui.labelRequestPath = path;
}

// The last item's screen rectangle under `name` in the screenshot layout (the gui tests use it).
void recordWidget(AppState& state, const char* name) {
    const ImVec2 lo = ImGui::GetItemRectMin();
    const ImVec2 hi = ImGui::GetItemRectMax();
    state.ui.widgetRects.push_back(
        {name, {double(lo.x), double(lo.y), double(hi.x - lo.x), double(hi.y - lo.y)}});
}

void drawBrowser(DataPanelState& ui, bool haveVolume, float scale) {
    if (!haveVolume) {
        ui.browseForLabels = false;  // labels need a volume to belong to
    }
    if (ui.browseDir.empty()) {
        std::error_code ec;
        ui.browseDir = fs::current_path(ec).string();
    }
    if (ui.browseListedFor != ui.browseDir) {
        listFolder(ui);
    }
    ImGui::TextWrapped("%s", ui.browseDir.c_str());
    if (ImGui::SmallButton("Up")) {
        ui.browseDir = fs::path(ui.browseDir).parent_path().string();
    }
    ImGui::SameLine();
    if (ImGui::SmallButton(ui.browseForLabels ? "Load this folder as labels (DICOM)"
                                              : "Load this folder (DICOM)")) {
        if (ui.browseForLabels) {
            ui.labelPathInput = ui.browseDir;
            requestLabelLoad(ui, ui.browseDir);
        } else {
            requestLoad(ui, ui.browseDir, "");
            ui.pathInput = ui.browseDir;
        }
    }
    if (haveVolume) {
        ImGui::Checkbox("picks the label volume", &ui.browseForLabels);
        itemTooltip("On: a click fills the label path and a double-click loads it as labels.");
    }
    ImGui::BeginChild("##browser", ImVec2(0, 150.0f * scale), true);
    for (const std::string& name : ui.browseEntries) {
        if (ImGui::Selectable(name.c_str(), false, ImGuiSelectableFlags_AllowDoubleClick)) {
            const std::string full = (fs::path(ui.browseDir) / name).string();
            if (name.back() == '/') {
                ui.browseDir = (fs::path(ui.browseDir) / name.substr(0, name.size() - 1)).string();
            } else if (ui.browseForLabels) {
                ui.labelPathInput = full;
                if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
                    requestLabelLoad(ui, full);
                }
            } else {
                ui.pathInput = full;
                if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
                    requestLoad(ui, full, "");
                }
            }
        }
    }
    ImGui::EndChild();
}

void drawVolumeFacts(const AppState& state) {
    const Volume& v = *state.data.volume;
    const VolumeGeometry& g = v.geometry();
    const VolumeInfo& info = v.info();
    ImGui::Text("%s", state.data.name.c_str());
    if (!info.description.empty()) {
        ImGui::TextWrapped("%s", info.description.c_str());
    }
    ImGui::Text("dims      %d x %d x %d", g.dims.x, g.dims.y, g.dims.z);
    ImGui::Text("spacing   %.3f x %.3f x %.3f mm", g.spacingMm.x, g.spacingMm.y, g.spacingMm.z);
    ImGui::Text("origin    %.1f, %.1f, %.1f mm", g.originMm.x, g.originMm.y, g.originMm.z);
    ImGui::Text("range     %.0f .. %.0f %s", double(v.minValue()), double(v.maxValue()),
                info.valueUnit.c_str());
    ImGui::Text("voxels    %s, %.1f M", v.voxelType() == VoxelType::Int16 ? "int16" : "float32",
                double(v.voxelCount()) * 1e-6);
    itemTooltip("Voxel storage (METHOD §0): int16 when the source is integer within range.");
    ImGui::Text("modality  %s", info.modality.empty() ? "-" : info.modality.c_str());
    ImGui::Text("hash      %016" PRIx64, v.contentHash());
    itemTooltip("64-bit content hash of geometry + voxels: the session sidecar's volume id.");
    if (info.nonFiniteReplaced > 0) {
        ImGui::TextColored(ImVec4(1, 0.7f, 0.2f, 1), "%" PRIu64 " NaN/Inf voxels replaced",
                           info.nonFiniteReplaced);
    }
    for (const std::string& w : info.warnings) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.7f, 0.2f, 1));
        ImGui::TextWrapped("warning: %s", w.c_str());
        ImGui::PopStyleColor();
    }
    if (!info.readerWarnings.empty()) {
        char title[64];
        std::snprintf(title, sizeof title, "%zu different reader warnings###readerWarnings",
                      info.readerWarnings.size());
        if (ImGui::TreeNode(title)) {
            itemTooltip("What ITK and GDCM printed while loading (count, message); docs/IO.md.");
            for (const ReaderWarning& w : info.readerWarnings) {
                ImGui::TextWrapped("%" PRIu64 "x %s", w.count, w.text.c_str());
            }
            ImGui::TreePop();
        }
    }
}

// The optional label volume, in a tree node closed by default (one line, so the
// panels below keep their place): a path (typed or from the browser), load, the label values it
// holds, clear. A failure shows in the error line and keeps volume and labels.
void drawLabels(AppState& state, const LoadTask& labelLoading, DataPanelState& ui) {
    const float scale = state.ui.uiScale;
    const LoadedLabels& labels = state.data.labels;
    if (labelLoading.running()) {
        char overlay[128];
        std::snprintf(overlay, sizeof overlay, "labels %.0f %%", 100.0 * labelLoading.fraction());
        ImGui::ProgressBar(float(labelLoading.fraction()), ImVec2(-70.0f * scale, 0.0f), overlay);
        ImGui::SameLine();
        ui.cancelLabels = ImGui::Button("Cancel##labels");
    }
    char title[160];
    if (labels.volume) {
        std::snprintf(title, sizeof title, "Label volume: %s, %zu values###labels",
                      labels.name.c_str(), labels.present.size());
    } else {
        std::snprintf(title, sizeof title, "Label volume: none###labels");
    }
    const bool open = ImGui::TreeNode(title);
    recordWidget(state, "labels-node");
    itemTooltip(
        "Optional: an integer volume on the CT's grid whose values the TFs' label objects colour "
        "(METHOD §3).");
    if (!open) {
        return;
    }
    ImGui::SetNextItemWidth(-110.0f * scale);
    const bool enter = inputString("##labels", ui.labelPathInput);
    itemTooltip(
        "An integer volume on the same grid as the CT (dims, spacing, origin, direction within "
        "0.01 voxel): .nrrd/.nhdr, .nii/.nii.gz, .mha/.mhd or DICOM.");
    ImGui::SameLine();
    ImGui::BeginDisabled(labelLoading.running());
    if ((ImGui::Button("Load labels") || enter) && !ui.labelPathInput.empty()) {
        requestLabelLoad(ui, ui.labelPathInput);
    }
    ImGui::EndDisabled();
    recordWidget(state, "labels-load");
    if (ImGui::SmallButton("Browse for labels")) {
        ui.showBrowser = true;
        ui.browseForLabels = true;
    }
    if (labels.volume) {
        ImGui::SameLine();
        if (ImGui::SmallButton("Clear labels")) {
            ui.clearLabelsRequested = true;
        }
        itemTooltip("Removes the label volume; label objects stay in the TFs and match nothing.");
        if (!labels.path.empty()) {
            ImGui::TextDisabled("%s", labels.path.c_str());
        }
        for (const LabelCount& l : labels.present) {
            ImGui::BulletText("%4d  %-10s %10llu voxels", l.label, labelDisplayName(l).c_str(),
                              static_cast<unsigned long long>(l.voxels));
        }
    }
    ImGui::TreePop();
}

}  // namespace

bool drawDataPanel(AppState& state, const LoadTask& loading, const LoadTask& labelLoading,
                   DataPanelState& ui, bool& cancel) {
    cancel = false;
    ui.cancelLabels = false;
    ImGui::SetNextItemWidth(-60.0f * state.ui.uiScale);
    const bool enter = inputString("##path", ui.pathInput);
    itemTooltip(
        "A DICOM folder, a DICOM file, .nrrd/.nhdr, .nii/.nii.gz, .mha/.mhd, or phantom[:WxHxD]. "
        "You can also drop a file or folder on the window.");
    ImGui::SameLine();
    ImGui::BeginDisabled(loading.running());
    if ((ImGui::Button("Load") || enter) && !ui.pathInput.empty()) {
        std::string uid;
        if (!ui.series.empty() && ui.seriesListedFor == ui.pathInput) {
            uid =
                ui.series[std::size_t(std::clamp(ui.seriesPick, 0, int(ui.series.size()) - 1))].uid;
        }
        requestLoad(ui, ui.pathInput, uid);
    }
    ImGui::EndDisabled();
    recordWidget(state, "load-button");

    // Series picker for DICOM folders (listed on request: it reads every header).
    std::error_code ec;
    if (!ui.pathInput.empty() && fs::is_directory(ui.pathInput, ec)) {
        if (ui.seriesListedFor != ui.pathInput) {
            if (ImGui::SmallButton("List DICOM series")) {
                ui.seriesListedFor = ui.pathInput;
                ui.seriesPick = 0;
                try {
                    ui.series = io::listDicomSeries(ui.pathInput);
                } catch (const std::exception& e) {
                    ui.series.clear();
                    state.lastError = e.what();
                }
            }
        } else if (!ui.series.empty()) {
            std::string items;
            for (const auto& s : ui.series) {
                items += s.description + '\0';
            }
            items += '\0';
            ImGui::Combo("series", &ui.seriesPick, items.c_str());
        } else {
            ImGui::TextDisabled("no DICOM series in this folder");
        }
    }
    ImGui::Checkbox("Browse files", &ui.showBrowser);
    if (ui.showBrowser) {
        drawBrowser(ui, state.hasVolume(), state.ui.uiScale);
    }
    if (!state.recentFiles.empty() && ImGui::TreeNode("Recent")) {
        for (const std::string& path : state.recentFiles) {
            ImGui::PushID(path.c_str());
            if (ImGui::Selectable(displayName(path).c_str()) && !loading.running()) {
                ui.pathInput = path;
                requestLoad(ui, path, "");
            }
            itemTooltip(path.c_str());
            ImGui::PopID();
        }
        ImGui::TreePop();
    }

    if (loading.running()) {
        const std::string stage = loading.stage();
        char overlay[128];
        std::snprintf(overlay, sizeof overlay, "%s %.0f %%", stage.c_str(),
                      100.0 * loading.fraction());
        ImGui::ProgressBar(float(loading.fraction()), ImVec2(-70.0f * state.ui.uiScale, 0.0f),
                           overlay);
        ImGui::SameLine();
        cancel = ImGui::Button("Cancel");
        ImGui::TextDisabled("loading %s", displayName(loading.path()).c_str());
    }
    if (!state.lastError.empty()) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.4f, 0.4f, 1.0f));
        ImGui::TextWrapped("%s", state.lastError.c_str());
        ImGui::PopStyleColor();
        if (ImGui::SmallButton("Dismiss")) {
            state.lastError.clear();
        }
    }
    ImGui::Separator();
    if (state.hasVolume()) {
        drawVolumeFacts(state);
        drawLabels(state, labelLoading, ui);
    } else {
        ImGui::TextDisabled("no volume loaded");
    }
    return false;
}

}  // namespace focal::app
