// Benchmarks: what one call of the chunk sampler costs (renderer/sampling/chunk_sampler.h, METHOD
// §1, §3), by run length, with the hard boundary mask and the silhouette (`boundary` context) or
// without
// (`dvr`), and what the AVX-512 gathers it is built on cost on this CPU. The phantom, one oblique
// ray.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "renderer/classify/transfer_function.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/renderer.h"
#include "renderer/sampling/chunk_sampler.h"
#include "renderer/synthetic/phantom.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace {

using namespace focal;
using namespace focal::kernel;

struct Scene {
    VolumePtr volume;
    FeatureVolumesPtr features;
    TfLut lut{tfPresetSoftTissue()};  // in pieces (TfSegments)
    TfLut cellsLut{tfPresetSoftTissue(), TfLut::kDefaultCells, false};
};

const Scene& scene() {
    static const Scene s = [] {
        Scene x;
        x.volume = synthetic::makeAbdominalPhantom({}).ct;
        x.features =
            FeatureVolumes::build(x.volume, FeatureSettings{}, requiredFeatures(RenderSettings{}));
        return x;
    }();
    return s;
}

// A ray across the phantom's middle, oblique to every axis, at the workbench's 0.25-voxel step.
ChunkRay ray(const Scene& s, bool withMask) {
    const ivec3 n = s.volume->dims();
    ChunkRay r = chunkGrid(s.volume->int16Voxels().data(), n.x, n.y, n.z);
    r.ox = 0.1 * n.x;
    r.oy = 0.2 * n.y;
    r.oz = 0.1 * n.z;
    r.dx = 0.80;  // index units per mm; h = 0.25 below: ~0.2 voxel per cell along x
    r.dy = 0.55;
    r.dz = 0.20;
    r.stepMm = 0.25;
    r.jitter = 0.37;
    r.mask = withMask ? s.features->maskData() : nullptr;
    return r;
}

// 1 024 seeded rays from points inside the phantom in random directions, each with a cell to
// start at: calls that land anywhere, as a recast's do (caches and branch history cold).
std::vector<std::pair<ChunkRay, std::int64_t>> scattered(const Scene& s, bool withMask) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> g(0.0, 1.0);
    const ivec3 n = s.volume->dims();
    std::vector<std::pair<ChunkRay, std::int64_t>> out;
    for (int i = 0; i < 1024; ++i) {
        ChunkRay r = ray(s, withMask);
        r.ox = u(rng) * n.x;
        r.oy = u(rng) * n.y;
        r.oz = u(rng) * n.z;
        const double dx = g(rng), dy = g(rng), dz = g(rng);
        const double len = std::sqrt(dx * dx + dy * dy + dz * dz) + 1e-9;
        r.dx = dx / len;
        r.dy = dy / len;
        r.dz = dz / len;
        out.emplace_back(r, static_cast<std::int64_t>(u(rng) * 40.0));
    }
    return out;
}

