// The one switch on ContextMode and the one switch on FocalMode (METHOD §5, §6).
// Adding a mode: one enum value, one settings struct, one modes/<mode>.cpp, one case here.
// Off draws nothing (buildSegments already drops its segments; the case is kept for completeness).
#include "renderer/integrate/modes.h"

namespace focal::kernel {

template <typename T, typename V>
void integrateContext(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                      AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                      const PixelBlocks& blocks) {
    switch (fk.ctx.mode) {
        case ContextMode::Boundary:
            integrateBoundary(fk, ray, seg, acc, counters, record, blocks);
            return;
        case ContextMode::Dmip:
            integrateDmip(fk, ray, seg, acc, counters, record, blocks);
            return;
        case ContextMode::Iso:
            integrateIso(fk, ray, seg, fk.ctx.iso, acc, counters, record);
            return;
        case ContextMode::Dvr:
            integrateDvr(fk, ray, seg, fk.context, fk.contextSkip, fk.ctx.shading, acc, counters,
                         record, blocks);
            return;
        case ContextMode::Off:
            return;
    }
}

template <typename T, typename V>
void integrateFocal(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                    AccumulatorT<T>& acc, FrameCounters& counters, RayRecord& record,
                    const PixelBlocks& blocks) {
    switch (fk.foc.mode) {
        case FocalMode::Dvr:
            integrateDvr(fk, ray, seg, fk.focal, fk.focalSkip, fk.foc.shading, acc, counters,
                         record, blocks);
            return;
        case FocalMode::Mip:
            integrateMip(fk, ray, seg, acc, counters, record);
            return;
        case FocalMode::Iso:
            integrateIso(fk, ray, seg, fk.foc.iso, acc, counters, record);
            return;
    }
}

#define FOCAL_INST_MODES(T, V)                                                             \
    template void integrateContext<T, V>(const FrameKernel<T, V>&, const RayKernel<T>&,    \
                                         const Segment&, AccumulatorT<T>&, FrameCounters&, \
                                         RayRecord&, const PixelBlocks&);                  \
    template void integrateFocal<T, V>(const FrameKernel<T, V>&, const RayKernel<T>&,      \
                                       const Segment&, AccumulatorT<T>&, FrameCounters&,   \
                                       RayRecord&, const PixelBlocks&);
FOCAL_KERNEL_INSTANTIATE(FOCAL_INST_MODES)

}  // namespace focal::kernel
