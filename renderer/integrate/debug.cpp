// Debug views (METHOD §7: make each stage visible): depth of the first hit, |g| and mask MIPs,
// brick occupancy and samples per lattice cell. Each is an opaque grey level in [0, 1].
// Depth: 1 at z_near, 0 at z_far of the box (dmip's normalisation); background where nothing is
// hit.
#include "renderer/integrate/modes.h"

namespace focal::kernel {

template <typename T, typename V>
RgbaT<T> debugPixel(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const SegmentList& segs,
                    DebugView view, FrameCounters& counters) {
    auto grey = [](double g) {
        const T v = static_cast<T>(std::fmin(std::fmax(g, 0.0), 1.0));
        return RgbaT<T>{v, v, v, T(1)};
    };
    auto noSkip = [](int, std::int64_t, std::int64_t) { return false; };
    switch (view) {
        case DebugView::None:
            return {};
        case DebugView::Depth: {
            AccumulatorT<T> acc;
            RayRecord rec;
            for (const Segment& s : segs) {
                if (s.role == SegmentRole::Focal) {
                    integrateFocal(fk, ray, s, acc, counters, rec, PixelBlocks{});
                } else {
                    integrateContext(fk, ray, s, acc, counters, rec, PixelBlocks{});
                }
                if (acc.terminated(fk.terminationEps)) {
                    break;
                }
            }
            if (!(rec.firstHitT < kInfinity)) {
                return {};
            }
            return grey(1.0 - ray.depth(rec.firstHitT));
        }
        case DebugView::GradientMagnitude:
        case DebugView::Mask: {
            const FeatureVolumes* f = fk.features;
            const bool mag = view == DebugView::GradientMagnitude;
            if (f == nullptr || (mag ? !f->hasMagnitude() : !f->hasMask())) {
                return {};
            }
            const double maxMag = fk.reference != nullptr ? fk.reference->maxMagnitude()
                                                          : static_cast<double>(f->maxMagnitude());
            const double scale = mag && maxMag > 0.0 ? 1.0 / maxMag : 1.0;
            double best = 0.0;
            for (const Segment& s : segs) {
                walkCells(
                    ray, s.t0, s.t1, nullptr, counters,
                    [&](const LatticeCell&, const Vec3<T>& p) {
                        const double v = mag ? static_cast<double>(featureMagnitude(fk, p)) * scale
                                             : (featureMaskNearest(fk, p) ? 1.0 : 0.0);
                        best = std::fmax(best, v);
                        return best < 1.0;
                    },
                    noSkip);
            }
            return segs.count > 0 ? grey(best) : RgbaT<T>{};
        }
        case DebugView::BrickOccupancy:
        case DebugView::SamplesPerPixel: {
            if (segs.count == 0) {
                return {};
            }
            FrameCounters local;
            AccumulatorT<T> acc;
            RayRecord rec;
            for (const Segment& s : segs) {
                if (s.role == SegmentRole::Focal) {
                    integrateFocal(fk, ray, s, acc, local, rec, PixelBlocks{});
                } else {
                    integrateContext(fk, ray, s, acc, local, rec, PixelBlocks{});
                }
                if (acc.terminated(fk.terminationEps)) {
                    break;
                }
            }
            counters += local;
            if (view == DebugView::BrickOccupancy) {
                const auto visited = static_cast<double>(local.bricksVisited);
                return visited > 0.0
                           ? grey(1.0 - static_cast<double>(local.bricksSkipped) / visited)
                           : grey(0.0);
            }
            const auto total = static_cast<double>(local.cellsSampled + local.cellsSkipped +
                                                   local.cellsTerminated);
            return total > 0.0 ? grey(static_cast<double>(local.cellsSampled) / total) : grey(0.0);
        }
    }
    return {};
}

#define FOCAL_INST_DEBUG(T, V)                                                        \
    template RgbaT<T> debugPixel<T, V>(const FrameKernel<T, V>&, const RayKernel<T>&, \
                                       const SegmentList&, DebugView, FrameCounters&);
FOCAL_KERNEL_INSTANTIATE(FOCAL_INST_DEBUG)

}  // namespace focal::kernel
