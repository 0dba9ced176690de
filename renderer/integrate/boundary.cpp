// Context `boundary` (METHOD §5, paper Eq. 1-2): emission-absorption only where the boundary mask
// is set (nearest mask voxel, or the trilinear soft mask), opacity times the silhouette term S.
// The mask is read before the sample is classified, so off-mask cells cost one byte load.
#include "renderer/integrate/composite_loop.h"

namespace focal::kernel {
namespace {

template <typename T, typename V>
struct BoundaryPolicy {
    const FrameKernel<T, V>* fk;
    Vec3<T> view;
    T kn, ks, n;
    bool soft;
    bool silhouette;  // false when the gradient was not built (S = kn everywhere)

    // The hard mask decides pre() alone: the chunk sampler may test it for 16 cells at once.
    const std::uint8_t* hardMask() const { return soft ? nullptr : fk->features->maskData(); }
    // The chunk repeats post() for the hard mask and an integer exponent (powUnit's squaring).
    bool chunkOpacity(ChunkClassify& c) const {
        if (soft || !silhouette || !(n >= T(0) && n <= T(64) && n == std::floor(n)) ||
            fk->features->gradientPart() == nullptr) {
            return false;
        }
        c.gradient = fk->features->gradientPart()->quantised.front().data();
        c.silhouette = true;
        c.gradScale = fk->features->gradientScale();
        c.viewX = static_cast<float>(view.x);
        c.viewY = static_cast<float>(view.y);
        c.viewZ = static_cast<float>(view.z);
        c.kn = static_cast<float>(kn);
        c.ks = static_cast<float>(ks);
        c.gradEps = static_cast<float>(fk->gradEps);
        c.exponent = static_cast<int>(n);
        return true;
    }
    bool pre(const Vec3<T>& p, T& m) const {
        if (soft) {
            m = featureSoftMask(*fk, p);
            return m > T(0);
        }
        return featureMaskNearest(*fk, p);
    }
    T post(const Vec3<T>& p, Vec3<T>& g, bool& haveG) const {
        if (!silhouette) {
            return kn;
        }
        g = featureGradient(*fk, p);
        haveG = true;
        return silhouetteTerm(g, view, kn, ks, n, fk->gradEps);
    }
};

}  // namespace

template <typename T, typename V>
void integrateBoundary(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                       AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                       const PixelBlocks& blocks) {
    if (fk.features == nullptr || !fk.features->hasMask()) {
        return;  // no mask: nothing is a boundary (requiredFeatures() asks for it)
    }
    const BoundarySettings& b = fk.ctx.boundary;
    const BoundaryPolicy<T, V> policy{&fk,
                                      ray.dirWorld,
                                      static_cast<T>(b.kn),
                                      static_cast<T>(b.ks),
                                      static_cast<T>(b.n),
                                      b.softMask,
                                      fk.features->hasGradient()};
    compositeCells(fk, ray, seg, fk.context, fk.contextSkip, fk.ctx.shading, policy, acc, counters,
                   record, blocks);
}

#define FOCAL_INST_BOUNDARY(T, V)                                                           \
    template void integrateBoundary<T, V>(const FrameKernel<T, V>&, const RayKernel<T>&,    \
                                          const Segment&, AccumulatorT<T>&, FrameCounters&, \
                                          RayRecord&, const PixelBlocks&);
FOCAL_KERNEL_INSTANTIATE(FOCAL_INST_BOUNDARY)

}  // namespace focal::kernel
