// `focal info PATH`: loads any input and prints its geometry, value statistics, a text histogram,
// the loader's warnings and the load time / peak RSS; `--bench N` repeats the load for timing.
// METHOD §0 (dims, spacing mm, LPS directions). Percentiles: exact for int16 (one bin per value),
// 4096 bins between min and max for float volumes (bin centre reported).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "app/cli/cli_common.h"
#include "app/cli/command_options.h"

namespace focal::cli {
namespace {

double rssMiB(const char* field) {
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        if (key == field) {
            double kib = 0.0;
            status >> kib;
            return kib / 1024.0;
        }
        std::string rest;
        std::getline(status, rest);
    }
    return 0.0;
}

// Resets VmHWM to the current RSS (Linux clear_refs 5) so that the next peak is the load's own.
void resetPeakRss() {
    std::ofstream clear("/proc/self/clear_refs");
    clear << "5";
}

char axisLetter(const dvec3& axis) {
    int best = 0;
    for (int a = 1; a < 3; ++a) {
        if (std::abs(axis[a]) > std::abs(axis[best])) {
            best = a;
        }
    }
    const char* positive = "LPS";
    const char* negative = "RAI";
    return axis[best] >= 0.0 ? positive[best] : negative[best];
}

struct Stats {
    std::vector<double> percentileValues;
    std::vector<std::uint64_t> bins;
    double lo = 0.0;
    double hi = 0.0;
};

Stats statistics(const Volume& v, const std::vector<double>& percentiles, int textBins) {
    Stats s;
    s.lo = v.minValue();
    s.hi = v.maxValue();
    const std::size_t n = v.voxelCount();
    // Fine histogram: one bin per int16 value, or 4096 bins over [min, max] for floats.
    const bool exact = v.voxelType() == VoxelType::Int16;
    const int fineBins = exact ? 65536 : 4096;
    const double width = exact ? 1.0 : std::max((s.hi - s.lo) / fineBins, 1e-30);
    std::vector<std::uint64_t> fine(static_cast<std::size_t>(fineBins), 0);
    auto fineIndex = [&](double x) {
        if (exact) {
            return static_cast<std::size_t>(static_cast<int>(x) + 32768);
        }
        return static_cast<std::size_t>(
            std::clamp(static_cast<int>((x - s.lo) / width), 0, fineBins - 1));
    };
    s.bins.assign(static_cast<std::size_t>(textBins), 0);
    const double textWidth = std::max((s.hi - s.lo) / textBins, 1e-30);
    for (std::size_t i = 0; i < n; ++i) {
        const double x = v.valueAt(i);
        ++fine[fineIndex(x)];
        ++s.bins[static_cast<std::size_t>(
            std::clamp(static_cast<int>((x - s.lo) / textWidth), 0, textBins - 1))];
    }
    for (const double p : percentiles) {
        const auto target =
            static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(n)));
        std::uint64_t cumulative = 0;
        std::size_t b = 0;
        for (; b < fine.size(); ++b) {
            cumulative += fine[b];
            if (cumulative >= std::max<std::uint64_t>(target, 1)) {
                break;
            }
        }
        s.percentileValues.push_back(exact ? static_cast<double>(b) - 32768.0
                                           : s.lo + (static_cast<double>(b) + 0.5) * width);
    }
    return s;
}

}  // namespace

