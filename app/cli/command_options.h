// The options of the headless subcommands and the functions that run them; the CLI11 wiring is in
// commands.cpp alone (CLI11 is header-only: every file that includes it compiles it again, ~8 s).
// METHOD: none (command-line surface); docs/CLI.md lists every command and option.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/features/brick_grid.h"

namespace focal::cli {

struct InfoOptions {
    std::string path;
    std::string series;
    bool strict = false;
    bool refuseNonFinite = false;
    int bench = 0;
    bool verbose = false;  // --verbose: list the reader warnings, not one summary line
};

struct FeaturesOptions {
    std::string input;
    std::string outDir;
    std::string op = "zh";
    double sigmaMm = 0.0;
    std::string tau = "0";
    std::string tauLow;
    int threads = 0;
    int brickSize = BrickGrid::kDefaultBrickSize;
    bool verbose = false;  // --verbose: list the reader warnings, not one summary line
};

struct ConvertOptions {
    std::string input;
    std::string output;
    std::string series;
    bool strict = false;
    bool verbose = false;  // --verbose: list the reader warnings, not one summary line
};

struct RenderOptions {
    std::string volume;
    std::string preset;
    std::vector<std::string> overrides;
    std::string size;
    std::string out;
    std::string pfm;
    std::string stats;
    std::string mode;
    std::string labels;
    double stepMm = 0.0;
    bool reference = false;
    int repeat = 1;
    int threads = 0;
    std::string backend = "auto";            // auto | cpu | gl (app/cli/backend.h)
    std::string glVolumeFormat = "int16";    // --gl-volume-format (GlTextureWords)
    std::string glGradientFormat = "int16";  // --gl-gradient-format
    bool glHardwareFilter = false;           // --gl-hardware-filter
    bool verbose = false;  // --verbose: list the reader warnings, not one summary line
};

struct CompareOptions {
    std::string presetA;
    std::string presetB;
    std::string volume;
    std::string labels;
    std::string out;
    std::string size;
    std::vector<std::string> setA;
    std::vector<std::string> setB;
    int repeat = 3;
    int threads = 0;
    float gain = 10.0f;
    bool verbose = false;  // --verbose: list the reader warnings, not one summary line
};

struct StressOptions {
    std::uint64_t seed = 1;
    long long count = 1000;
    int size = 32;
    int threads = 8;
    bool injectNan = false;
    bool noNamed = false;
    std::string out = "stress-failures";
    std::string replay;
    std::string caseName;
};

struct BenchOptions {
    std::vector<std::string> volumes;
    std::vector<std::string> presets;
    std::string out;
    std::string size;
    std::string doc;
    std::string stressLog;
    int views = 3;
    int repeat = 3;
    bool quick = false;
    bool noConvergence = false;
    std::string backend = "cpu";  // cpu | gl | both (app/cli/backend.h)
    std::string commandLine;
    bool verbose = false;  // --verbose: list the reader warnings, not one summary line
};

int runInfo(const InfoOptions& o);
int runFeatures(const FeaturesOptions& o);
int runConvert(const ConvertOptions& o);
int runRender(const RenderOptions& o);
int runCompare(const CompareOptions& o);
int runStress(const StressOptions& o);
int runBench(const BenchOptions& o);

}  // namespace focal::cli
