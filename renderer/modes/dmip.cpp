// Context `dmip` (METHOD §5): value = max over cells with M = 1 (nearest mask voxel) of
// w(f) * (1 - kd * depth), w = clamp((f - L) / (H - L), 0, 1); one layer, RGBA = ramp(value),
// alpha = value * opacityScale * gamma. f is the CT value (contour source "value") or |g|
// ("gradient").
#include <limits>

#include "renderer/modes/modes.h"

namespace focal::kernel {

template <typename T, typename V>
void integrateDmip(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                   AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record) {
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
        if (!feat.maskNearest(vec3(p))) {
            return true;
        }
        return take(c, useMagnitude ? static_cast<T>(feat.magnitudeAt(vec3(p))) : fk.field(p));
    };
    // Chunks test the mask and pass values <= L (weight 0 cannot beat best >= 0).
    auto chunkCell = [&](const LatticeCell& c, const Vec3<T>&, T f) { return take(c, f); };
    walkRuns(
        ray, seg.t0, seg.t1, fk.bricks, counters,
        [&](const SegmentCells& cells, std::int64_t k0, std::int64_t k1) {
            if (useMagnitude) {
                return visitCells(ray, cells, k0, k1, counters, cell);
            }
            return visitRunChunked(fk.field, ray, cells, k0, k1, static_cast<float>(lo),
                                   std::numeric_limits<float>::infinity(), feat.maskData(),
                                   counters, chunkCell, cell);
        },
        [&](int id, std::int64_t, std::int64_t) {
            // Exact: a brick without mask voxels, or whose largest possible value cannot beat the
            // running maximum (w <= w(max) and the depth factor is <= 1), changes nothing.
            const BrickInfo& b = fk.bricks->brick(id);
            if (!b.anyMask) {
                return true;
            }
            const T hi = useMagnitude ? static_cast<T>(b.maxMagnitude) : static_cast<T>(b.maxValue);
            return b.minValue <= b.maxValue && weight(hi) <= best;
        });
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
                                      RayRecord&);
FOCAL_KERNEL_INSTANTIATE(FOCAL_INST_DMIP)

}  // namespace focal::kernel
