// Benchmarks: per-sample classification through the baked TfLut against the exact control-point
// evaluation (METHOD §3; the reference mode uses the latter), and the METHOD §4 metrics on a
// 512 x 512 pair. Inputs: 2^16 seeded values uniform in [-1024, 1500] HU (most cells Positive).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "renderer/classify/transfer_function.h"
#include "renderer/eval/image_metrics.h"

namespace {

using namespace focal;

const std::vector<float>& values() {
    static const std::vector<float> v = [] {
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> u(-1024.0f, 1500.0f);
        std::vector<float> out(1U << 16);
        for (float& x : out) {
            x = u(rng);
        }
        return out;
    }();
    return v;
}

TransferFunction tfWithObjects() {
    TransferFunction tf = tfPresetSoftTissue();
    TfObject vessel;
    vessel.loHu = 180.0f;
    vessel.hiHu = 400.0f;
    vessel.softEdgeHu = 20.0f;
    TfObject bone;
    bone.loHu = 400.0f;
    bone.hiHu = 3000.0f;
    bone.enabled = false;
    tf.objects = {vessel, bone};
    return tf;
}

TransferFunction pick(int which) {
    return which == 0 ? tfPresetAnchorVtk() : tfWithObjects();
}

void BM_LutLookup(benchmark::State& state) {
    const TfLut lut(pick(static_cast<int>(state.range(0))));
    const auto& v = values();
    for (auto _ : state) {
        float sum = 0.0f;
        for (float x : v) {
            sum += lut.lookup(x).w;
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(v.size()));
}
BENCHMARK(BM_LutLookup)->Arg(0)->Arg(1)->ArgName("tf");

void BM_ExactEvaluate(benchmark::State& state) {
    const TransferFunction tf = pick(static_cast<int>(state.range(0)));
    const auto& v = values();
    for (auto _ : state) {
        double sum = 0.0;
        for (float x : v) {
            sum += tf.evaluate(static_cast<double>(x)).w;
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(v.size()));
}
BENCHMARK(BM_ExactEvaluate)->Arg(0)->Arg(1)->ArgName("tf");

void BM_LutBake(benchmark::State& state) {
    const TransferFunction tf = pick(static_cast<int>(state.range(0)));
    for (auto _ : state) {
        const TfLut lut(tf);
        benchmark::DoNotOptimize(lut.cells());
    }
}
BENCHMARK(BM_LutBake)->Arg(0)->Arg(1)->ArgName("tf")->Unit(benchmark::kMillisecond);

void BM_CompareImages512(benchmark::State& state) {
    Image a(512, 512);
    Image b(512, 512);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        const float al = u(rng);
        a.pixels()[i] = vec4(al * u(rng), al * u(rng), al * u(rng), al);
        b.pixels()[i] = a.pixels()[i] * 0.99f;
    }
    for (auto _ : state) {
        const ImageMetrics m = compareImages(a, b);
        benchmark::DoNotOptimize(m.rmse);
    }
}
BENCHMARK(BM_CompareImages512)->Unit(benchmark::kMillisecond);

}  // namespace
