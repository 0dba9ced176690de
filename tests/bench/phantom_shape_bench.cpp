// Benchmarks: building the abdominal phantom (256x256x60, 1 and 2 threads) and
// one focal-shape ray intersection per shape kind (METHOD §6), the per-ray cost the caster pays.
// Rays: 2^16 seeded perspective rays at a 60x40x50 mm rotated shape, about a third of them hit.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <random>
#include <vector>

#include "renderer/focal/focal_shape.h"
#include "renderer/synthetic/phantom.h"

namespace {

using namespace focal;

void BM_Phantom(benchmark::State& state) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(state.range(0)));
    const synthetic::PhantomOptions options;  // 256 x 256 x 60, noise on
    for (auto _ : state) {
        const synthetic::Phantom p = synthetic::makeAbdominalPhantom(options);
        benchmark::DoNotOptimize(p.ct->contentHash());
    }
    state.counters["voxels"] = 256.0 * 256.0 * 60.0;
}
BENCHMARK(BM_Phantom)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond);

const std::vector<Ray>& benchRays() {
    static const std::vector<Ray> rays = [] {
        std::mt19937_64 rng(1);
        std::normal_distribution<double> n(0.0, 1.0);
        std::vector<Ray> out(1U << 16);
        for (Ray& r : out) {
            const dvec3 eye(0.0, -300.0, 0.0);
            const dvec3 target(30.0 * n(rng), 0.0, 30.0 * n(rng));
            r.origin = vec3(eye);
            r.direction = vec3(glm::normalize(target - eye));
        }
        return out;
    }();
    return rays;
}

void BM_FocalShapeIntersect(benchmark::State& state) {
    const ShapeParams params[] = {Sphere{},
                                  Ellipsoid{},
                                  Box{},
                                  Cylinder{},
                                  Wedge{120.0, WedgeProfile::Sector},
                                  Wedge{120.0, WedgeProfile::Prism}};
    Pose pose;
    pose.sizeMm = dvec3(60.0, 40.0, 50.0);
    pose.rotation = rotationFromEulerDeg(dvec3(20.0, 30.0, 40.0));
    const FocalShape shape(pose, params[state.range(0)]);
    const std::vector<Ray>& rays = benchRays();
    std::size_t hits = 0;
    for (auto _ : state) {
        for (const Ray& r : rays) {
            const auto h = shape.intersect(r);
            hits += h ? 1U : 0U;
            benchmark::DoNotOptimize(h);
        }
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(rays.size()));
    state.counters["hit_fraction"] =
        static_cast<double>(hits) / static_cast<double>(state.iterations() * rays.size());
    state.SetLabel(std::string(toString(shape.kind())) +
                   (state.range(0) == 5 ? "-prism" : (state.range(0) == 4 ? "-sector" : "")));
}
BENCHMARK(BM_FocalShapeIntersect)
    ->DenseRange(0, 5)
    ->ArgName("shape")
    ->Unit(benchmark::kMicrosecond);

}  // namespace
