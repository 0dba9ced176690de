// Data panel (issue 6 item 4): path / in-app browser / recent files / DICOM series picker, load
// progress with cancel, the last error (the current volume stays), volume facts and warnings.
// Folder listings are refreshed only when the folder changes (no per-frame filesystem scans).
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

void drawBrowser(DataPanelState& ui) {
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
    if (ImGui::SmallButton("Load this folder (DICOM)")) {
        requestLoad(ui, ui.browseDir, "");
        ui.pathInput = ui.browseDir;
    }
    ImGui::BeginChild("##browser", ImVec2(0, 150), true);
    for (const std::string& name : ui.browseEntries) {
        if (ImGui::Selectable(name.c_str(), false, ImGuiSelectableFlags_AllowDoubleClick)) {
            const std::string full = (fs::path(ui.browseDir) / name).string();
            if (name.back() == '/') {
                ui.browseDir = (fs::path(ui.browseDir) / name.substr(0, name.size() - 1)).string();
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
}

}  // namespace

bool drawDataPanel(AppState& state, const LoadTask& loading, DataPanelState& ui, bool& cancel) {
    cancel = false;
    ImGui::SetNextItemWidth(-60.0f);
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
        drawBrowser(ui);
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
        ImGui::ProgressBar(float(loading.fraction()), ImVec2(-70.0f, 0.0f), overlay);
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
    } else {
        ImGui::TextDisabled("no volume loaded");
    }
    return false;
}

}  // namespace focal::app
