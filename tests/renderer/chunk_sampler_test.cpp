// The chunked sampling path (simd/chunk_sampler) against the scalar code it must equal bit for
// bit: positions, trilinear values, candidates, the LUT classification and the hard-mask test,
// packed runs, on random rays through int16 volumes with borders and clamping; the log2/exp2
// series' accuracy.
#include "renderer/sampling/chunk_sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>
#include <vector>

#include "renderer/classify/compositing.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/integrate/segment_context.h"
#include "renderer/synthetic/phantom.h"

namespace focal {
namespace {

using kernel::ChunkClassify;
using kernel::ChunkRay;
using kernel::ChunkSamples;
using kernel::kChunkCells;

struct Scene {
    VolumePtr volume;
    std::shared_ptr<const FeatureVolumes> features;
};

Scene phantomScene(ivec3 dims) {
    synthetic::PhantomOptions po;
    po.dims = dims;
    po.spacingMm = dvec3(179.2 / dims.x, 179.2 / dims.y, 150.0 / dims.z);
    Scene s;
    s.volume = synthetic::makeAbdominalPhantom(po).ct;
    s.features = FeatureVolumes::build(s.volume, {}, FeatureRequest{true, true});
    return s;
}

ChunkRay randomRay(const Volume& v, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(-0.3f, 1.3f);  // starts outside too: clamping
    std::normal_distribution<float> g(0.0f, 1.0f);
    const ivec3 n = v.dims();
    ChunkRay r = kernel::chunkGrid(v.int16Voxels().data(), n.x, n.y, n.z);
    r.ox = u(rng) * static_cast<float>(n.x);
    r.oy = u(rng) * static_cast<float>(n.y);
    r.oz = u(rng) * static_cast<float>(n.z);
    r.dx = g(rng);
    r.dy = g(rng);
    r.dz = g(rng);
    r.stepMm = std::uniform_real_distribution<double>(0.05, 2.0)(rng);
    r.jitter = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    return r;
}

// The ray with the AVX-512 code allowed (where the CPU has it) or not.
ChunkRay withSimd(ChunkRay ray, bool simd) {
    ray.simd = simd;
    return ray;
}

// Runs sampleChunk with SIMD on and off and requires identical bits in every output it defines.
void expectSameBits(const ChunkRay& ray, std::int64_t k0, int count, float lo, float hi,
                    const ChunkClassify* classify) {
    ChunkSamples a, b;
    kernel::sampleChunk(withSimd(ray, true), k0, count, lo, hi, classify, a);
    kernel::sampleChunk(withSimd(ray, false), k0, count, lo, hi, classify, b);
    ASSERT_EQ(a.candidates, b.candidates);
    ASSERT_EQ(a.exact, b.exact);
    for (int i = 0; i < count; ++i) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(a.px[i]), std::bit_cast<std::uint32_t>(b.px[i]));
        ASSERT_EQ(std::bit_cast<std::uint32_t>(a.py[i]), std::bit_cast<std::uint32_t>(b.py[i]));
        ASSERT_EQ(std::bit_cast<std::uint32_t>(a.pz[i]), std::bit_cast<std::uint32_t>(b.pz[i]));
        if (ray.mask == nullptr || ((a.candidates >> i) & 1u) != 0) {
            ASSERT_EQ(std::bit_cast<std::uint32_t>(a.value[i]),
                      std::bit_cast<std::uint32_t>(b.value[i]));
        }
        const bool classified =
            classify != nullptr && ((a.candidates >> i) & 1u) != 0 && ((a.exact >> i) & 1u) == 0;
        if (classified) {
            ASSERT_EQ(std::bit_cast<std::uint32_t>(a.red[i]),
                      std::bit_cast<std::uint32_t>(b.red[i]));
            ASSERT_EQ(std::bit_cast<std::uint32_t>(a.blue[i]),
                      std::bit_cast<std::uint32_t>(b.blue[i]));
            ASSERT_EQ(std::bit_cast<std::uint32_t>(a.alpha[i]),
                      std::bit_cast<std::uint32_t>(b.alpha[i]))
                << "lane " << i << " value " << a.value[i];
            if (classify->gradient != nullptr && a.opacity[i] > 0.0f) {
                ASSERT_EQ(std::bit_cast<std::uint32_t>(a.gx[i]),
                          std::bit_cast<std::uint32_t>(b.gx[i]));
                ASSERT_EQ(std::bit_cast<std::uint32_t>(a.gz[i]),
                          std::bit_cast<std::uint32_t>(b.gz[i]));
            }
        }
    }
}