int runInfo(const InfoOptions& o) {
    io::LoadOptions options;
    options.seriesUid = o.series;
    options.strict = o.strict;
    options.nonFinite =
        o.refuseNonFinite ? io::NonFinitePolicy::Refuse : io::NonFinitePolicy::ReplaceWithMin;
    options.progress = terminalProgress();
    const double baselineMiB = rssMiB("VmRSS:");
    resetPeakRss();
    const auto start = std::chrono::steady_clock::now();
    VolumePtr v = io::loadVolume(o.path, options);
    const double loadMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const double peakMiB = peakRssMiB();
    const ivec3 d = v->dims();
    const dvec3 s = v->spacingMm();
    const dvec3 org = v->geometry().originMm;
    const dmat3& dir = v->geometry().direction;
    const VolumeInfo& info = v->info();
    std::printf("file:         %s\n", o.path.c_str());
    std::printf("description:  %s\n", info.description.c_str());
    std::printf("modality:     %s   value unit: %s\n",
                info.modality.empty() ? "-" : info.modality.c_str(),
                info.valueUnit.empty() ? "(as stored)" : info.valueUnit.c_str());
    std::printf("dims:         %d x %d x %d  (%zu voxels, %s)\n", d.x, d.y, d.z, v->voxelCount(),
                v->voxelType() == VoxelType::Int16 ? "int16" : "float32");
    std::printf("spacing:      %.6g x %.6g x %.6g mm\n", s.x, s.y, s.z);
    std::printf("origin:       (%.6g, %.6g, %.6g) mm (LPS)\n", org.x, org.y, org.z);
    std::printf(
        "orientation:  i -> %c (%.4f, %.4f, %.4f), j -> %c (%.4f, %.4f, %.4f), k -> %c (%.4f, "
        "%.4f, %.4f)\n",
        axisLetter(dir[0]), dir[0].x, dir[0].y, dir[0].z, axisLetter(dir[1]), dir[1].x, dir[1].y,
        dir[1].z, axisLetter(dir[2]), dir[2].x, dir[2].y, dir[2].z);
    std::printf("extent:       %.6g x %.6g x %.6g mm\n", s.x * d.x, s.y * d.y, s.z * d.z);
    const std::vector<double> pct{0.5, 1, 5, 25, 50, 75, 95, 99, 99.5};
    const int textBins = 16;
    const Stats st = statistics(*v, pct, textBins);
    std::printf("values:       %.6g .. %.6g\n", st.lo, st.hi);
    std::printf("percentiles: ");
    for (std::size_t i = 0; i < pct.size(); ++i) {
        std::printf(" p%g=%.6g", pct[i], st.percentileValues[i]);
    }
    std::printf("\n");
    if (info.windowWidth > 0.0) {
        std::printf("window:       centre %.6g, width %.6g (from the header)\n", info.windowCenter,
                    info.windowWidth);
    }
    std::printf("histogram (%d bins, bar length ~ log count):\n", textBins);
    const std::uint64_t most = *std::max_element(st.bins.begin(), st.bins.end());
    const double binWidth = (st.hi - st.lo) / textBins;
    for (int b = 0; b < textBins; ++b) {
        const std::uint64_t c = st.bins[static_cast<std::size_t>(b)];
        const int bar = c == 0 ? 0
                               : 1 + static_cast<int>(39.0 * std::log1p(static_cast<double>(c)) /
                                                      std::log1p(static_cast<double>(most)));
        std::printf("  %11.5g .. %-11.5g %10llu %s\n", st.lo + b * binWidth,
                    st.lo + (b + 1) * binWidth, static_cast<unsigned long long>(c),
                    std::string(static_cast<std::size_t>(bar), '#').c_str());
    }
    if (info.nonFiniteReplaced > 0) {
        std::printf("NaN/Inf:      %llu voxels replaced\n",
                    static_cast<unsigned long long>(info.nonFiniteReplaced));
    }
    std::printf("warnings:     %zu\n", info.warnings.size());
    for (const std::string& w : info.warnings) {
        std::printf("  - %s\n", w.c_str());
    }
    printReaderWarnings(stdout, *v, o.verbose, "reader:       ");
    const double volumeMiB = static_cast<double>(v->voxelCount()) *
                             (v->voxelType() == VoxelType::Int16 ? 2.0 : 4.0) / 1048576.0;
    std::printf("load time:    %.1f ms\n", loadMs);
    std::printf(
        "peak RSS:     %.1f MiB (%.1f MiB before loading, +%.1f MiB; the volume is %.1f MiB)\n",
        peakMiB, baselineMiB, peakMiB - baselineMiB, volumeMiB);
    if (o.bench > 0) {
        v.reset();
        std::vector<double> ms;
        for (int i = 0; i < o.bench; ++i) {
            io::LoadOptions quiet = options;
            quiet.progress = {};
            const double before = rssMiB("VmRSS:");
            resetPeakRss();
            const auto t0 = std::chrono::steady_clock::now();
            VolumePtr again = io::loadVolume(o.path, quiet);
            ms.push_back(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count());
            std::printf("bench run %d:  %.1f ms, peak RSS %.1f MiB (+%.1f MiB over %.1f MiB)\n",
                        i + 1, ms.back(), peakRssMiB(), peakRssMiB() - before, before);
        }
        std::sort(ms.begin(), ms.end());
        std::printf("bench:        %d loads, min %.1f ms, median %.1f ms, max %.1f ms\n", o.bench,
                    ms.front(), ms[ms.size() / 2], ms.back());
    }
    return 0;
}

}  // namespace focal::cli
