// RunVisitor: the cells of one brick run composited in order through a CellCompositor (METHOD §3,
// §4, §7), each opening its unit first. The float / int16 path samples the interior cells in packed
// runs (sampleRun, bit for bit the scalar f), so the picture is the same with SIMD on or off.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "renderer/integrate/block_run.h"
#include "renderer/integrate/cell_compositor.h"

namespace focal::kernel {

// The packed sampler serves float rays through int16 voxels; the other paths visit cell by cell.
template <typename T, typename V>
inline constexpr bool kChunkedPath = std::is_same_v<T, float>&& std::is_same_v<V, std::int16_t>;

// The values a classification can see: alpha is exactly 0 outside (TfLut), so a chunk's cells
// outside need no classification. Label objects see any value.
struct ValueHull {
    float lo = -std::numeric_limits<float>::infinity();
    float hi = std::numeric_limits<float>::infinity();
};

template <typename T>
inline ValueHull classificationHull(const Classifier<T>& cls) {
    ValueHull hull;
    if (cls.lut != nullptr && cls.labels == nullptr) {
        const std::vector<ValueRange>& pos = cls.lut->positiveRanges();
        if (pos.empty()) {
            hull.lo = std::numeric_limits<float>::infinity();  // nothing is a candidate
            hull.hi = -hull.lo;
        } else {
            // widened a little: soft object edges are computed in float here, double there
            hull.lo = pos.front().lo - (1e-5f * std::fabs(pos.front().lo) + 1e-5f);
            hull.hi = pos.back().hi + (1e-5f * std::fabs(pos.back().hi) + 1e-5f);
        }
    }
    return hull;
}

// The chunk sampler's view of the ray and its classification: the same for every run of the
// segment, so set up once (per run it cost ~5 % of the anchor frame, measured). Unused off the
// chunked path.
struct ChunkSetup {
    ChunkRay ray;
    ChunkClassify classify;
    const ChunkClassify* classifyIn = nullptr;  // &classify when the chunk classifies, else null
    bool opacity = false;                       // the chunk computes the cell's whole opacity
    bool slotsComplete = false;  // ... colour too, lit when shading: CellCompositor::compositeSlots
    ValueHull hull;

    template <typename T, typename V, typename Policy>
    explicit ChunkSetup(const CellCompositor<T, V, Policy>& cell)
        : hull(classificationHull(cell.cls)) {
        if constexpr (kChunkedPath<T, V>) {
            ray = chunkRay(cell.fk.field, cell.ray, cell.policy.hardMask());
            // The LUT is looked up in the chunk too (same bits); plain emission-absorption also
            // takes the chunk's corrected opacity.
            if (cell.cls.lut != nullptr && cell.cls.labels == nullptr) {
                classify.lut = cell.cls.lut->tables();
                classify.opacityFactor = cell.factor;
                classify.cellOverHRef = static_cast<float>(cell.ray.lattice.step() * cell.invHRef);
                classifyIn = &classify;
                opacity = cell.policy.chunkOpacity(classify);
                if (opacity && cell.shading) {
                    shadeInLanes(cell.fk, cell.ray);
                }
            }
            slotsComplete = classifyIn != nullptr && opacity && (!cell.shading || classify.shade);
        }
    }
    ChunkSetup(const ChunkSetup&) = delete;  // classifyIn points into this object
    ChunkSetup& operator=(const ChunkSetup&) = delete;

private:
    // Shading reads the feature gradient (gradientWorld): the chunk fetches it, and shades in the
    // lanes too when the exponent allows.
    template <typename V>
    void shadeInLanes(const FrameKernel<float, V>& fk, const RayKernel<float>& r) {
        if (classify.gradient == nullptr && fk.features != nullptr &&
            fk.features->gradientPart() != nullptr) {
            classify.gradient = fk.features->gradientPart()->quantised.front().data();
            classify.gradScale = fk.features->gradientScale();
        }
        if (classify.gradient != nullptr && shadingInLanes(fk.light)) {
            classify.shade = true;
            classify.light = fk.light;
            classify.viewX = static_cast<float>(r.dirWorld.x);
            classify.viewY = static_cast<float>(r.dirWorld.y);
            classify.viewZ = static_cast<float>(r.dirWorld.z);
            classify.gradEps = static_cast<float>(fk.gradEps);
        }
    }
};

// walkVisibleCells' visitRun(cells, k0, k1) -> bool (false: the ray terminated).
template <typename T, typename V, typename Policy>
class RunVisitor {
public:
    RunVisitor(const CellCompositor<T, V, Policy>& cell, ContextBlockRun<T>& run,
               const ChunkSetup& chunk, FrameCounters& counters)
        : m_cell(cell), m_run(run), m_chunk(chunk), m_counters(counters) {}

    bool operator()(const SegmentCells& cells, std::int64_t k0, std::int64_t k1) {
        if constexpr (kChunkedPath<T, V>) {
            // Interior cells in chunks; the two clipped end cells with them (chunkedCells).
            const std::int64_t i0 = std::max(k0, cells.range.first + 1);
            const std::int64_t i1 = std::min(k1, cells.range.last - 1);
            if (i1 >= i0) {
                return chunkedCells(cells, k0, k1, i0, i1);
            }
        }
        return scalarCells(cells, k0, k1);
    }

private:
    // visitCells over k0..k1, opening each unit where its cells start.
    bool scalarCells(const SegmentCells& cells, std::int64_t k0, std::int64_t k1) {
        for (std::int64_t k = k0; k <= k1;) {
            const std::int64_t kEnd = std::min(k1, m_run.open(k) - 1);
            if (!visitCells(m_cell.ray, cells, k, kEnd, m_counters, m_cell)) {
                return false;
            }
            k = kEnd + 1;
        }
        return true;
    }