// Arg 0: cells per call; arg 1: 1 = boundary (mask, silhouette), 0 = dvr; arg 2: 0 = the calls
// walk one ray, 1 = each call on another of the scattered rays; arg 3: the TF looked up in its
// pieces (1, the default for a TF of points) or in the 4096 cells (0).
void bmSampleRun(benchmark::State& state) {
    const Scene& s = scene();
    const int cells = static_cast<int>(state.range(0));
    const bool boundary = state.range(1) != 0;
    const ChunkRay r = ray(s, boundary);
    const std::vector<std::pair<ChunkRay, std::int64_t>> others =
        state.range(2) != 0 ? scattered(s, boundary)
                            : std::vector<std::pair<ChunkRay, std::int64_t>>{};
    ChunkClassify c;
    c.lut = (state.range(3) != 0 ? s.lut : s.cellsLut).tables();
    c.cellOverHRef = static_cast<float>(r.stepMm);
    if (boundary) {
        c.gradient = s.features->gradientPart()->quantised.front().data();
        c.silhouette = true;
        c.gradScale = s.features->gradientScale();
        c.viewX = 0.8f;
        c.viewY = 0.55f;
        c.viewZ = 0.2f;
        c.kn = 0.2f;
        c.ks = 1.0f;
        c.exponent = 2;
        c.gradEps = 1e-3f;
    }
    const std::vector<ValueRange>& pos = s.lut.positiveRanges();
    const float lo = pos.empty() ? 1.0f : pos.front().lo;
    const float hi = pos.empty() ? 0.0f : pos.back().hi;
    RunSamples out;
    std::int64_t k = 0;
    std::int64_t candidates = 0;
    const std::int64_t span = 900;  // cells along the ray inside the box
    std::size_t next = 0;
    for (auto _ : state) {
        if (others.empty()) {
            sampleRun(r, k, cells, lo, hi, &c, out);
            k = (k + cells) % span;
        } else {
            const auto& [o, k0] = others[next++ & 1023u];
            sampleRun(o, k0, cells, lo, hi, &c, out);
        }
        benchmark::DoNotOptimize(out.count);
        candidates += out.count;
    }
    state.counters["candidates_per_call"] = benchmark::Counter(
        static_cast<double>(candidates) / static_cast<double>(state.iterations()));
    state.counters["simd"] = chunkSimdAvailable() && r.simd ? 1.0 : 0.0;
}
BENCHMARK(bmSampleRun)
    ->Name("sampler/run_cells_boundary")
    ->ArgsProduct({{8, 16, 17, 32, 64}, {0, 1}, {0, 1}, {0, 1}});

#if defined(__x86_64__)
// One gather instruction over a 256 KiB table (L2-resident): the unit the sampler's cost is
// counted in. Arg: live lanes of 16 (an AVX-512 gather costs the same whatever its mask).
__attribute__((target("avx512f"))) void gather16(benchmark::State& state) {
    std::vector<std::int32_t> table(1 << 16);
    for (std::size_t i = 0; i < table.size(); ++i) {
        table[i] = static_cast<std::int32_t>((i * 7919u) & 0xFFFFu);
    }
    const auto lanes = static_cast<__mmask16>((1u << static_cast<unsigned>(state.range(0))) - 1u);
    const __m512i iota = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    __m512i acc = _mm512_setzero_si512();
    int i = 0;
    for (auto _ : state) {
        const __m512i at = _mm512_add_epi32(iota, _mm512_set1_epi32(i++ & 4095));
        acc = _mm512_add_epi32(
            acc, _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), lanes, at, table.data(), 4));
    }
    benchmark::DoNotOptimize(acc);
}
__attribute__((target("avx512f"))) void gather8x64(benchmark::State& state) {
    std::vector<std::int64_t> table(1 << 15);
    for (std::size_t i = 0; i < table.size(); ++i) {
        table[i] = static_cast<std::int64_t>(i * 7919u);
    }
    const __m256i iota = _mm256_set_epi32(7, 6, 5, 4, 3, 2, 1, 0);
    __m512i acc = _mm512_setzero_si512();
    int i = 0;
    for (auto _ : state) {
        const __m256i at = _mm256_add_epi32(iota, _mm256_set1_epi32(i++ & 4095));
        acc = _mm512_add_epi64(
            acc, _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), 0xFF, at, table.data(), 8));
    }
    benchmark::DoNotOptimize(acc);
}

// Registered only where the CPU has AVX-512 (the sampler's own test, which another file's static
// initialiser may not have run yet).
const bool kGathersRegistered = [] {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") != 0) {
        benchmark::RegisterBenchmark("sampler/gather_16x32bit_live_lanes", gather16)
            ->Arg(16)
            ->Arg(8)
            ->Arg(1);
        benchmark::RegisterBenchmark("sampler/gather_8x64bit", gather8x64);
    }
    return true;
}();
#endif

}  // namespace
