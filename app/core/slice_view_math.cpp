// Slice view <-> screen <-> world mapping (paper §6; METHOD §0 worldFromIndex).
// Pure arithmetic over SliceAxes; the panel never rounds positions, only the slice index is rounded
// (to the nearest voxel plane, ties away from zero by std::lround).
#include "app/core/slice_view_math.h"

#include <algorithm>
#include <cmath>

namespace focal::app {

SliceLayout fitSlice(const SliceAxes& axes, const ScreenRect& panel, double zoom, dvec2 panPx) {
    const double widthMm = double(axes.dimU) * axes.spacingU;
    const double heightMm = double(axes.dimV) * axes.spacingV;
    const double pxPerMm = std::min(panel.w / widthMm, panel.h / heightMm) * std::max(zoom, 1e-3);
    SliceLayout layout;
    layout.pxPerU = pxPerMm * axes.spacingU;
    layout.pxPerV = pxPerMm * axes.spacingV;
    const dvec2 size(widthMm * pxPerMm, heightMm * pxPerMm);
    layout.originPx = dvec2(panel.x + 0.5 * panel.w, panel.y + 0.5 * panel.h) - 0.5 * size + panPx;
    return layout;
}

dvec2 screenFromImage(const SliceLayout& layout, double u, double v) {
    return layout.originPx + dvec2(u * layout.pxPerU, v * layout.pxPerV);
}

dvec2 imageFromScreen(const SliceLayout& layout, const dvec2& screenPx) {
    const dvec2 d = screenPx - layout.originPx;
    return {d.x / layout.pxPerU, d.y / layout.pxPerV};
}

dvec3 worldFromScreen(const Volume& volume, const SliceAxes& axes, const SliceLayout& layout,
                      int sliceIndex, const dvec2& screenPx) {
    const dvec2 uv = imageFromScreen(layout, screenPx);
    return volume.worldFromIndex(indexFromImage(axes, uv.x, uv.y, double(sliceIndex)));
}

dvec2 screenFromWorld(const Volume& volume, const SliceAxes& axes, const SliceLayout& layout,
                      const dvec3& worldMm) {
    const dvec3 uvs = imageFromIndex(axes, volume.indexFromWorld(worldMm));
    return screenFromImage(layout, uvs.x, uvs.y);
}

dvec3 worldFromImageFraction(const Volume& volume, const SliceAxes& axes, int sliceIndex, double fu,
                             double fv) {
    return volume.worldFromIndex(
        indexFromImage(axes, fu * double(axes.dimU), fv * double(axes.dimV), double(sliceIndex)));
}

int sliceContaining(const Volume& volume, const SliceAxes& axes, const dvec3& worldMm) {
    const double s = volume.indexFromWorld(worldMm)[axes.sliceAxis];
    if (!std::isfinite(s)) {
        return 0;
    }
    const double clamped = std::clamp(s, 0.0, double(axes.sliceCount - 1));
    return int(std::lround(clamped));
}

}  // namespace focal::app
