// `dvr` for the context and the focal region (METHOD §5, §6): plain emission-absorption with the
// region's own TF (and objects), optional Blinn-Phong headlight shading.
// Skipping: bricks whose value range the TF maps to zero opacity (TfLut::transparentOver).
#include "renderer/integrate/composite_loop.h"

namespace focal::kernel {
namespace {

struct PlainPolicy {
    const std::uint8_t* hardMask() const { return nullptr; }
    bool chunkOpacity(ChunkClassify&) const { return true; }  // m = S = 1
    template <typename T>
    bool pre(const Vec3<T>&, T&) const {
        return true;
    }
    template <typename T>
    T post(const Vec3<T>&, Vec3<T>&, bool&) const {
        return T(1);
    }
};

}  // namespace

template <typename T, typename V>
void integrateDvr(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                  const Classifier<T>& cls, const std::uint8_t* skipDistance, bool shading,
                  AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                  const PixelBlocks& blocks) {
    compositeCells(fk, ray, seg, cls, skipDistance, shading, PlainPolicy{}, acc, counters, record,
                   blocks);
}

#define FOCAL_INST_DVR(T, V)                                                                    \
    template void integrateDvr<T, V>(const FrameKernel<T, V>&, const RayKernel<T>&,             \
                                     const Segment&, const Classifier<T>&, const std::uint8_t*, \
                                     bool, AccumulatorT<T>&, FrameCounters&, RayRecord&,        \
                                     const PixelBlocks&);
FOCAL_KERNEL_INSTANTIATE(FOCAL_INST_DVR)

}  // namespace focal::kernel