TEST(ChunkSampler, ScalarTwinEqualsTheKernelSamplerBitForBit) {
    const Scene s = phantomScene(ivec3(40, 33, 21));
    const auto field = kernel::VoxelSampler<std::int16_t, float>::make(
        s.volume->int16Voxels().data(), s.volume->dims());
    std::mt19937 rng(7);
    for (int trial = 0; trial < 300; ++trial) {
        const ChunkRay ray = withSimd(randomRay(*s.volume, rng), false);
        const std::int64_t k0 = std::uniform_int_distribution<std::int64_t>(-50, 400)(rng);
        ChunkSamples out;
        kernel::sampleChunk(ray, k0, kChunkCells, -1e30f, 1e30f, nullptr, out);
        for (int i = 0; i < kChunkCells; ++i) {
            const double mid = (static_cast<double>(k0 + i) + 0.5 + ray.jitter) * ray.stepMm;
            const vec3 p =
                vec3(dvec3(ray.ox, ray.oy, ray.oz) + mid * dvec3(ray.dx, ray.dy, ray.dz));
            ASSERT_EQ(out.px[i], p.x);
            ASSERT_EQ(out.py[i], p.y);
            ASSERT_EQ(out.pz[i], p.z);
            ASSERT_EQ(std::bit_cast<std::uint32_t>(out.value[i]),
                      std::bit_cast<std::uint32_t>(field(p)));
            ASSERT_EQ(((out.candidates >> i) & 1u) != 0, true);
        }
    }
}

// The gradient of the scene's features and the boundary silhouette (kn 0.3, ks 1, the given
// exponent), the silhouette off for exponents 0 and 5 (the gradient only, for shading).
void withGradient(ChunkClassify& c, const Scene& s, const ChunkRay& ray, int exponent) {
    c.gradient = s.features->gradientPart()->quantised.front().data();
    c.gradScale = s.features->gradientScale();
    const vec3 view = glm::normalize(vec3(ray.dx, ray.dy, ray.dz));
    c.viewX = view.x;
    c.viewY = view.y;
    c.viewZ = view.z;
    c.kn = 0.3f;
    c.ks = 1.0f;
    c.gradEps = s.features->epsilon();
    c.exponent = exponent;
    c.silhouette = exponent % 5 != 0;
}

