// `focal stress` machinery: a seeded generator of adversarial scenes, a fixed list of named ones,
// the checker (finite, [0, 1], c <= alpha, 1 vs 8 threads, skipping on/off) and the reproducer.
// METHOD §4 (0 <= C <= 1 - T), §7 (skipping is bit-exact), §8 (no NaN/Inf, thread-independence).
// Choices: c <= alpha + 1e-6 (float rounding of C += T·a·c); a scene *is* its preset JSON text
// (round-tripped before use, so the replay sees the same settings); NaN/Inf voxels are listed in
// case.txt and re-planted on replay because the loader's policy replaces them.
#pragma once

#include <tbb/task_arena.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "io/preset_io.h"
#include "renderer/core/volume.h"
#include "renderer/features/feature_volumes.h"

namespace focal::cli {

struct StressScene {
    std::string name;  // "named/<case>/<variant>" or "random/<seed>/<index>"
    VolumePtr volume;  // non-finite voxels already planted
    std::vector<std::pair<std::size_t, float>> nonFinite;  // (linear voxel index, NaN / +-Inf)
    io::Preset preset;  // camera explicit; positions relative to the volume centre
    FeatureSettings features;
    bool checkReference = false;  // also render the reference (double) path and check it
    long long injectPixel = -1;   // >= 0: the checker plants NaN in this pixel of one render
};

struct StressCheck {
    std::vector<std::string> failures;  // empty: the scene passed
    std::uint64_t pixelsChecked = 0;
    std::uint64_t renders = 0;
    bool ok() const { return failures.empty(); }
};

// Renders one scene several ways and checks every pixel. Owns a 1-thread and an N-thread arena;
// the caller keeps a tbb::global_control allowing N threads alive (see runStress).
class StressChecker {
public:
    explicit StressChecker(int manyThreads = 8);
    StressCheck check(const StressScene& scene);

private:
    tbb::task_arena m_one;
    tbb::task_arena m_many;
    int m_manyThreads;
};

// Tolerance of the premultiplied check c <= alpha (float rounding of the compositing sum).
inline constexpr float kPremultipliedTolerance = 1e-6f;

// The fixed adversarial list: every case runs with each (context mode, focal mode) pair, the
// shape kind cycling through all five. size caps the volume edge and image edge.
std::size_t namedSceneCount();
StressScene makeNamedScene(std::size_t index, int size);
// One random scene; the same (seed, index, size) gives the same scene on every platform.
StressScene makeRandomScene(std::uint64_t seed, std::uint64_t index, int size);
// "named/<i>" (or the full named name) or "random/<seed>/<index>": regenerates that scene.
StressScene makeSceneByName(const std::string& name, int size);

// Writes preset.json, volume.nrrd and case.txt into dir (created).
void writeReproducer(const StressScene& scene, const StressCheck& check,
                     const std::filesystem::path& dir);
// Reads what writeReproducer wrote (throws io::IoError on a bad file).
StressScene loadReproducer(const std::filesystem::path& dir);

}  // namespace focal::cli
