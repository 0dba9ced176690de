// Context `dmip` (METHOD §5): value = max over cells with M = 1 (nearest mask voxel) of
// w(f) * (1 - kd * depth), w = clamp((f - L) / (H - L), 0, 1); one layer, RGBA = ramp(value),
// alpha = value * opacityScale * gamma. f is the CT value (contour source "value") or |g|
// ("gradient").
#include <algorithm>
#include <limits>
#include <type_traits>

#include "renderer/integrate/modes.h"

namespace focal::kernel {

template <typename T, typename V>
void integrateDmip(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                   AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                   const PixelBlocks& blocks) {
    if (fk.features == nullptr || !fk.features->hasMask()) {
        return;
    }
    const DmipSettings& d = fk.ctx.dmip;
    const T lo = static_cast<T>(d.windowLoHu);
    const T invWidth = T(1) / static_cast<T>(d.windowHiHu - d.windowLoHu);
    const T kd = static_cast<T>(d.kd);
    const bool useMagnitude =
        fk.features->settings().contourSource == ContourSource::GradientMagnitude &&
        fk.features->hasMagnitude();
    const FeatureVolumes& feat = *fk.features;
    auto weight = [&](T f) { return clampOrLo((f - lo) * invWidth, T(0), T(1)); };
    T best = T(0);
    double bestT = kInfinity;
    auto take = [&](const LatticeCell& c, T f) {
        const T w = weight(f);
        const T val = w * (T(1) - kd * static_cast<T>(ray.depth(c.mid)));
        if (val > best) {
            best = val;
            bestT = c.mid;
        }
        return true;
    };
    auto cell = [&](const LatticeCell& c, const Vec3<T>& p) {
        if (!featureMaskNearest(fk, p)) {
            return true;
        }
        return take(c, useMagnitude ? featureMagnitude(fk, p) : fk.field(p));
    };
    // Chunks test the mask and pass values <= L (weight 0 cannot beat best >= 0).
    auto chunkCell = [&](const LatticeCell& c, const Vec3<T>&, T f) { return take(c, f); };
    const SegmentCells cells(ray.lattice, seg.t0, seg.t1);
    if (cells.range.empty()) {
        return;
    }
    auto visit = [&](std::int64_t k0, std::int64_t k1) {
        if (useMagnitude) {
            visitCells(ray, cells, k0, k1, counters, cell);
        } else {
            visitRunChunked(fk.field, ray, cells, k0, k1, static_cast<float>(lo),
                            std::numeric_limits<float>::infinity(), feat.maskData(), counters,
                            chunkCell, cell);
        }
    };
    // The maximum (best, bestT) of the cells kFrom..kTo, strictly greater than the best so far.
    // Consecutive bricks that are not skipped are scanned as one run of up to kPendingCells
    // cells (one sampler call per brick cost dmip a third of its frame: brick size 32 against 8
    // was 35 % faster on the liver, measured). A brick is then tested against the maximum
    // before the pending cells: a lower one, so it is skipped less often but never wrongly, and
    // the cells are still scanned in order, so the maximum and its cell are the same.
    constexpr std::int64_t kPendingCells = 64;
    auto scan = [&](std::int64_t kFrom, std::int64_t kTo) {
        std::int64_t pendingFrom = 0;
        std::int64_t pendingTo = -1;
        auto flush = [&] {
            if (pendingTo >= pendingFrom) {
                visit(pendingFrom, pendingTo);
            }
            pendingTo = pendingFrom - 1;
        };
        walkRuns(
            ray, cells, kFrom, kTo, fk.bricks, counters,
            [&](const SegmentCells&, std::int64_t k0, std::int64_t k1) {
                if (pendingTo >= pendingFrom && k0 == pendingTo + 1 &&
                    k1 - pendingFrom < kPendingCells) {
                    pendingTo = k1;
                } else {
                    flush();
                    pendingFrom = k0;
                    pendingTo = k1;
                }
                return true;
            },
            [&](int id, std::int64_t, std::int64_t) {
                // Exact: a brick without mask voxels, or whose largest possible value cannot beat
                // the running maximum (w <= w(max) and the depth factor is <= 1), changes nothing.
                const BrickInfo& b = fk.bricks->brick(id);
                if (!b.anyMask) {
                    flush();
                    return true;
                }
                const T hi =
                    useMagnitude ? static_cast<T>(b.maxMagnitude) : static_cast<T>(b.maxValue);
                const bool skip = b.minValue <= b.maxValue && weight(hi) <= best;
                if (skip) {
                    flush();
                }
                return skip;
            });
        flush();
    };
    if constexpr (std::is_same_v<T, float>) {
        if (blocks.values != nullptr && blocks.read) {
            // Blocks (ContextBlockCache), in the frames that read it (recasts): the segment's
            // maximum is the first of the blocks' maxima that no later one exceeds, as the cell
            // scan's (strictly greater wins, so the first cell of the maximum). A block's value is
            // its maximum and the cell holding it; the ghost factor applies to the layer only, so
            // values serve every front treatment. Scanned from 0, a block skips only bricks that
            // cannot beat its own maximum, a weaker test than the ray's running maximum: a whole
            // frame filling the cache this way took 20 % more cells and 30 % more time on the
            // liver (measured), so whole frames scan the ray and store nothing, and a recast
            // stores what it scans.
            const std::int64_t bFirst = contextBlockOf(cells.range.first);
            const std::int64_t bLast = contextBlockOf(cells.range.last);
            auto uncut = [&](std::int64_t j) {
                return (j > bFirst && j < bLast) || blockInsideSegment(ray.lattice, j, blocks, seg);
            };
            T segBest = T(0);
            double segBestT = kInfinity;
            for (std::int64_t j = bFirst; j <= bLast; ++j) {
                const std::int64_t i = j - blocks.firstBlock;
                ContextBlockValue* v =
                    i >= 0 && i < blocks.count && uncut(j) ? blocks.values + i : nullptr;
                T blockBest = T(0);
                double blockBestT = kInfinity;
                if (v != nullptr && v->known() && !v->focal()) {
                    blockBest = v->r;
                    if (blockBest > T(0)) {
                        blockBestT =
                            cells.cell(j * kContextBlockCells + static_cast<std::int64_t>(v->g))
                                .mid;
                    }
                    ++counters.contextBlocksCached;
                } else {
                    best = T(0);
                    bestT = kInfinity;
                    scan(std::max(cells.range.first, j * kContextBlockCells),
                         std::min(cells.range.last, (j + 1) * kContextBlockCells - 1));
                    blockBest = best;
                    blockBestT = bestT;
                    if (v != nullptr) {
                        // The cell of the maximum, from the block's first cell (exact in float).
                        const float cellOf = best > T(0)
                                                 ? static_cast<float>(ray.lattice.cellOf(bestT) -
                                                                      j * kContextBlockCells)
                                                 : 0.0f;
                        *v = ContextBlockValue::of(best, cellOf, 0.0f, 1.0f, false);
                    }
                }
                if (blockBest > segBest) {
                    segBest = blockBest;
                    segBestT = blockBestT;
                }
            }
            best = segBest;
            bestT = segBestT;
        } else {
            scan(cells.range.first, cells.range.last);
        }
    } else {
        scan(cells.range.first, cells.range.last);
    }
    if (!(best > T(0))) {
        return;
    }
    const Vec3<T> colour = glm::mix(Vec3<T>(d.colourLo), Vec3<T>(d.colourHi), best);
    const T alpha = best * static_cast<T>(d.opacityScale) * static_cast<T>(seg.opacityFactor);
    acc.addPremultiplied(premultiply(colour, alpha));
    noteHit(acc, bestT, record);
}

#define FOCAL_INST_DMIP(T, V)                                                           \
    template void integrateDmip<T, V>(const FrameKernel<T, V>&, const RayKernel<T>&,    \
                                      const Segment&, AccumulatorT<T>&, FrameCounters&, \
                                      RayRecord&, const PixelBlocks&);
FOCAL_KERNEL_INSTANTIATE(FOCAL_INST_DMIP)

}  // namespace focal::kernel
