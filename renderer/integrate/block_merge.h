// Merging known unit values of the ContextBlockCache into a ray (METHOD §6: units composite front
// to back, C += T C_u, T *= T_u): the decision for one unit and the tight loop over middle blocks.
// A value is merged only where integrating its cells would give the same bits (see MergeLimits).
#pragma once

#include <algorithm>
#include <cstdint>

#include "renderer/cache/context_cache.h"
#include "renderer/classify/compositing.h"

namespace focal::kernel {

// What a merged unit must not make the ray's T reach: 1/2 while the first hit is pending, and the
// termination eps. T only falls along a unit, so its end value tells that no cell inside crosses
// either: such a unit is integrated instead, which finds the hit cell, or where the ray stops.
template <typename T>
struct MergeLimits {
    T terminationEps = 0;
    bool hitPending = false;  // no first hit recorded yet (RayRecord::firstHitT == +inf)
};

template <typename T>
inline glm::vec<3, T> unitColour(const ContextBlockValue& v) {
    return glm::vec<3, T>(static_cast<T>(v.red()), static_cast<T>(v.g), static_cast<T>(v.b));
}

// Merges v into acc unless the ray's T would cross a limit in it; false (acc untouched) then.
template <typename T>
inline bool mergeUnit(AccumulatorT<T>& acc, const ContextBlockValue& v,
                      const MergeLimits<T>& limits) {
    const T t = static_cast<T>(v.t);
    const T rayT = acc.transmittance * t;
    if ((limits.hitPending && rayT <= T(0.5)) || rayT <= limits.terminationEps) {
        return false;
    }
    acc.addBlock(unitColour<T>(v), t);
    return true;
}

// Merges slots[0, count) in order while each is known, of the region `focal`, and mergeUnit would
// merge it; returns how many. mergeUnit's tests with the threshold hoisted: no merge records a
// hit, so it is fixed for the stretch (a 5-px focal move 3 % faster than unit by unit, measured).
template <typename T>
inline std::int64_t mergeMiddleBlocks(AccumulatorT<T>& acc, const ContextBlockValue* slots,
                                      std::int64_t count, bool focal,
                                      const MergeLimits<T>& limits) {
    const T eps = limits.terminationEps;
    const T thr = limits.hitPending ? std::max(T(0.5), eps) : eps;
    glm::vec<3, T> c = acc.colour;
    T t = acc.transmittance;
    std::int64_t i = 0;
    for (; i < count; ++i) {
        const ContextBlockValue& v = slots[i];
        if (!v.known() || v.focal() != focal) {
            break;
        }
        const T vt = static_cast<T>(v.t);
        if (t * vt <= thr) {
            break;
        }
        c += t * unitColour<T>(v);
        t *= vt;
    }
    acc.colour = c;
    acc.transmittance = t;
    return i;
}

}  // namespace focal::kernel
