// RunVisitor (METHOD §3, §4, §7): a segment's runs visited through the packed sampler (float rays,
// int16 voxels) give the bits, first hit and counters of the cell-by-cell loop over the same voxel
// values as floats, with and without shading, the chunk's opacity, and termination.
#include "renderer/integrate/run_visitor.h"

#include <gtest/gtest.h>

#include <vector>

namespace focal::kernel {
namespace {

constexpr int kN = 24;

// m = S = 1; chunkOpacity false leaves the opacity to the scalar code (as `boundary` with a soft
// mask does) while the chunk still classifies.
struct Policy {
    bool chunkOpacityOk = true;
    const std::uint8_t* hardMask() const { return nullptr; }
    bool chunkOpacity(ChunkClassify&) const { return chunkOpacityOk; }
    bool pre(const Vec3<float>&, float&) const { return true; }
    float post(const Vec3<float>&, Vec3<float>&, bool&) const { return 1.0f; }
};

struct Scene {
    std::vector<std::int16_t> voxels16;
    std::vector<float> voxelsF;
    TransferFunction tf;
    TfLut lut;

    // A value field that wraps from -400 to 250: the TF is clear below -200, so the hull drops
    // some cells, and dense enough above that a ray can terminate.
    static TransferFunction makeTf() {
        TransferFunction t;
        t.points = {{-1024.0f, vec3(0.0f), 0.0f},
                    {-200.0f, vec3(0.2f, 0.3f, 0.9f), 0.0f},
                    {0.0f, vec3(0.8f, 0.5f, 0.3f), 0.3f},
                    {250.0f, vec3(1.0f), 0.9f}};
        return t;
    }
    Scene() : tf(makeTf()), lut(tf) {
        for (int z = 0; z < kN; ++z) {
            for (int y = 0; y < kN; ++y) {
                for (int x = 0; x < kN; ++x) {
                    const int v = (x * 37 + y * 11 + z * 5) % 650 - 400;
                    voxels16.push_back(static_cast<std::int16_t>(v));
                    voxelsF.push_back(static_cast<float>(v));
                }
            }
        }
    }
};

struct Result {
    AccumulatorT<float> acc;
    RayRecord record;
    FrameCounters counters;
};

RayKernel<float> testRay(double jitter) {
    RayKernel<float> r;
    r.oIdxD = dvec3(-0.5, 3.3, 7.1);
    r.dIdxD = glm::normalize(dvec3(1.0, 0.2, 0.1));
    r.oIdx = Vec3<float>(r.oIdxD);
    r.dIdx = Vec3<float>(r.dIdxD);
    r.dirWorld = r.dIdx;
    r.lattice = RayLattice(0.13, jitter);
    return r;
}

// One segment through ContextBlockRun, a CellCompositor and a RunVisitor, as compositeCells
// wires them, without bricks (one run per stretch of units).
template <typename V>
Result visitSegment(const Scene& sc, const V* voxels, const Policy& policy, bool shading, float eps,
                    double jitter) {
    FrameKernel<float, V> fk;
    fk.field = VoxelSampler<V, float>::make(voxels, ivec3(kN));
    fk.terminationEps = eps;
    fk.gradEps = 1e-3f;
    const Classifier<float> cls{&sc.lut, &sc.tf, nullptr, sc.tf.hRefMm};
    const RayKernel<float> ray = testRay(jitter);
    const Segment seg{SegmentRole::Back, 0.41, 23.7};
    const SegmentCells cells(ray.lattice, seg.t0, seg.t1);
    PixelBlocks px;
    px.rayB = 1e9;
    Result r;
    ContextBlockRun<float> run(px, ray.lattice, seg, cells.range, r.acc, eps, r.counters, r.record);
    const CellCompositor<float, V, Policy> cell{
        fk, ray, cls, policy, r.acc, run.block(), r.record, 1.0f, 1.0 / sc.tf.hRefMm, shading};
    const ChunkSetup chunk(cell);
    RunVisitor<float, V, Policy> visit(cell, run, chunk, r.counters);
    run.integrate([&](std::int64_t k0, std::int64_t k1) { return visit(cells, k0, k1); });
    return r;
}

void expectSame(const Result& chunked, const Result& scalar, const char* what) {
    EXPECT_EQ(chunked.acc.colour.x, scalar.acc.colour.x) << what;
    EXPECT_EQ(chunked.acc.colour.y, scalar.acc.colour.y) << what;
    EXPECT_EQ(chunked.acc.colour.z, scalar.acc.colour.z) << what;
    EXPECT_EQ(chunked.acc.transmittance, scalar.acc.transmittance) << what;
    EXPECT_EQ(chunked.record.firstHitT, scalar.record.firstHitT) << what;
    EXPECT_EQ(chunked.counters.cellsSampled, scalar.counters.cellsSampled) << what;
    EXPECT_EQ(chunked.counters.cellsTerminated, scalar.counters.cellsTerminated) << what;
}

TEST(RunVisitor, PackedRunsGiveTheCellLoopsBits) {
    const Scene sc;
    for (const bool shading : {false, true}) {
        for (const bool chunkOpacity : {true, false}) {
            for (const double jitter : {0.0, 0.61}) {
                const Policy policy{chunkOpacity};
                const Result chunked =
                    visitSegment(sc, sc.voxels16.data(), policy, shading, 0.0f, jitter);
                const Result scalar =
                    visitSegment(sc, sc.voxelsF.data(), policy, shading, 0.0f, jitter);
                expectSame(chunked, scalar, shading ? "shaded" : "unshaded");
                EXPECT_LT(chunked.acc.transmittance, 0.5f);  // the hit is inside
                EXPECT_EQ(chunked.counters.cellsTerminated, 0u);
            }
        }
    }
}

TEST(RunVisitor, APackedRunStopsWhereTheCellLoopTerminates) {
    const Scene sc;
    for (const float eps : {0.3f, 0.05f}) {
        const Policy policy;
        const Result chunked = visitSegment(sc, sc.voxels16.data(), policy, false, eps, 0.25);
        const Result scalar = visitSegment(sc, sc.voxelsF.data(), policy, false, eps, 0.25);
        expectSame(chunked, scalar, "terminated");
        EXPECT_GT(chunked.counters.cellsTerminated, 0u);
        EXPECT_LE(chunked.acc.transmittance, eps);
    }
}

}  // namespace
}  // namespace focal::kernel
