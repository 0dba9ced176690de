// Terminal progress bar, process statistics, the sidecar's volume check and the label volume its
// record names, for the headless subcommands. The bar is drawn only on a TTY (clean test stderr).
// METHOD: none. Hashes are Volume::contentHash() (geometry + voxels), as the workbench writes them.
#include "app/cli/cli_common.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include "app/core/load_task.h"
#include "io/io_error.h"

namespace focal::cli {

ProgressCallback terminalProgress() {
    if (isatty(STDERR_FILENO) == 0) {
        return {};
    }
    struct State {
        std::chrono::steady_clock::time_point last{};
        std::string stage;
    };
    auto state = std::make_shared<State>();
    return [state](double fraction, const std::string& stage) {
        const auto now = std::chrono::steady_clock::now();
        if (stage == state->stage && fraction < 1.0 &&
            now - state->last < std::chrono::milliseconds(100)) {
            return true;
        }
        state->last = now;
        state->stage = stage;
        const int width = 30;
        const int filled = static_cast<int>(fraction * width + 0.5);
        std::fprintf(stderr, "\r%-24.24s [%.*s%*s] %3d%%", stage.c_str(), filled,
                     "##############################", width - filled, "",
                     static_cast<int>(fraction * 100.0 + 0.5));
        if (fraction >= 1.0) {
            std::fprintf(stderr, "\n");
        }
        std::fflush(stderr);
        return true;
    };
}

void printReaderWarnings(std::FILE* out, const Volume& volume, bool verbose, const char* prefix) {
    const std::vector<ReaderWarning>& all = volume.info().readerWarnings;
    if (all.empty()) {
        return;
    }
    if (!verbose) {
        std::fprintf(out, "%s%s\n", prefix,
                     io::readerWarningSummary(volume.info(), "--verbose lists them").c_str());
        return;
    }
    std::uint64_t total = 0;
    for (const ReaderWarning& w : all) {
        total += w.count;
    }
    std::fprintf(out, "%s%llu reader warnings, %zu different (count, message):\n", prefix,
                 static_cast<unsigned long long>(total), all.size());
    for (const ReaderWarning& w : all) {
        std::fprintf(out, "%s  %llux %s\n", prefix, static_cast<unsigned long long>(w.count),
                     w.text.c_str());
    }
}

double peakRssMiB() {
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        if (key == "VmHWM:") {
            double kib = 0.0;
            status >> kib;
            return kib / 1024.0;
        }
        std::string rest;
        std::getline(status, rest);
    }
    return 0.0;
}

std::string sessionVolumeWarning(const std::string& presetPath, const io::Preset& preset,
                                 const std::string& volumePath, const Volume& volume) {
    if (!preset.session || preset.session->volumeHash == 0 ||
        preset.session->volumeHash == volume.contentHash()) {
        return "";
    }
    return presetPath + ": session.volume_hash: the session was saved on volume hash " +
           io::hashToHex(preset.session->volumeHash) + " (expected), but " + volumePath +
           " has hash " + io::hashToHex(volume.contentHash()) +
           " (actual); rendering anyway, the picture will differ from the one the session "
           "was saved with";
}

// ---- Session label volume ----

namespace {

namespace fs = std::filesystem;

constexpr const char* kLabelField = "session.label_volume";

VolumePtr phantomLabelsFor(const std::string& volumePath, const Volume& volume,
                           const std::string& who) {
    if (!app::isBuiltInPhantom(volumePath)) {
        throw io::IoError(who,
                          "the built-in labels belong to the built-in volume (phantom or "
                          "phantom:WxHxD), but the volume is " +
                              volumePath + "; pass --labels FILE for its label volume");
    }
    VolumePtr labels = app::builtInPhantomLabels(volume);
    if (!labels) {
        throw io::IoError(who, "the phantom's labels do not fit the grid of " + volumePath);
    }
    return labels;
}

}  // namespace

std::filesystem::path requireSessionLabelFile(const std::string& presetPath,
                                              const io::SessionLabels& recorded) {
    if (recorded.path.empty()) {
        throw io::IoError(presetPath, std::string(kLabelField) +
                                          ": the session used the label volume with content "
                                          "hash " +
                                          io::hashToHex(recorded.contentHash) +
                                          "; sessions record no paths: pass it with --labels FILE");
    }
    const fs::path file = io::sessionLabelFile(presetPath, recorded);
    std::error_code ec;
    if (!fs::exists(file, ec)) {
        throw io::IoError(presetPath, std::string(kLabelField) + ".path: the label file " +
                                          file.string() +
                                          " does not exist (the session was saved with it; "
                                          "pass --labels FILE to render with another)");
    }
    return file;
}

std::optional<io::SessionLabels> recordedLabels(const io::Preset& preset) {
    return preset.session ? preset.session->labels : std::nullopt;
}

VolumePtr resolveSessionLabels(const std::string& labelsOption, const std::string& presetPath,
                               const std::optional<io::SessionLabels>& recorded,
                               const std::string& volumePath, const Volume& volume,
                               std::vector<std::string>& warnings) {
    if (labelsOption == "phantom") {
        return phantomLabelsFor(volumePath, volume, "--labels phantom");
    }
    if (!labelsOption.empty()) {
        VolumePtr labels = io::loadLabelVolume(labelsOption, volume);
        if (recorded && recorded->source == io::SessionLabels::Source::File &&
            recorded->contentHash != 0 && labels->contentHash() != recorded->contentHash) {
            warnings.push_back(presetPath + ": " + kLabelField +
                               ".content_hash: the session was saved with label hash " +
                               io::hashToHex(recorded->contentHash) + " (expected), but " +
                               labelsOption + " has hash " + io::hashToHex(labels->contentHash()) +
                               " (actual); rendering anyway, the picture will differ from the "
                               "one the session was saved with");
        }
        return labels;
    }
    if (!recorded) {
        return nullptr;
    }
    switch (recorded->source) {
        case io::SessionLabels::Source::None:
            return nullptr;
        case io::SessionLabels::Source::Phantom:
            return phantomLabelsFor(volumePath, volume,
                                    presetPath + ": " + kLabelField + ".source \"phantom\"");
        case io::SessionLabels::Source::File:
            break;
    }
    const fs::path file = requireSessionLabelFile(presetPath, *recorded);
    VolumePtr labels = io::loadLabelVolume(file.string(), volume);
    if (recorded->contentHash != 0 && labels->contentHash() != recorded->contentHash) {
        warnings.push_back(presetPath + ": " + kLabelField +
                           ".content_hash: the session was saved with label hash " +
                           io::hashToHex(recorded->contentHash) + " (expected), but " +
                           file.string() + " has hash " + io::hashToHex(labels->contentHash()) +
                           " (actual); rendering anyway, the picture will differ from the one "
                           "the session was saved with");
    }
    return labels;
}

std::string jsonNumber(double v) {
    if (!std::isfinite(v)) {
        return "null";  // PSNR of identical images is +inf
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

std::string jsonString(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
            out += buf;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

}  // namespace focal::cli
