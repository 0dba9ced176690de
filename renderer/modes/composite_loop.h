// The emission-absorption cell loop shared by `dvr` and `boundary` (METHOD §3, §4): per cell
// alpha' = clamp(alpha_tf * m * gamma * S, 0, 1), alpha_k = correctOpacity(alpha', dt/h_ref),
// C += T alpha_k c, T *= 1 - alpha_k; early termination at T <= eps. A policy supplies m and S.
#pragma once

#include "renderer/modes/modes.h"
#include "renderer/shading.h"

namespace focal::kernel {

// Policy: bool pre(p, T& m) (false: cell contributes nothing, skip the sample);
//         T post(p, Vec3<T>& g, bool& haveG) (extra opacity factor, may fetch the gradient).
template <typename T, typename V, typename Policy>
inline void compositeCells(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                           const Classifier<T>& cls, const std::uint8_t* visible, bool shading,
                           const Policy& policy, AccumulatorT<T>& acc, FrameCounters& counters,
                           RayRecord& record) {
    const T factor = static_cast<T>(seg.opacityFactor);
    if (!(factor > T(0))) {
        return;
    }
    const double invHRef = 1.0 / static_cast<double>(cls.hRefMm);
    const BrickGrid* bricks = visible != nullptr ? fk.bricks : nullptr;
    walkCells(
        ray, seg.t0, seg.t1, bricks, counters,
        [&](const LatticeCell& c, const Vec3<T>& p) {
            T m = T(1);
            if (!policy.pre(p, m)) {
                return true;
            }
            const T v = fk.field(p);
            const Vec4<T> rgba = cls(v, p);
            if (!(rgba.w > T(0))) {
                return true;
            }
            Vec3<T> g(0);
            bool haveG = false;
            T ap = rgba.w * factor * m;
            ap *= policy.post(p, g, haveG);
            ap = clampOrLo(ap, T(0), T(1));
            const T alpha = fastCorrectOpacity(ap, static_cast<T>(c.length * invHRef));
            if (!(alpha > T(0))) {
                return true;
            }
            Vec3<T> col(rgba);
            if (shading) {
                if (!haveG) {
                    g = gradientWorld(fk, p);
                }
                col = shadeHeadlight(col, headlightCosine(g, ray.dirWorld, fk.gradEps), fk.light);
            }
            acc.add(col, alpha);
            noteHit(acc, c.mid, record);
            return !acc.terminated(fk.terminationEps);
        },
        [&](int id, std::int64_t, std::int64_t) { return visible[id] == 0; });
}

}  // namespace focal::kernel
