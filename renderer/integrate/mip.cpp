// Focal `mip` (METHOD §6): the maximum of f over the segment's cells, classified by the focal TF;
// one layer with alpha = alpha_tf(max) * opacityScale (per h_ref, not step-corrected).
// Skipping is exact: a brick whose maximum cannot exceed the running maximum is removed.
#include "renderer/integrate/modes.h"

namespace focal::kernel {

template <typename T, typename V>
void integrateMip(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                  AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record) {
    T best = -std::numeric_limits<T>::infinity();
    double bestT = kInfinity;
    Vec3<T> bestP(0);
    walkCells(
        ray, seg.t0, seg.t1, fk.bricks, counters,
        [&](const LatticeCell& c, const Vec3<T>& p) {
            const T f = fk.field(p);
            if (f > best) {
                best = f;
                bestT = c.mid;
                bestP = p;
            }
            return true;
        },
        [&](int id, std::int64_t, std::int64_t) {
            const BrickInfo& b = fk.bricks->brick(id);
            return b.minValue <= b.maxValue && static_cast<T>(b.maxValue) <= best;
        });
    if (!(bestT < kInfinity)) {
        return;
    }
    const Vec4<T> rgba = fk.focal(best, bestP);
    const T alpha =
        rgba.w * static_cast<T>(fk.foc.mip.opacityScale) * static_cast<T>(seg.opacityFactor);
    acc.addPremultiplied(premultiply(Vec3<T>(rgba), alpha));
    noteHit(acc, bestT, record);
}

#define FOCAL_INST_MIP(T, V)                                                           \
    template void integrateMip<T, V>(const FrameKernel<T, V>&, const RayKernel<T>&,    \
                                     const Segment&, AccumulatorT<T>&, FrameCounters&, \
                                     RayRecord&);
FOCAL_KERNEL_INSTANTIATE(FOCAL_INST_MIP)

}  // namespace focal::kernel
