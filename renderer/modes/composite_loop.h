// The emission-absorption cell loop shared by `dvr` and `boundary` (METHOD §3, §4): per cell
// alpha' = clamp(alpha_tf * m * gamma * S, 0, 1), alpha_k = correctOpacity(alpha', dt/h_ref),
// C += T alpha_k c, T *= 1 - alpha_k; early termination at T <= eps. A policy supplies m and S.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "renderer/modes/modes.h"
#include "renderer/shading.h"

namespace focal::kernel {

// Policy: bool pre(p, T& m) (false: cell contributes nothing, skip the sample);
//         T post(p, Vec3<T>& g, bool& haveG) (extra opacity factor, may fetch the gradient);
//         const std::uint8_t* hardMask() (what pre() tests, when that is all it does, or null);
//         bool chunkOpacity(ChunkClassify&) (true when the chunk can compute m * post() too,
//         after filling in what it needs).
// The float / int16 path samples interior cells in packed runs (sampleRun, bit for bit the
// scalar f) and composites them in order, so the picture is the same with SIMD on or off.
template <typename T, typename V, typename Policy>
inline void compositeCells(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                           const Classifier<T>& cls, const std::uint8_t* skipDistance, bool shading,
                           const Policy& policy, AccumulatorT<T>& acc, FrameCounters& counters,
                           RayRecord& record) {
    const T factor = static_cast<T>(seg.opacityFactor);
    if (!(factor > T(0))) {
        return;
    }
    const double invHRef = 1.0 / static_cast<double>(cls.hRefMm);
    // A classified cell: shade, composite, note the hit; false when the ray terminates.
    auto emit = [&](const LatticeCell& c, const Vec3<T>& p, Vec3<T> col, T alpha, Vec3<T> g,
                    bool haveG) {
        if (!(alpha > T(0))) {
            return true;
        }
        if (shading) {
            if (!haveG) {
                g = gradientWorld(fk, p);
            }
            col = shadeHeadlight(col, headlightCosine(g, ray.dirWorld, fk.gradEps), fk.light);
        }
        acc.add(col, alpha);
        noteHit(acc, c.mid, record);
        return !acc.terminated(fk.terminationEps);
    };
    // One cell; classify() gives cls(f(p), p) (computed here, or taken from a chunk).
    // maskTested: the chunk already found the hard mask set here, which is all pre() decides.
    auto body = [&](const LatticeCell& c, const Vec3<T>& p, auto&& classify,
                    bool maskTested = false) {
        T m = T(1);
        if (!maskTested && !policy.pre(p, m)) {
            return true;
        }
        const Vec4<T> rgba = classify();
        if (!(rgba.w > T(0))) {
            return true;
        }
        Vec3<T> g(0);
        bool haveG = false;
        T ap = rgba.w * factor * m;
        ap *= policy.post(p, g, haveG);
        ap = clampOrLo(ap, T(0), T(1));
        const T alpha = fastCorrectOpacity(ap, static_cast<T>(c.length * invHRef));
        return emit(c, p, Vec3<T>(rgba), alpha, g, haveG);
    };
    auto visit = [&](const LatticeCell& c, const Vec3<T>& p) {
        return body(c, p, [&] { return cls(fk.field(p), p); });
    };
    // Hull of the values the classification can see: alpha is exactly 0 outside it (TfLut), so
    // a chunk's cells outside it need no classification. Label objects see any value.
    float hullLo = -std::numeric_limits<float>::infinity();
    float hullHi = std::numeric_limits<float>::infinity();
    if (cls.lut != nullptr && cls.labels == nullptr) {
        const std::vector<ValueRange>& pos = cls.lut->positiveRanges();
        if (pos.empty()) {
            hullLo = std::numeric_limits<float>::infinity();  // nothing is a candidate
            hullHi = -hullLo;
        } else {
            // widened a little: soft object edges are computed in float here, double there
            hullLo = pos.front().lo - (1e-5f * std::fabs(pos.front().lo) + 1e-5f);
            hullHi = pos.back().hi + (1e-5f * std::fabs(pos.back().hi) + 1e-5f);
        }
    }
    auto visitRun = [&](const SegmentCells& cells, std::int64_t k0, std::int64_t k1) {
        if constexpr (std::is_same_v<T, float> && std::is_same_v<V, std::int16_t>) {
            // Interior cells in chunks; the two clipped end cells through visitCells.
            const std::int64_t i0 = std::max(k0, cells.range.first + 1);
            const std::int64_t i1 = std::min(k1, cells.range.last - 1);
            if (i1 >= i0) {
                if (!visitCells(ray, cells, k0, i0 - 1, counters, visit)) {
                    return false;
                }
                const ChunkRay cr = chunkRay(fk.field, ray, policy.hardMask());
                // The LUT is looked up in the chunk too (same bits); plain emission-absorption
                // also takes the chunk's corrected opacity.
                ChunkClassify classify;
                const ChunkClassify* classifyIn = nullptr;
                bool chunkOpacity = false;  // the chunk computes the cell's whole opacity
                if (cls.lut != nullptr && cls.labels == nullptr) {
                    classify.lut = cls.lut->tables();
                    classify.opacityFactor = factor;
                    classify.cellOverHRef = static_cast<float>(cells.lat.step() * invHRef);
                    classifyIn = &classify;
                    chunkOpacity = policy.chunkOpacity(classify);
                    // Shading reads the feature gradient (gradientWorld): the chunk fetches it.
                    if (chunkOpacity && shading && classify.gradient == nullptr &&
                        fk.features != nullptr && fk.features->gradientPart() != nullptr) {
                        classify.gradient = fk.features->gradientPart()->quantised.front().data();
                        classify.gradScale = fk.features->gradientScale();
                    }
                }
                // Runs of up to 64 cells when a hard mask thins them (packed gathers pay off);
                // 16 otherwise, so a terminating ray wastes at most one chunk of samples.
                const int runCells = cr.mask != nullptr ? kRunCells : kChunkCells;
                RunSamples s;
                for (std::int64_t k = i0; k <= i1; k += runCells) {
                    const int n = static_cast<int>(std::min<std::int64_t>(runCells, i1 - k + 1));
                    sampleRun(cr, k, n, hullLo, hullHi, classifyIn, s);
                    // Cells outside the hull classify to alpha 0 and add nothing: not in s.
                    for (int slot = 0; slot < s.count; ++slot) {
                        const int i = s.cell[slot];
                        const Vec3<T> p(s.px[slot], s.py[slot], s.pz[slot]);
                        const LatticeCell c = cells.cell(k + i);
                        const bool classified =
                            classifyIn != nullptr && ((s.exact >> slot) & 1u) == 0;
                        bool go = true;
                        if (!classified) {
                            go = body(c, p, [&] { return cls(s.value[slot], p); });
                        } else if (chunkOpacity) {
                            const bool haveG = classify.gradient != nullptr;
                            go = emit(
                                c, p, Vec3<T>(s.red[slot], s.green[slot], s.blue[slot]),
                                s.alpha[slot],
                                haveG ? Vec3<T>(s.gx[slot], s.gy[slot], s.gz[slot]) : Vec3<T>(0),
                                haveG);
                        } else {
                            go = body(
                                c, p,
                                [&] {
                                    return Vec4<T>(s.red[slot], s.green[slot], s.blue[slot],
                                                   s.opacity[slot]);
                                },
                                cr.mask != nullptr);
                        }
                        if (!go) {
                            counters.cellsSampled += static_cast<std::uint64_t>(i + 1);
                            counters.cellsTerminated +=
                                static_cast<std::uint64_t>(cells.range.last - (k + i));
                            return false;
                        }
                    }
                    counters.cellsSampled += static_cast<std::uint64_t>(n);
                }
                return visitCells(ray, cells, i1 + 1, k1, counters, visit);
            }
        }
        return visitCells(ray, cells, k0, k1, counters, visit);
    };
    walkVisibleCells(ray, seg.t0, seg.t1, fk.bricks, skipDistance, counters, visitRun);
}

}  // namespace focal::kernel
