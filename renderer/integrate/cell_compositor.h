// CellCompositor: one cell's emission-absorption into the open unit (METHOD §3, §4): alpha' =
// clamp(alpha_tf m gamma S, 0, 1), alpha_k = correctOpacity(alpha', dt/h_ref), C += T alpha_k c,
// T *= 1 - alpha_k; the first hit and termination are tested on the ray's T, T_acc * T_unit.
#pragma once

#include <algorithm>
#include <cstdint>

#include "renderer/classify/shading.h"
#include "renderer/integrate/modes.h"

namespace focal::kernel {

// Policy: bool pre(p, T& m) (false: the cell contributes nothing, its sample is not classified);
//         T post(p, Vec3<T>& g, bool& haveG) (extra opacity factor, may fetch the gradient);
//         const std::uint8_t* hardMask() (what pre() tests, when that is all it does, or null);
//         bool chunkOpacity(ChunkClassify&) (true when the chunk can compute m * post() too,
//         after filling in what it needs).
template <typename T, typename V, typename Policy>
struct CellCompositor {
    const FrameKernel<T, V>& fk;
    const RayKernel<T>& ray;
    const Classifier<T>& cls;
    const Policy& policy;
    AccumulatorT<T>& acc;    // the ray's
    AccumulatorT<T>& block;  // the open unit's (ContextBlockRun::block)
    RayRecord& record;
    T factor;        // the segment's opacity factor (gamma on a ghosted front), > 0
    double invHRef;  // 1 / h_ref of the classification
    bool shading;

    // After a cell composited into the open unit: the ray's T (acc's times the unit's, what
    // merging it would give, same rounding) notes the first hit at midOf() -> double, asked for
    // only then (the chunk path's cells need no LatticeCell otherwise); false: the ray stops.
    template <typename MidOf>
    bool testRay(const MidOf& midOf) const {
        const T rayT = acc.transmittance * block.transmittance;
        if (record.firstHitT == kInfinity && rayT <= T(0.5)) {
            record.firstHitT = midOf();
        }
        return !(rayT <= fk.terminationEps);
    }

    // A classified cell: shade, composite, test the ray; false when it terminates.
    // shaded: col is already lit (the chunk shaded it, bit for bit as here).
    template <typename MidOf>
    bool emit(const MidOf& midOf, const Vec3<T>& p, Vec3<T> col, T alpha, Vec3<T> g, bool haveG,
              bool shaded = false) const {
        if (!(alpha > T(0))) {
            return true;
        }
        if (shading && !shaded) {
            if (!haveG) {
                g = gradientWorld(fk, p);
            }
            col = shadeHeadlight(col, headlightCosine(g, ray.dirWorld, fk.gradEps), fk.light);
        }
        block.add(col, alpha);
        return testRay(midOf);
    }

    // Cell c at p, classify() -> Vec4<T> giving cls(f(p), p) (computed, or taken from a chunk).
    // maskTested: the chunk already found the hard mask set here, which is all pre() decides.
    template <typename Classify>
    bool composite(const LatticeCell& c, const Vec3<T>& p, const Classify& classify,
                   bool maskTested = false) const {
        T m = T(1);
        if (!maskTested && !policy.pre(p, m)) {
            return true;
        }
        const Vec4<T> rgba = classify();
        if (!(rgba.w > T(0))) {
            return true;
        }
        Vec3<T> g(0);
        bool haveG = false;
        T ap = rgba.w * factor * m;
        ap *= policy.post(p, g, haveG);
        ap = clampOrLo(ap, T(0), T(1));
        const T alpha = fastCorrectOpacity(ap, static_cast<T>(c.length * invHRef));
        return emit([&] { return c.mid; }, p, Vec3<T>(rgba), alpha, g, haveG);
    }

    // visitCells' visit: the cell sampled and classified here.
    bool operator()(const LatticeCell& c, const Vec3<T>& p) const {
        return composite(c, p, [&] { return cls(fk.field(p), p); });
    }

    // Composites slots [slot, ...) of a sampled run while each is complete (colour and opacity
    // whole, lit when shading is on: not `exact`) and lies before run cell `cellLimit`: emit()'s
    // operations with the unit's accumulator in registers (through memory it was a store-to-load
    // wait per cell, on the chain of T). Stops after the first cell at which the ray's T reaches
    // the hit (1/2, while there is none) or the termination threshold, and leaves that cell's
    // tests (testRay) to the caller: crossed = true. Returns the next slot.
    int compositeSlots(const RunSamples& s, int slot, int cellLimit, bool& crossed) const {
        T cr = block.colour.x, cg = block.colour.y, cb = block.colour.z;
        T t = block.transmittance;
        // The ray's T is accT * t; accT does not change inside one unit.
        const T accT = acc.transmittance;
        const T eps = fk.terminationEps;
        const T thr = record.firstHitT == kInfinity ? std::max(T(0.5), eps) : eps;
        crossed = false;
        for (; slot < s.count && s.cell[slot] < cellLimit; ++slot) {
            if (((s.exact >> slot) & 1u) != 0) {
                break;
            }
            const T a = s.alpha[slot];
            if (!(a > T(0))) {
                continue;
            }
            const T w = t * a;
            cr += w * s.red[slot];
            cg += w * s.green[slot];
            cb += w * s.blue[slot];
            t *= (T(1) - a);
            const T rayT = accT * t;
            if (rayT <= thr) {
                crossed = true;
                ++slot;
                break;
            }
        }
        block.colour = Vec3<T>(cr, cg, cb);
        block.transmittance = t;
        return slot;
    }
};

}  // namespace focal::kernel