TEST(ChunkSampler, SimdEqualsScalarForValuesClassificationAndMask) {
    if (!kernel::chunkSimdAvailable()) {
        GTEST_SKIP() << "SKIPPED: this CPU has no AVX-512; only the scalar twin runs here";
    }
    const Scene s = phantomScene(ivec3(40, 33, 21));
    // A TF with steps (Mixed LUT cells), ramps and a soft-edged object.
    TransferFunction tf = tfPresetAnchorVtk();
    tf.points.push_back({3071.0f, vec3(0.2f), 0.3f});
    TfObject o;
    o.name = "vessel";
    o.loHu = 150.0f;
    o.hiHu = 250.0f;
    o.softEdgeHu = 20.0f;
    o.colour = vec3(1.0f, 0.0f, 0.0f);
    o.opacity = 0.9f;
    tf.objects.push_back(o);
    const TfLut cellsLut(tf);
    // The same points without the object: looked up in pieces (by permutes in the lanes).
    TransferFunction plain = tf;
    plain.objects.clear();
    const TfLut piecesLut(plain);
    ASSERT_EQ(cellsLut.segments(), nullptr);
    ASSERT_NE(piecesLut.segments(), nullptr);
    std::mt19937 rng(11);
    for (int trial = 0; trial < 400; ++trial) {
        ChunkRay ray = randomRay(*s.volume, rng);
        if (trial % 2 == 1) {
            ray.mask = s.features->maskData();
        }
        ChunkClassify c;
        c.lut = ((trial / 2) % 2 == 0 ? cellsLut : piecesLut).tables();
        c.opacityFactor = std::uniform_real_distribution<float>(0.1f, 1.0f)(rng);
        c.cellOverHRef = std::uniform_real_distribution<float>(0.01f, 6.0f)(rng);
        if (trial % 3 != 0) {  // the boundary silhouette, Eq. 2, on two of three trials
            withGradient(c, s, ray, trial % 9);
            c.shade = trial % 4 != 0;  // the headlight in the lanes, exponents 0 ... 48
            c.light.shininess = static_cast<float>(16 * (trial % 4));
        }
        const int count = 1 + trial % kChunkCells;
        const std::int64_t k0 = std::uniform_int_distribution<std::int64_t>(-20, 300)(rng);
        expectSameBits(ray, k0, count, -1e30f, 1e30f, nullptr);
        expectSameBits(ray, k0, count, 90.0f, 3100.0f, &c);
    }
}

// sampleRun (packed, SIMD or scalar) against sampleChunk's scalar twin chunk by chunk: the same
// candidates in cell order with the same bits, for runs of 1 ... 64 cells, mask and TF on or off.
void expectRunEqualsChunks(const ChunkRay& ray, std::int64_t k0, int count, float lo, float hi,
                           const ChunkClassify* classify, bool simd) {
    using kernel::RunSamples;
    RunSamples run;
    kernel::sampleRun(withSimd(ray, simd), k0, count, lo, hi, classify, run);
    const ChunkRay scalar = withSimd(ray, false);
    int slot = 0;
    auto same = [](float a, float b) {
        return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
    };
    for (int c0 = 0; c0 < count; c0 += kChunkCells) {
        ChunkSamples chunk;
        kernel::sampleChunk(scalar, k0 + c0, std::min(kChunkCells, count - c0), lo, hi, classify,
                            chunk);
        for (std::uint32_t m = chunk.candidates; m != 0; m &= m - 1, ++slot) {
            const int i = std::countr_zero(m);
            ASSERT_LT(slot, run.count);
            ASSERT_EQ(run.cell[slot], c0 + i);
            ASSERT_TRUE(same(run.px[slot], chunk.px[i]) && same(run.py[slot], chunk.py[i]) &&
                        same(run.pz[slot], chunk.pz[i]));
            ASSERT_TRUE(same(run.value[slot], chunk.value[i])) << "cell " << c0 + i;
            if (classify == nullptr) {
                continue;
            }
            const bool mixed = ((chunk.exact >> i) & 1u) != 0;
            ASSERT_EQ(((run.exact >> slot) & 1u) != 0, mixed);
            if (mixed) {
                continue;
            }
            ASSERT_TRUE(
                same(run.red[slot], chunk.red[i]) && same(run.green[slot], chunk.green[i]) &&
                same(run.blue[slot], chunk.blue[i]) && same(run.opacity[slot], chunk.opacity[i]));
            ASSERT_TRUE(same(run.alpha[slot], chunk.alpha[i])) << "cell " << c0 + i;
            if (classify->gradient != nullptr && chunk.opacity[i] > 0.0f) {
                ASSERT_TRUE(same(run.gx[slot], chunk.gx[i]) && same(run.gy[slot], chunk.gy[i]) &&
                            same(run.gz[slot], chunk.gz[i]));
            }
        }
    }
    ASSERT_EQ(slot, run.count);
}