    // A clipped end cell sampled with the chunk next to it; false: dropped (no length).
    bool endCell(const SegmentCells& cells, std::int64_t k, RunEndCell& e) const {
        const LatticeCell c = cells.cell(k);
        e = RunEndCell{c.mid, static_cast<float>(c.length * m_cell.invHRef)};
        return c.length > 0.0;
    }

    // Cells k0..k1 whose interior i0..i1 is not empty. The segment's clipped end cells in the run
    // (k0 < i0: its first cell; k1 > i1: its last) are sampled with the chunks next to them
    // (RunEnds), as slots with cell -1 and n: by the scalar cell loop they were 9 % of a 5-px
    // focal move, and the move is 6.4 % faster (paired). A dropped one goes through visitCells.
    bool chunkedCells(const SegmentCells& cells, std::int64_t k0, std::int64_t k1, std::int64_t i0,
                      std::int64_t i1) {
        RunEnds ends;
        bool firstPending = k0 < i0 && endCell(cells, k0, ends.first);
        bool lastPending = k1 > i1 && endCell(cells, k1, ends.last);
        if (!firstPending && !scalarCells(cells, k0, i0 - 1)) {
            return false;
        }
        // Runs of up to 64 cells: the hard mask and the TF hull thin them, and packing the
        // survivors 16 to a vector pays for the cells a terminating ray samples past its end (at
        // most one run): the anchor frame 6 % faster than 16-cell runs, context off 22 %.
        RunSamples s;
        for (std::int64_t k = i0; k <= i1;) {
            ends.before = firstPending;
            const std::int64_t room = kRunCells - (ends.before ? 1 : 0);
            ends.after = lastPending && i1 - k + 1 < room;
            const int n = static_cast<int>(std::min(room, i1 - k + 1));
            sampleRun(m_chunk.ray, k, n, m_chunk.hull.lo, m_chunk.hull.hi, m_chunk.classifyIn, s,
                      ends.before || ends.after ? &ends : nullptr);
            const int before = ends.before ? 1 : 0;
            firstPending = false;
            lastPending = lastPending && !ends.after;
            if (!compositeRun(cells, k, s, before)) {
                return false;
            }
            m_counters.cellsSampled +=
                static_cast<std::uint64_t>(n + before + (ends.after ? 1 : 0));
            k += n;
        }
        // The last cell when it was dropped or found no room in the last chunk.
        return (k1 > i1 && !ends.after) ? scalarCells(cells, i1 + 1, k1) : true;
    }

    // The slots of one sampled run that starts at cell k (`before`: slot 0 is the cell before
    // it). Cells outside the hull classify to alpha 0 and add nothing: they are not in s.
    bool compositeRun(const SegmentCells& cells, std::int64_t k, const RunSamples& s, int before) {
        for (int slot = 0; slot < s.count;) {
            const int i = s.cell[slot];
            // Cells of this slot's unit: the run's cells before the next one.
            const int cellLimit =
                static_cast<int>(std::min<std::int64_t>(m_run.open(k + i) - k, kRunCells));
            if (m_chunk.slotsComplete && ((s.exact >> slot) & 1u) == 0) {
                bool crossed = false;
                slot = m_cell.compositeSlots(s, slot, cellLimit, crossed);
                if (crossed) {
                    // emit()'s tests of that cell, in its order.
                    const int last = s.cell[slot - 1];
                    if (!m_cell.testRay([&] { return cells.cell(k + last).mid; })) {
                        return terminated(cells, k, last, before);
                    }
                }
                continue;
            }
            if (!compositeSlot(cells, k + i, s, slot)) {
                return terminated(cells, k, i, before);
            }
            ++slot;
        }
        return true;
    }

    // One slot, cell kc, through the scalar tests: an `exact` LUT cell, a chunk that did not
    // classify, or one that gave the colour but not the whole opacity.
    bool compositeSlot(const SegmentCells& cells, std::int64_t kc, const RunSamples& s, int slot) {
        const Vec3<T> p(s.px[slot], s.py[slot], s.pz[slot]);
        const bool classified = m_chunk.classifyIn != nullptr && ((s.exact >> slot) & 1u) == 0;
        if (!classified) {
            return m_cell.composite(cells.cell(kc), p,
                                    [&] { return m_cell.cls(s.value[slot], p); });
        }
        if (m_chunk.opacity) {
            const bool haveG = m_chunk.classify.gradient != nullptr;
            return m_cell.emit([&] { return cells.cell(kc).mid; }, p,
                               Vec3<T>(s.red[slot], s.green[slot], s.blue[slot]), s.alpha[slot],
                               haveG ? Vec3<T>(s.gx[slot], s.gy[slot], s.gz[slot]) : Vec3<T>(0),
                               haveG, m_chunk.classify.shade);
        }
        return m_cell.composite(
            cells.cell(kc), p,
            [&] { return Vec4<T>(s.red[slot], s.green[slot], s.blue[slot], s.opacity[slot]); },
            m_chunk.ray.mask != nullptr);
    }

    // The ray terminated at run cell i (cell k + i): the cells sampled, and those it leaves.
    bool terminated(const SegmentCells& cells, std::int64_t k, int i, int before) {
        m_counters.cellsSampled += static_cast<std::uint64_t>(before + i + 1);
        m_counters.cellsTerminated += static_cast<std::uint64_t>(cells.range.last - (k + i));
        return false;
    }

    const CellCompositor<T, V, Policy>& m_cell;
    ContextBlockRun<T>& m_run;
    const ChunkSetup& m_chunk;
    FrameCounters& m_counters;
};

}  // namespace focal::kernel