// A random ray and classification for the packed-run tests: the hard mask on odd trials, the
// two LUT kinds alternating, the silhouette and shading on most.
struct RunTrial {
    ChunkRay ray;
    ChunkClassify classify;
};
RunTrial runTrial(const Scene& s, const TfLut& piecesLut, const TfLut& cellsLut, int trial,
                  std::mt19937& rng) {
    RunTrial t;
    t.ray = randomRay(*s.volume, rng);
    if (trial % 2 == 1) {
        t.ray.mask = s.features->maskData();
    }
    ChunkClassify& c = t.classify;
    c.lut = ((trial / 2) % 2 == 0 ? piecesLut : cellsLut).tables();
    c.opacityFactor = 0.8f;
    c.cellOverHRef = std::uniform_real_distribution<float>(0.01f, 6.0f)(rng);
    if (trial % 3 != 0) {
        withGradient(c, s, t.ray, trial % 7);
        c.silhouette = trial % 5 != 0;
        c.shade = trial % 4 != 1;
        c.light.shininess = static_cast<float>(1 + 21 * (trial % 4));
    }
    return t;
}

TEST(ChunkSampler, PackedRunsEqualTheChunksCandidateByCandidate) {
    const Scene s = phantomScene(ivec3(40, 33, 21));
    const TfLut piecesLut(tfPresetAnchorVtk());
    const TfLut cellsLut(tfPresetAnchorVtk(), TfLut::kDefaultCells, false);
    ASSERT_NE(piecesLut.segments(), nullptr);
    ASSERT_EQ(cellsLut.segments(), nullptr);
    std::mt19937 rng(23);
    int candidates[2] = {0, 0};  // without, with the hard mask
    for (int trial = 0; trial < 400; ++trial) {
        const RunTrial t = runTrial(s, piecesLut, cellsLut, trial, rng);
        const ChunkRay& ray = t.ray;
        const ChunkClassify& c = t.classify;
        const int count = 1 + (trial * 7) % kernel::kRunCells;
        const std::int64_t k0 = std::uniform_int_distribution<std::int64_t>(-20, 300)(rng);
        for (const bool simd : {true, false}) {
            expectRunEqualsChunks(ray, k0, count, -1e30f, 1e30f, nullptr, simd);
            expectRunEqualsChunks(ray, k0, count, -500.0f, 3100.0f, &c, simd);
        }
        kernel::RunSamples run;
        kernel::sampleRun(ray, k0, count, -500.0f, 3100.0f, &c, run);
        candidates[trial % 2] += run.count;
    }
    EXPECT_GT(candidates[0], 200);  // the comparisons saw candidates, with and without the mask
    EXPECT_GT(candidates[1], 20);
}

// A run's end cells (RunEnds) placed at the lattice midpoints of cells k0 - 1 and k0 + count,
// with the run's length ratio, are those cells: the slots equal the longer run's bit for bit.
// At other midpoints and ratios the SIMD path equals the scalar twin, and each end slot is the
// sample at float(o + mid d) with alpha corrected by the end's own ratio.
TEST(ChunkSampler, RunEndCellsAreSampledWithTheRun) {
    const Scene s = phantomScene(ivec3(40, 33, 21));
    const TfLut piecesLut(tfPresetAnchorVtk());
    const TfLut cellsLut(tfPresetAnchorVtk(), TfLut::kDefaultCells, false);
    std::mt19937 rng(31);
    auto same = [](float a, float b) {
        return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
    };
    auto sameSlot = [&](const kernel::RunSamples& a, int i, const kernel::RunSamples& b, int j,
                        bool classified) {
        bool eq = same(a.px[i], b.px[j]) && same(a.py[i], b.py[j]) && same(a.pz[i], b.pz[j]) &&
                  same(a.value[i], b.value[j]);
        if (classified) {
            const bool mixed = ((a.exact >> i) & 1u) != 0;
            eq = eq && mixed == (((b.exact >> j) & 1u) != 0);
            if (!mixed) {
                eq = eq && same(a.red[i], b.red[j]) && same(a.green[i], b.green[j]) &&
                     same(a.blue[i], b.blue[j]) && same(a.opacity[i], b.opacity[j]) &&
                     same(a.alpha[i], b.alpha[j]);
            }
        }
        return eq;
    };
    int endSlots = 0;
    int movedEndSlots = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const RunTrial t = runTrial(s, piecesLut, cellsLut, trial, rng);
        const ChunkRay& ray = t.ray;
        const ChunkClassify& c = t.classify;
        const ChunkClassify* classify = trial % 4 == 3 ? nullptr : &c;
        const int count = 1 + (trial * 7) % (kernel::kRunCells - 2);
        const std::int64_t k0 = std::uniform_int_distribution<std::int64_t>(-20, 300)(rng);
        auto mid = [&](std::int64_t k) {
            return (static_cast<double>(k) + 0.5 + ray.jitter) * ray.stepMm;
        };
        kernel::RunEnds ends;
        ends.before = trial % 3 != 1;
        ends.after = trial % 3 != 2;
        ends.first = {mid(k0 - 1), c.cellOverHRef};
        ends.last = {mid(k0 + count), c.cellOverHRef};
        for (const bool simd : {true, false}) {
            const ChunkRay r = withSimd(ray, simd);
            kernel::RunSamples run;
            kernel::sampleRun(r, k0, count, -500.0f, 3100.0f, classify, run, &ends);
            kernel::RunSamples longer;
            const int before = ends.before ? 1 : 0;
            kernel::sampleRun(r, k0 - before, count + before + (ends.after ? 1 : 0), -500.0f,
                              3100.0f, classify, longer);
            ASSERT_EQ(run.count, longer.count);
            for (int i = 0; i < run.count; ++i) {
                ASSERT_EQ(run.cell[i] + before, longer.cell[i]);
                ASSERT_TRUE(sameSlot(run, i, longer, i, classify != nullptr)) << "slot " << i;
                endSlots += run.cell[i] < 0 || run.cell[i] >= count ? 1 : 0;
            }
        }
        // Midpoints anywhere in the end cells, ratios of their own.
        kernel::RunEnds moved = ends;
        std::uniform_real_distribution<double> u(0.0, 1.0);
        moved.first = {mid(k0 - 1) + (u(rng) - 0.5) * ray.stepMm,
                       static_cast<float>(u(rng)) * c.cellOverHRef};
        moved.last = {mid(k0 + count) + (u(rng) - 0.5) * ray.stepMm,
                      static_cast<float>(u(rng)) * c.cellOverHRef};
        kernel::RunSamples runs[2];
        for (const bool simd : {true, false}) {
            kernel::sampleRun(withSimd(ray, simd), k0, count, -500.0f, 3100.0f, classify,
                              runs[simd ? 0 : 1], &moved);
        }
        ASSERT_EQ(runs[0].count, runs[1].count);
        for (int i = 0; i < runs[0].count; ++i) {
            ASSERT_EQ(runs[0].cell[i], runs[1].cell[i]);
            ASSERT_TRUE(sameSlot(runs[0], i, runs[1], i, classify != nullptr)) << "slot " << i;
            const int cell = runs[0].cell[i];
            if (cell >= 0 && cell < count) {
                continue;
            }
            ++movedEndSlots;
            const kernel::RunEndCell& e = cell < 0 ? moved.first : moved.last;
            ASSERT_TRUE(same(runs[0].px[i], static_cast<float>(ray.ox + e.midMm * ray.dx)) &&
                        same(runs[0].py[i], static_cast<float>(ray.oy + e.midMm * ray.dy)) &&
                        same(runs[0].pz[i], static_cast<float>(ray.oz + e.midMm * ray.dz)));
            float v = 0.0f;
            kernel::samplePoints(ray, &runs[0].px[i], &runs[0].py[i], &runs[0].pz[i], 1, &v);
            ASSERT_TRUE(same(runs[0].value[i], v));
            if (classify != nullptr && !c.silhouette && ((runs[0].exact >> i) & 1u) == 0) {
                const float ap = std::clamp(runs[0].opacity[i] * c.opacityFactor, 0.0f, 1.0f);
                ASSERT_TRUE(same(runs[0].alpha[i], fastCorrectOpacity(ap, e.cellOverHRef)));
            }
        }
    }
    EXPECT_GT(endSlots, 20);  // the end cells were candidates, as the run's cells
    EXPECT_GT(movedEndSlots, 10);
}

TEST(ChunkSampler, HardMaskCandidatesAreTheNearestMaskVoxels) {
    const Scene s = phantomScene(ivec3(40, 33, 21));
    std::mt19937 rng(5);
    int onMask = 0;
    for (int trial = 0; trial < 200; ++trial) {
        ChunkRay ray = randomRay(*s.volume, rng);
        ray.mask = s.features->maskData();
        ChunkSamples out;
        kernel::sampleChunk(ray, 0, kChunkCells, -1e30f, 1e30f, nullptr, out);
        for (int i = 0; i < kChunkCells; ++i) {
            const bool expected = s.features->maskNearest(vec3(out.px[i], out.py[i], out.pz[i]));
            ASSERT_EQ(((out.candidates >> i) & 1u) != 0, expected);
            onMask += expected ? 1 : 0;
        }
    }
    EXPECT_GT(onMask, 0);  // the test saw both kinds of cell
}

TEST(ChunkSampler, Log2AndExp2SeriesAreAccurate) {
    double worstLog = 0.0;
    double worstExp = 0.0;
    for (int i = 0; i <= 100000; ++i) {
        const double x = std::ldexp(1.0, -24) + (1.0 - std::ldexp(1.0, -24)) * i / 100000.0;
        const auto xf = static_cast<float>(x);
        worstLog =
            std::max(worstLog, std::fabs(log2Series(xf) - std::log2(static_cast<double>(xf))));
        const double z = -126.0 * i / 100000.0;
        const auto zf = static_cast<float>(z);
        const double e = std::exp2(static_cast<double>(zf));
        worstExp = std::max(worstExp, std::fabs(exp2Series(zf) - e) / e);
    }
    EXPECT_LT(worstLog, 2e-6);  // absolute, log2 in [-24, 0]
    EXPECT_LT(worstExp, 5e-7);  // relative
}

TEST(BrickSkipDistances, EqualTheBruteForceChessboardDistance) {
    BrickGrid g = BrickGrid::build(*phantomScene(ivec3(61, 45, 29)).volume, nullptr, 4);
    std::mt19937 rng(3);
    for (const double density : {0.0, 0.01, 0.2}) {
        std::vector<std::uint8_t> visible(static_cast<std::size_t>(g.brickCount()));
        for (auto& v : visible) {
            v = std::bernoulli_distribution(density)(rng) ? 1 : 0;
        }
        const std::vector<std::uint8_t> d = brickSkipDistances(g, visible);
        for (int id = 0; id < g.brickCount(); ++id) {
            int best = kMaxSkipDistance;
            const ivec3 b = g.brickCoord(id);
            for (int o = 0; o < g.brickCount(); ++o) {
                if (visible[static_cast<std::size_t>(o)] != 0) {
                    const ivec3 q = glm::abs(g.brickCoord(o) - b);
                    best = std::min(best, std::max(q.x, std::max(q.y, q.z)));
                }
            }
            ASSERT_EQ(d[static_cast<std::size_t>(id)], best) << "brick " << id;
        }
    }
}

}  // namespace
}  // namespace focal
