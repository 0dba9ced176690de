// sampleChunk: the AVX-512 path (GCC target attribute, chosen at run time) and its scalar twin.
// Both evaluate exactly the operations of RayKernel::at and VoxelSampler in the same order with
// no FMA contraction (-ffp-contract=off for the renderer), so the lanes equal the scalar code.
#include "renderer/sampling/chunk_sampler.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "renderer/classify/compositing.h"
#include "renderer/classify/shading.h"
#include "renderer/core/trilinear.h"

#if defined(__x86_64__) && defined(__GNUC__)
// GCC 12's AVX-512 headers start some intrinsics from _mm512_undefined_*(), which -Wuninitialized
// reports at every call once inlined (a known false positive); nothing here is uninitialised.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#define FOCAL_HAVE_AVX512_PATH 1
#endif

namespace focal::kernel {
namespace {

inline float clampOrZero(float x, float hi) {
    return !(x >= 0.0f) ? 0.0f : (x > hi ? hi : x);
}

// The trilinear sampler's corners at p, shared by the value and the gradient (core/trilinear.h).
using Corners = TrilinearCorners<float>;

inline Corners cornersScalar(const ChunkRay& r, const float p[3]) {
    const std::ptrdiff_t stride[3] = {1, r.sy, r.sz};
    return trilinearCorners(vec3(p[0], p[1], p[2]), ivec3(r.nx, r.ny, r.nz), stride);
}

template <typename At>
inline float trilinearScalar(const Corners& k, At at) {
    return trilinearBlend(k, at);
}

// TfLut::lookup and the cell loop's opacity, lane i; Mixed cells are flagged, not evaluated.
// FeatureVolumes::gradientAt: corners as the value sampler's, corner = float(q) * scale.
glm::vec3 gradientScalar(const ChunkRay& r, const ChunkClassify& c, float x, float y, float z) {
    const float p[3] = {x, y, z};
    const Corners k = cornersScalar(r, p);
    glm::vec3 out;
    for (int ch = 0; ch < 3; ++ch) {
        out[ch] = trilinearScalar(k, [&](std::ptrdiff_t o) {
            return static_cast<float>(c.gradient[3 * (k.base + o) + ch]) * c.gradScale;
        });
    }
    return out;
}

// cellOverHRef: the cell's length / h_ref (c.cellOverHRef for an interior cell).
template <typename Samples>
void classifyScalar(const ChunkRay& ray, const ChunkClassify& c, int i, Samples& out,
                    float cellOverHRef) {
    const TfLut::Tables& lut = c.lut;
    const float v = out.value[i];
    const float t = (v - lut.lo) * lut.invStep;
    float rgba[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    if (lut.segments != nullptr) {
        if (!std::isnan(v)) {
            const int s = lut.segments->pieceOf(v);
            for (int ch = 0; ch < 4; ++ch) {
                rgba[ch] = lut.segments->channel(ch, s, v);
            }
        }
    } else if (lut.exactOnly) {
        out.exact |= decltype(out.exact){1} << static_cast<unsigned>(i);  // TfLut::exactOnly
        return;
    } else if (!(t > 0.0f)) {
        if (t <= 0.0f) {
            for (int ch = 0; ch < 4; ++ch) {
                rgba[ch] = lut.entries[ch];
            }
        }
    } else if (!(t < lut.cellsF)) {
        const auto last = static_cast<std::size_t>(lut.cellsF) * 4;
        for (int ch = 0; ch < 4; ++ch) {
            rgba[ch] = lut.entries[last + static_cast<std::size_t>(ch)];
        }
    } else {
        const auto cell = static_cast<std::size_t>(t);
        const std::int32_t state = lut.state[cell];
        if (state == static_cast<std::int32_t>(TfLut::CellState::Mixed)) {
            out.exact |= decltype(out.exact){1} << static_cast<unsigned>(i);
            return;
        }
        if (state == static_cast<std::int32_t>(TfLut::CellState::Positive)) {
            const float f = t - static_cast<float>(cell);
            const float* a = lut.entries + 4 * cell;
            for (int ch = 0; ch < 4; ++ch) {
                rgba[ch] = a[ch] + f * (a[ch + 4] - a[ch]);
            }
        }
    }
    out.red[i] = rgba[0];
    out.green[i] = rgba[1];
    out.blue[i] = rgba[2];
    out.opacity[i] = rgba[3];
    if (!(rgba[3] > 0.0f)) {
        out.alpha[i] = 0.0f;
        return;
    }
    float ap = rgba[3] * c.opacityFactor;
    if (c.gradient != nullptr) {
        const glm::vec3 g = gradientScalar(ray, c, out.px[i], out.py[i], out.pz[i]);
        out.gx[i] = g.x;
        out.gy[i] = g.y;
        out.gz[i] = g.z;
        const glm::vec3 view(c.viewX, c.viewY, c.viewZ);
        if (c.silhouette) {
            ap =
                ap * silhouetteTerm(g, view, c.kn, c.ks, static_cast<float>(c.exponent), c.gradEps);
        }
        if (c.shade) {
            const glm::vec3 lit = shadeHeadlight(glm::vec3(rgba[0], rgba[1], rgba[2]),
                                                 headlightCosine(g, view, c.gradEps), c.light);
            out.red[i] = lit.x;
            out.green[i] = lit.y;
            out.blue[i] = lit.z;
        }
    }
    ap = !(ap >= 0.0f) ? 0.0f : (ap > 1.0f ? 1.0f : ap);
    out.alpha[i] = fastCorrectOpacity(ap, cellOverHRef);
}

// f(p) of VoxelSampler on the int16 field.
float valueScalar(const ChunkRay& r, const float p[3]) {
    const Corners k = cornersScalar(r, p);
    const std::int16_t* b = r.data + k.base;
    return trilinearScalar(k, [b](std::ptrdiff_t o) { return static_cast<float>(b[o]); });
}

// The position float(o + mid d) (double, one rounding), as RayKernel::at and positionLanes.
inline void positionAt(const ChunkRay& r, double mid, float p[3]) {
    p[0] = static_cast<float>(r.ox + mid * r.dx);
    p[1] = static_cast<float>(r.oy + mid * r.dy);
    p[2] = static_cast<float>(r.oz + mid * r.dz);
}

// The hard mask at p's nearest voxel, as nearestMaskLanes.
inline bool maskAtNearest(const ChunkRay& r, const float p[3]) {
    const float hi[3] = {r.hx, r.hy, r.hz};
    const std::ptrdiff_t stride[3] = {1, r.sy, r.sz};
    std::ptrdiff_t m = 0;
    for (int a = 0; a < 3; ++a) {
        const float c = clampOrZero(p[a], hi[a]);
        m += static_cast<std::ptrdiff_t>(static_cast<int>(c + 0.5f)) * stride[a];
    }
    return r.mask[m] != 0;
}

// Lane i of the scalar twin: position, hard mask, value, candidate bit, classification.
void sampleLane(const ChunkRay& r, std::int64_t k0, int i, float valueLo, float valueHi,
                const ChunkClassify* classify, ChunkSamples& out) {
    float p[3];
    positionAt(r, (static_cast<double>(k0 + i) + 0.5 + r.jitter) * r.stepMm, p);
    out.px[i] = p[0];
    out.py[i] = p[1];
    out.pz[i] = p[2];
    if (r.mask != nullptr && !maskAtNearest(r, p)) {
        return;  // not a candidate; its value is not needed
    }
    const float v = valueScalar(r, p);
    out.value[i] = v;
    if (v >= valueLo && v <= valueHi) {
        out.candidates |= 1u << static_cast<unsigned>(i);
        if (classify != nullptr) {
            classifyScalar(r, *classify, i, out, classify->cellOverHRef);
        }
    }
}

void sampleScalar(const ChunkRay& r, std::int64_t k0, int count, float valueLo, float valueHi,
                  const ChunkClassify* classify, ChunkSamples& out) {
    out.exact = 0;
    out.candidates = 0;
    for (int i = 0; i < count; ++i) {
        sampleLane(r, k0, i, valueLo, valueHi, classify, out);
    }
}

// A run's end cell by the scalar code: appended to out as a slot with cell `cell` when it is a
// candidate.
void sampleEndScalar(const ChunkRay& r, const RunEndCell& e, int cell, float valueLo, float valueHi,
                     const ChunkClassify* classify, RunSamples& out) {
    float p[3];
    positionAt(r, e.midMm, p);
    if (r.mask != nullptr && !maskAtNearest(r, p)) {
        return;
    }
    const float v = valueScalar(r, p);
    if (!(v >= valueLo && v <= valueHi)) {
        return;
    }
    const int slot = out.count++;
    out.cell[slot] = static_cast<std::int8_t>(cell);
    out.px[slot] = p[0];
    out.py[slot] = p[1];
    out.pz[slot] = p[2];
    out.value[slot] = v;
    if (classify != nullptr) {
        classifyScalar(r, *classify, slot, out, e.cellOverHRef);
    }
}

// sampleRun's scalar twin: sampleScalar chunk by chunk, candidates copied to slots in order.
void sampleRunScalar(const ChunkRay& r, std::int64_t k0, int count, float valueLo, float valueHi,
                     const ChunkClassify* classify, RunSamples& out, const RunEnds* ends) {
    out.count = 0;
    out.exact = 0;
    if (ends != nullptr && ends->before) {
        sampleEndScalar(r, ends->first, -1, valueLo, valueHi, classify, out);
    }
    ChunkSamples c;
    for (int c0 = 0; c0 < count; c0 += kChunkCells) {
        sampleScalar(r, k0 + c0, std::min(kChunkCells, count - c0), valueLo, valueHi, classify, c);
        for (std::uint32_t m = c.candidates; m != 0; m &= m - 1) {
            const int i = std::countr_zero(m);
            const int slot = out.count++;
            out.cell[slot] = static_cast<std::int8_t>(c0 + i);
            out.px[slot] = c.px[i];
            out.py[slot] = c.py[i];
            out.pz[slot] = c.pz[i];
            out.value[slot] = c.value[i];
            if (classify == nullptr) {
                continue;
            }
            if (((c.exact >> i) & 1u) != 0) {
                out.exact |= std::uint64_t{1} << static_cast<unsigned>(slot);
                continue;
            }
            out.red[slot] = c.red[i];
            out.green[slot] = c.green[i];
            out.blue[slot] = c.blue[i];
            out.opacity[slot] = c.opacity[i];
            out.alpha[slot] = c.alpha[i];
            out.gx[slot] = c.gx[i];
            out.gy[slot] = c.gy[i];
            out.gz[slot] = c.gz[i];
        }
    }
    if (ends != nullptr && ends->after) {
        sampleEndScalar(r, ends->last, count, valueLo, valueHi, classify, out);
    }
}

// Below this many live lanes the gathers (slow on CPUs with the gather-data-sampling microcode
// fix) cost more than the scalar twin lane by lane, which gives the same bits.
constexpr int kMinGatherLanes = 4;
// Packed vectors (what is left of a run): gathering even one lane beat the scalar twin there
// (dmip on the liver CT 7-12 % faster, boundary unchanged).
constexpr int kMinPackedGatherLanes = 1;

#ifdef FOCAL_HAVE_AVX512_PATH

struct AxisLanes {
    __m512 f;        // fraction
    __m512i index;   // floor, as int32
    __mmask16 next;  // i + 1 < n
};

__attribute__((target("avx512f"))) inline AxisLanes axisLanes(__m512 x, float hi, int n) {
    const __m512 zero = _mm512_setzero_ps();
    const __m512 vhi = _mm512_set1_ps(hi);
    const __mmask16 ge0 = _mm512_cmp_ps_mask(x, zero, _CMP_GE_OQ);  // NaN: false -> 0
    const __mmask16 gtHi = _mm512_cmp_ps_mask(x, vhi, _CMP_GT_OQ);
    __m512 c = _mm512_mask_blend_ps(gtHi, x, vhi);
    c = _mm512_mask_blend_ps(ge0, zero, c);
    const __m512 fl = _mm512_roundscale_ps(c, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    AxisLanes a;
    a.index = _mm512_cvttps_epi32(fl);
    a.f = _mm512_sub_ps(c, fl);
    a.next = _mm512_cmp_epi32_mask(_mm512_add_epi32(a.index, _mm512_set1_epi32(1)),
                                   _mm512_set1_epi32(n), _MM_CMPINT_LT);
    return a;
}

__attribute__((target("avx512f"))) inline __m512 lerpLanes(__m512 a, __m512 b, __m512 t) {
    return _mm512_add_ps(a, _mm512_mul_ps(t, _mm512_sub_ps(b, a)));
}

// The voxel pair (x, x + dx) at linear index idx: one 32-bit gather reads voxels idx and idx + 1;
// where there is no x neighbour (dx = 0) it reads idx - 1 and idx and uses the high half twice, so
// no lane reads past the row (nx >= 2).
__attribute__((target("avx512f"))) inline void pairLanes(const std::int16_t* data, __m512i idx,
                                                         __mmask16 nextX, __mmask16 live,
                                                         __m512& lo, __m512& hi) {
    const __m512i shifted =
        _mm512_mask_sub_epi32(idx, static_cast<__mmask16>(~nextX), idx, _mm512_set1_epi32(1));
    const __m512i w = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), live, shifted, data, 2);
    const __m512i low = _mm512_srai_epi32(_mm512_slli_epi32(w, 16), 16);
    const __m512i high = _mm512_srai_epi32(w, 16);
    lo = _mm512_cvtepi32_ps(_mm512_mask_blend_epi32(nextX, high, low));
    hi = _mm512_cvtepi32_ps(high);
}

// ((k + i) + 1/2 + j) * h, in RayLattice's order of operations.
__attribute__((target("avx512f"))) inline __m512d midLanes(__m512d k, __m512d iota, __m512d half,
                                                           __m512d jitter, __m512d h) {
    return _mm512_mul_pd(_mm512_add_pd(_mm512_add_pd(_mm512_add_pd(k, iota), half), jitter), h);
}

// Nearest index on one axis: clamp as axisLanes, then int(c + 0.5).
__attribute__((target("avx512f"))) inline __m512i nearestLanes(__m512 x, float hi) {
    const __m512 zero = _mm512_setzero_ps();
    const __m512 vhi = _mm512_set1_ps(hi);
    __m512 c = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(x, vhi, _CMP_GT_OQ), x, vhi);
    c = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(x, zero, _CMP_GE_OQ), zero, c);
    return _mm512_cvttps_epi32(_mm512_add_ps(c, _mm512_set1_ps(0.5f)));
}

// Lanes whose nearest mask voxel is set. A 32-bit gather at max(idx - 3, 0) holds byte idx
// without reading past the end of the mask.
__attribute__((target("avx512f"))) inline __mmask16 nearestMaskLanes(const ChunkRay& r, __m512 px,
                                                                     __m512 py, __m512 pz,
                                                                     __mmask16 live) {
    const __m512i idx = _mm512_add_epi32(
        nearestLanes(px, r.hx),
        _mm512_add_epi32(
            _mm512_mullo_epi32(nearestLanes(py, r.hy), _mm512_set1_epi32(static_cast<int>(r.sy))),
            _mm512_mullo_epi32(nearestLanes(pz, r.hz), _mm512_set1_epi32(static_cast<int>(r.sz)))));
    const __m512i at =
        _mm512_max_epi32(_mm512_sub_epi32(idx, _mm512_set1_epi32(3)), _mm512_setzero_si512());
    const __m512i w = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), live, at, r.mask, 1);
    const __m512i shift = _mm512_slli_epi32(_mm512_sub_epi32(idx, at), 3);
    const __m512i byte = _mm512_and_si512(_mm512_srlv_epi32(w, shift), _mm512_set1_epi32(0xff));
    return _mm512_mask_test_epi32_mask(live, byte, byte);
}

// log2Series and exp2Series of compositing.h, operation for operation.
__attribute__((target("avx512f"))) inline __m512 log2Lanes(__m512 x) {
    const __m512i bits = _mm512_castps_si512(x);
    __m512i e = _mm512_sub_epi32(_mm512_srli_epi32(bits, 23), _mm512_set1_epi32(127));
    __m512 m = _mm512_castsi512_ps(_mm512_or_si512(
        _mm512_and_si512(bits, _mm512_set1_epi32(0x007fffff)), _mm512_set1_epi32(0x3f800000)));
    const __mmask16 big = _mm512_cmp_ps_mask(m, _mm512_set1_ps(1.41421356f), _CMP_GT_OQ);
    m = _mm512_mask_mul_ps(m, big, m, _mm512_set1_ps(0.5f));
    e = _mm512_mask_add_epi32(e, big, e, _mm512_set1_epi32(1));
    const __m512 one = _mm512_set1_ps(1.0f);
    const __m512 s = _mm512_div_ps(_mm512_sub_ps(m, one), _mm512_add_ps(m, one));
    const __m512 s2 = _mm512_mul_ps(s, s);
    __m512 p = _mm512_set1_ps(1.0f / 9.0f);
    p = _mm512_add_ps(_mm512_mul_ps(p, s2), _mm512_set1_ps(1.0f / 7.0f));
    p = _mm512_add_ps(_mm512_mul_ps(p, s2), _mm512_set1_ps(1.0f / 5.0f));
    p = _mm512_add_ps(_mm512_mul_ps(p, s2), _mm512_set1_ps(1.0f / 3.0f));
    p = _mm512_add_ps(_mm512_mul_ps(p, s2), one);
    const __m512 ln = _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(2.0f), s), p);
    return _mm512_add_ps(_mm512_mul_ps(ln, _mm512_set1_ps(1.44269504f)), _mm512_cvtepi32_ps(e));
}

__attribute__((target("avx512f"))) inline __m512 exp2Lanes(__m512 z) {
    const __m512 lowest = _mm512_set1_ps(-126.0f);
    z = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(z, lowest, _CMP_LT_OQ), z, lowest);
    const __m512 n = _mm512_roundscale_ps(_mm512_add_ps(z, _mm512_set1_ps(0.5f)),
                                          _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    const __m512 f = _mm512_sub_ps(z, n);
    __m512 p = _mm512_set1_ps(kExp2Taylor[6]);
    for (int i = 5; i >= 0; --i) {
        p = _mm512_add_ps(_mm512_mul_ps(p, f), _mm512_set1_ps(kExp2Taylor[i]));
    }
    const __m512i scale =
        _mm512_slli_epi32(_mm512_add_epi32(_mm512_cvttps_epi32(n), _mm512_set1_epi32(127)), 23);
    return _mm512_mul_ps(p, _mm512_castsi512_ps(scale));
}

// fastCorrectOpacity lane by lane, with each lane's exponent r (the series' coefficients in the
// scalar code's order of operations).
__attribute__((target("avx512f"))) inline __m512 correctLanes(__m512 a, __m512 r) {
    const __m512 zero = _mm512_setzero_ps();
    const __mmask16 positive = static_cast<__mmask16>(_mm512_cmp_ps_mask(a, zero, _CMP_GT_OQ) &
                                                      _mm512_cmp_ps_mask(r, zero, _CMP_GT_OQ));
    if (positive == 0) {
        return zero;
    }
    const __m512 top = _mm512_set1_ps(0.99999994f);
    a = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(a, top, _CMP_LT_OQ), top, a);
    const __m512 one = _mm512_set1_ps(1.0f);
    __m512 v = _mm512_sub_ps(one, exp2Lanes(_mm512_mul_ps(r, log2Lanes(_mm512_sub_ps(one, a)))));
    v = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(v, zero, _CMP_LT_OQ), v, zero);
    v = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(v, one, _CMP_GT_OQ), v, one);
    const __mmask16 small =
        static_cast<__mmask16>(_mm512_cmp_ps_mask(a, _mm512_set1_ps(0.015625f), _CMP_LT_OQ) &
                               _mm512_cmp_ps_mask(r, _mm512_set1_ps(4.0f), _CMP_LE_OQ));
    if (small != 0) {
        const __m512 c1 = r;
        const __m512 c2 =
            _mm512_mul_ps(_mm512_mul_ps(c1, _mm512_sub_ps(one, r)), _mm512_set1_ps(0.5f));
        const __m512 c3 = _mm512_mul_ps(_mm512_mul_ps(c2, _mm512_sub_ps(_mm512_set1_ps(2.0f), r)),
                                        _mm512_set1_ps(1.0f / 3.0f));
        const __m512 c4 = _mm512_mul_ps(_mm512_mul_ps(c3, _mm512_sub_ps(_mm512_set1_ps(3.0f), r)),
                                        _mm512_set1_ps(0.25f));
        __m512 q = _mm512_add_ps(c3, _mm512_mul_ps(a, c4));
        q = _mm512_add_ps(c2, _mm512_mul_ps(a, q));
        q = _mm512_add_ps(c1, _mm512_mul_ps(a, q));
        q = _mm512_mul_ps(a, q);
        v = _mm512_mask_blend_ps(small, v, q);
    }
    return _mm512_maskz_mov_ps(positive, v);
}

__attribute__((target("avx512f"))) inline __m512i lowHalf(__m512i w) {
    return _mm512_srai_epi32(_mm512_slli_epi32(w, 16), 16);
}

// Both triplets of a corner pair (x, x + dx) at triplet idx, as int32 lanes g0[ch], g1[ch]: one
// 64-bit gather per 8 lanes reads g0x g0y g0z g1x (bytes 6 idx ... 6 idx + 7) and a 32-bit
// gather reads g1y g1z, a third of the gathers of one per component and corner. Where there is
// no x neighbour it reads the pair at idx - 1 and uses the second triplet twice, so no lane
// reads past the volume (nx >= 2), as pairLanes.
__attribute__((target("avx512f"))) inline void gradPairLanes(const ChunkClassify& c, __m512i idx,
                                                             __mmask16 nextX, __mmask16 lanes,
                                                             __m512 g0[3], __m512 g1[3]) {
    const __m512i shifted =
        _mm512_mask_sub_epi32(idx, static_cast<__mmask16>(~nextX), idx, _mm512_set1_epi32(1));
    const __m512i byteOffset = _mm512_mullo_epi32(shifted, _mm512_set1_epi32(6));
    const auto lanesLo = static_cast<__mmask8>(lanes & 0xFFu);
    const auto lanesHi = static_cast<__mmask8>(lanes >> 8u);
    const __m512i wLo = _mm512_mask_i32gather_epi64(
        _mm512_setzero_si512(), lanesLo, _mm512_castsi512_si256(byteOffset), c.gradient, 1);
    const __m512i wHi = _mm512_mask_i32gather_epi64(
        _mm512_setzero_si512(), lanesHi, _mm512_extracti64x4_epi64(byteOffset, 1), c.gradient, 1);
    const __m512i even =
        _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
    const __m512i odd = _mm512_add_epi32(even, _mm512_set1_epi32(1));
    const __m512i xy0 = _mm512_permutex2var_epi32(wLo, even, wHi);  // g0x | g0y << 16
    const __m512i z0x1 = _mm512_permutex2var_epi32(wLo, odd, wHi);  // g0z | g1x << 16
    const __m512i y1z1 = _mm512_mask_i32gather_epi32(
        _mm512_setzero_si512(), lanes, _mm512_add_epi32(byteOffset, _mm512_set1_epi32(8)),
        c.gradient, 1);
    const __m512i q1[3] = {_mm512_srai_epi32(z0x1, 16), lowHalf(y1z1), _mm512_srai_epi32(y1z1, 16)};
    const __m512i q0[3] = {lowHalf(xy0), _mm512_srai_epi32(xy0, 16), lowHalf(z0x1)};
    const __m512 scale = _mm512_set1_ps(c.gradScale);
    for (int ch = 0; ch < 3; ++ch) {
        g1[ch] = _mm512_mul_ps(_mm512_cvtepi32_ps(q1[ch]), scale);
        g0[ch] =
            _mm512_mask_blend_ps(nextX, g1[ch], _mm512_mul_ps(_mm512_cvtepi32_ps(q0[ch]), scale));
    }
}

// gradientScalar lane by lane.
__attribute__((target("avx512f"))) inline void gradientLanes(
    const ChunkClassify& c, const AxisLanes& ax, const AxisLanes& ay, const AxisLanes& az,
    __m512i base, __m512i dy, __m512i dz, __mmask16 lanes, __m512 g[3]) {
    const __m512i corner[4] = {base, _mm512_add_epi32(base, dy), _mm512_add_epi32(base, dz),
                               _mm512_add_epi32(base, _mm512_add_epi32(dy, dz))};
    __m512 e[3][4];
    for (int k = 0; k < 4; ++k) {
        __m512 a[3], b[3];
        gradPairLanes(c, corner[k], ax.next, lanes, a, b);
        for (int ch = 0; ch < 3; ++ch) {
            e[ch][k] = lerpLanes(a[ch], b[ch], ax.f);
        }
    }
    for (int ch = 0; ch < 3; ++ch) {
        g[ch] = lerpLanes(lerpLanes(e[ch][0], e[ch][1], ay.f), lerpLanes(e[ch][2], e[ch][3], ay.f),
                          az.f);
    }
}

// x^e by repeated squaring, as powUnit for an integer exponent.
__attribute__((target("avx512f"))) inline __m512 powLanes(__m512 x, unsigned e) {
    __m512 result = _mm512_set1_ps(1.0f);
    __m512 b = x;
    for (; e != 0u; e >>= 1u) {
        if ((e & 1u) != 0u) {
            result = _mm512_mul_ps(result, b);
        }
        b = _mm512_mul_ps(b, b);
    }
    return result;
}

// |g^ . V| clamped to [0, 1] as silhouetteTerm and headlightCosine compute it; `ok`: the lanes
// with a usable |g| (the others are flat).
__attribute__((target("avx512f"))) inline __m512 viewCosineLanes(const ChunkClassify& c,
                                                                 const __m512 g[3], __mmask16& ok) {
    const __m512 zero = _mm512_setzero_ps();
    const __m512 one = _mm512_set1_ps(1.0f);
    const __m512 dot =
        _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(g[0], g[0]), _mm512_mul_ps(g[1], g[1])),
                      _mm512_mul_ps(g[2], g[2]));
    const __m512 len = _mm512_sqrt_ps(dot);
    ok = static_cast<__mmask16>(
        _mm512_cmp_ps_mask(len, _mm512_set1_ps(c.gradEps), _CMP_GE_OQ) &
        _mm512_cmp_ps_mask(len, zero, _CMP_GT_OQ) &
        _mm512_cmp_ps_mask(len, _mm512_set1_ps(std::numeric_limits<float>::max()), _CMP_LE_OQ));
    const __m512 gv = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(g[0], _mm512_set1_ps(c.viewX)),
                                                  _mm512_mul_ps(g[1], _mm512_set1_ps(c.viewY))),
                                    _mm512_mul_ps(g[2], _mm512_set1_ps(c.viewZ)));
    __m512 cs = _mm512_abs_ps(_mm512_div_ps(gv, len));
    cs = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(cs, one, _CMP_GT_OQ), cs, one);
    return _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(cs, zero, _CMP_GE_OQ), cs);
}

// shadeHeadlight(rgb, headlightCosine(g, view, gradEps), light) lane by lane.
__attribute__((target("avx512f"))) inline void shadeLanes(const ChunkClassify& c, const __m512 g[3],
                                                          __m512 rgb[3]) {
    const __m512 zero = _mm512_setzero_ps();
    const __m512 one = _mm512_set1_ps(1.0f);
    __mmask16 ok = 0;
    const __m512 cosine = viewCosineLanes(c, g, ok);
    const __m512 cs = _mm512_mask_blend_ps(ok, one, cosine);  // flat: 1, as headlightCosine
    const __m512 spec = _mm512_mul_ps(_mm512_set1_ps(c.light.specular),
                                      powLanes(cs, static_cast<unsigned>(c.light.shininess)));
    const __m512 lit = _mm512_add_ps(_mm512_set1_ps(c.light.ambient),
                                     _mm512_mul_ps(_mm512_set1_ps(c.light.diffuse), cs));
    for (int ch = 0; ch < 3; ++ch) {
        __m512 x = _mm512_add_ps(_mm512_mul_ps(rgb[ch], lit), spec);
        x = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(x, zero, _CMP_GE_OQ), x);  // NaN -> 0
        rgb[ch] = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(x, one, _CMP_GT_OQ), x, one);
    }
}

// silhouetteTerm lane by lane (powUnit by repeated squaring: the exponent is an integer).
__attribute__((target("avx512f"))) inline __m512 silhouetteLanes(const ChunkClassify& c,
                                                                 const __m512 g[3]) {
    __mmask16 ok = 0;
    const __m512 cs = viewCosineLanes(c, g, ok);
    const __m512 result =
        powLanes(_mm512_sub_ps(_mm512_set1_ps(1.0f), cs), static_cast<unsigned>(c.exponent));
    const __m512 s =
        _mm512_add_ps(_mm512_set1_ps(c.kn), _mm512_mul_ps(_mm512_set1_ps(c.ks), result));
    return _mm512_mask_blend_ps(ok, _mm512_set1_ps(c.kn), s);
}

// The cells' lookup (TfLut::lookup without pieces) on the lanes; returns the Mixed lanes.
__attribute__((target("avx512f"))) inline __mmask16 cellsLanes(const TfLut::Tables& lut, __m512 v,
                                                               __mmask16 lanes, __m512 rgba[4]) {
    const __m512 zero = _mm512_setzero_ps();
    if (lut.exactOnly) {  // TfLut::exactOnly: every lane to the scalar code's exact TF
        for (int ch = 0; ch < 4; ++ch) {
            rgba[ch] = zero;
        }
        return lanes;
    }
    const __m512 t =
        _mm512_mul_ps(_mm512_sub_ps(v, _mm512_set1_ps(lut.lo)), _mm512_set1_ps(lut.invStep));
    const __mmask16 low = static_cast<__mmask16>(lanes & ~_mm512_cmp_ps_mask(t, zero, _CMP_GT_OQ));
    const __mmask16 high = static_cast<__mmask16>(
        lanes & ~low & ~_mm512_cmp_ps_mask(t, _mm512_set1_ps(lut.cellsF), _CMP_LT_OQ));
    const __mmask16 inside = static_cast<__mmask16>(lanes & ~low & ~high);
    const __m512i cell = _mm512_maskz_cvttps_epi32(inside, t);
    const __m512i state =
        _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), inside, cell, lut.state, 4);
    const __mmask16 positive = _mm512_mask_cmpeq_epi32_mask(
        inside, state, _mm512_set1_epi32(static_cast<int>(TfLut::CellState::Positive)));
    const __mmask16 mixed = _mm512_mask_cmpeq_epi32_mask(
        inside, state, _mm512_set1_epi32(static_cast<int>(TfLut::CellState::Mixed)));
    const __m512 f = _mm512_sub_ps(t, _mm512_cvtepi32_ps(cell));
    // Entries cell and cell + 1 are 32 contiguous bytes (RGBA floats): four 64-bit gathers per
    // 8 lanes read (r, g), (b, a) of both, half the gathered elements of one gather per channel.
    const __m512i byteOffset = _mm512_slli_epi32(cell, 4);
    const auto posLo = static_cast<__mmask8>(positive & 0xFFu);
    const auto posHi = static_cast<__mmask8>(positive >> 8u);
    const __m256i offLo = _mm512_castsi512_si256(byteOffset);
    const __m256i offHi = _mm512_extracti64x4_epi64(byteOffset, 1);
    const __m512i even =
        _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
    const __m512i odd = _mm512_add_epi32(even, _mm512_set1_epi32(1));
    __m512 pair[2][4];  // [entry cell + e][channel]
    for (int e = 0; e < 2; ++e) {
        for (int half = 0; half < 2; ++half) {
            const __m256i add = _mm256_set1_epi32(16 * e + 8 * half);
            const __m512i wLo = _mm512_mask_i32gather_epi64(
                _mm512_setzero_si512(), posLo, _mm256_add_epi32(offLo, add), lut.entries, 1);
            const __m512i wHi = _mm512_mask_i32gather_epi64(
                _mm512_setzero_si512(), posHi, _mm256_add_epi32(offHi, add), lut.entries, 1);
            pair[e][2 * half] = _mm512_castsi512_ps(_mm512_permutex2var_epi32(wLo, even, wHi));
            pair[e][2 * half + 1] = _mm512_castsi512_ps(_mm512_permutex2var_epi32(wLo, odd, wHi));
        }
    }
    const auto lastEntry = static_cast<std::size_t>(lut.cellsF) * 4;
    for (int ch = 0; ch < 4; ++ch) {
        __m512 x = _mm512_maskz_mov_ps(positive, lerpLanes(pair[0][ch], pair[1][ch], f));
        x = _mm512_mask_mov_ps(x, low, _mm512_set1_ps(lut.entries[ch]));
        x = _mm512_mask_mov_ps(
            x, high, _mm512_set1_ps(lut.entries[lastEntry + static_cast<std::size_t>(ch)]));
        rgba[ch] = x;
    }
    return mixed;
}

// TfSegments::lookup on the lanes: the piece by compares, its tables by permutes (no gathers).
__attribute__((target("avx512f"))) inline void piecesLanes(const TfSegments& sg, __m512 v,
                                                           __mmask16 lanes, __m512 rgba[4]) {
    __m512i piece = _mm512_setzero_si512();
    const __m512i one = _mm512_set1_epi32(1);
    for (int j = 0; j < sg.breaks; ++j) {
        const __mmask16 ge = _mm512_cmp_ps_mask(v, _mm512_set1_ps(sg.x[j]), _CMP_GE_OQ);
        piece = _mm512_mask_add_epi32(piece, ge, piece, one);
    }
    const __m512 zero = _mm512_setzero_ps();
    const __m512 width = _mm512_permutexvar_ps(piece, _mm512_loadu_ps(sg.width));
    __m512 d = _mm512_sub_ps(v, _mm512_permutexvar_ps(piece, _mm512_loadu_ps(sg.left)));
    d = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(d, zero, _CMP_GT_OQ), d);
    d = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(d, width, _CMP_LT_OQ), width, d);
    // NaN values are transparent, as TfSegments::lookup.
    const __mmask16 valid = _mm512_mask_cmp_ps_mask(lanes, v, v, _CMP_ORD_Q);
    for (int ch = 0; ch < 4; ++ch) {
        const __m512 y = _mm512_add_ps(
            _mm512_permutexvar_ps(piece, _mm512_loadu_ps(sg.base[ch])),
            _mm512_mul_ps(d, _mm512_permutexvar_ps(piece, _mm512_loadu_ps(sg.slope[ch]))));
        rgba[ch] = _mm512_maskz_mov_ps(
            static_cast<__mmask16>(valid & _mm512_cmp_ps_mask(y, zero, _CMP_GT_OQ)), y);
    }
}

// Classifies lanes into out's arrays from index `at` on; returns the Mixed lanes.
template <typename Samples>
__attribute__((target("avx512f"))) __mmask16 classifyLanes(const ChunkClassify& c, __m512 v,
                                                           __mmask16 lanes, const AxisLanes& ax,
                                                           const AxisLanes& ay, const AxisLanes& az,
                                                           __m512i base, __m512i dy, __m512i dz,
                                                           Samples& out, int at,
                                                           __m512 cellOverHRef) {
    const TfLut::Tables& lut = c.lut;
    const __m512 zero = _mm512_setzero_ps();
    __m512 rgba[4];
    __mmask16 mixed = 0;
    if (lut.segments != nullptr) {
        piecesLanes(*lut.segments, v, lanes, rgba);
    } else {
        mixed = cellsLanes(lut, v, lanes, rgba);
    }
    _mm512_storeu_ps(out.red + at, rgba[0]);
    _mm512_storeu_ps(out.green + at, rgba[1]);
    _mm512_storeu_ps(out.blue + at, rgba[2]);
    _mm512_storeu_ps(out.opacity + at, rgba[3]);
    const __mmask16 visible = _mm512_cmp_ps_mask(rgba[3], zero, _CMP_GT_OQ);
    __m512 ap = _mm512_mul_ps(rgba[3], _mm512_set1_ps(c.opacityFactor));
    if (c.gradient != nullptr) {
        __m512 g[3];
        gradientLanes(c, ax, ay, az, base, dy, dz, static_cast<__mmask16>(visible & lanes), g);
        _mm512_storeu_ps(out.gx + at, g[0]);
        _mm512_storeu_ps(out.gy + at, g[1]);
        _mm512_storeu_ps(out.gz + at, g[2]);
        if (c.silhouette) {
            ap = _mm512_mul_ps(ap, silhouetteLanes(c, g));
        }
        if (c.shade) {
            // Only the visible lanes, as the scalar twin (which returns before it shades).
            __m512 lit[3] = {rgba[0], rgba[1], rgba[2]};
            shadeLanes(c, g, lit);
            _mm512_storeu_ps(out.red + at, _mm512_mask_blend_ps(visible, rgba[0], lit[0]));
            _mm512_storeu_ps(out.green + at, _mm512_mask_blend_ps(visible, rgba[1], lit[1]));
            _mm512_storeu_ps(out.blue + at, _mm512_mask_blend_ps(visible, rgba[2], lit[2]));
        }
    }
    const __m512 one = _mm512_set1_ps(1.0f);
    ap = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(ap, zero, _CMP_GE_OQ), ap);
    ap = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(ap, one, _CMP_GT_OQ), ap, one);
    _mm512_storeu_ps(out.alpha + at, _mm512_maskz_mov_ps(visible, correctLanes(ap, cellOverHRef)));
    return mixed;
}

// float(o + t d) on one axis in double, as RayKernel::at: 8 lanes per half, then packed.
__attribute__((target("avx512f"))) inline __m512 positionAxis(__m512d tLo, __m512d tHi, double o,
                                                              double d) {
    const __m512d vo = _mm512_set1_pd(o);
    const __m512d vd = _mm512_set1_pd(d);
    const __m256 lo = _mm512_cvtpd_ps(_mm512_add_pd(vo, _mm512_mul_pd(tLo, vd)));
    const __m256 hi = _mm512_cvtpd_ps(_mm512_add_pd(vo, _mm512_mul_pd(tHi, vd)));
    return _mm512_castpd_ps(
        _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(lo)), _mm256_castps_pd(hi), 1));
}

// p_i = float(o + ((k0 + i) + 1/2 + j) h d) (double) for the 16 lanes, as RayKernel::at.
__attribute__((target("avx512f"))) inline void positionLanes(const ChunkRay& r, std::int64_t k0,
                                                             __m512& px, __m512& py, __m512& pz) {
    const __m512d kd = _mm512_set1_pd(static_cast<double>(k0));
    const __m512d half = _mm512_set1_pd(0.5);
    const __m512d jit = _mm512_set1_pd(r.jitter);
    const __m512d h = _mm512_set1_pd(r.stepMm);
    const __m512d iotaLo = _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0);
    const __m512d iotaHi = _mm512_set_pd(15, 14, 13, 12, 11, 10, 9, 8);
    const __m512d tLo = midLanes(kd, iotaLo, half, jit, h);
    const __m512d tHi = midLanes(kd, iotaHi, half, jit, h);
    px = positionAxis(tLo, tHi, r.ox, r.dx);
    py = positionAxis(tLo, tHi, r.oy, r.dy);
    pz = positionAxis(tLo, tHi, r.oz, r.dz);
}

// The trilinear sampler's corner geometry at p, shared by the value and the gradient.
struct CornerLanes {
    AxisLanes ax, ay, az;
    __m512i base, dy, dz;
};

__attribute__((target("avx512f"))) inline CornerLanes cornerLanes(const ChunkRay& r, __m512 px,
                                                                  __m512 py, __m512 pz) {
    CornerLanes c;
    c.ax = axisLanes(px, r.hx, r.nx);
    c.ay = axisLanes(py, r.hy, r.ny);
    c.az = axisLanes(pz, r.hz, r.nz);
    const auto sy = static_cast<int>(r.sy);
    const auto sz = static_cast<int>(r.sz);
    c.base = _mm512_add_epi32(
        c.ax.index, _mm512_add_epi32(_mm512_mullo_epi32(c.ay.index, _mm512_set1_epi32(sy)),
                                     _mm512_mullo_epi32(c.az.index, _mm512_set1_epi32(sz))));
    c.dy = _mm512_maskz_mov_epi32(c.ay.next, _mm512_set1_epi32(sy));
    c.dz = _mm512_maskz_mov_epi32(c.az.next, _mm512_set1_epi32(sz));
    return c;
}

// f(p) on the lanes, as VoxelSampler: x pairs by one gather each, then x, y, z lerps.
__attribute__((target("avx512f"))) inline __m512 valueLanes(const ChunkRay& r, const CornerLanes& c,
                                                            __mmask16 lanes) {
    __m512 v000, v100, v010, v110, v001, v101, v011, v111;
    pairLanes(r.data, c.base, c.ax.next, lanes, v000, v100);
    pairLanes(r.data, _mm512_add_epi32(c.base, c.dy), c.ax.next, lanes, v010, v110);
    pairLanes(r.data, _mm512_add_epi32(c.base, c.dz), c.ax.next, lanes, v001, v101);
    pairLanes(r.data, _mm512_add_epi32(c.base, _mm512_add_epi32(c.dy, c.dz)), c.ax.next, lanes,
              v011, v111);
    const __m512 c00 = lerpLanes(v000, v100, c.ax.f);
    const __m512 c10 = lerpLanes(v010, v110, c.ax.f);
    const __m512 c01 = lerpLanes(v001, v101, c.ax.f);
    const __m512 c11 = lerpLanes(v011, v111, c.ax.f);
    const __m512 c0 = lerpLanes(c00, c10, c.ay.f);
    const __m512 c1 = lerpLanes(c01, c11, c.ay.f);
    return lerpLanes(c0, c1, c.az.f);
}

__attribute__((target("avx512f"))) inline __mmask16 liveLanes(int count) {
    return count >= kChunkCells ? static_cast<__mmask16>(0xFFFF)
                                : static_cast<__mmask16>((1u << static_cast<unsigned>(count)) - 1u);
}

__attribute__((target("avx512f"))) void sampleAvx512(const ChunkRay& r, std::int64_t k0, int count,
                                                     float valueLo, float valueHi,
                                                     const ChunkClassify* classify,
                                                     ChunkSamples& out) {
    const __mmask16 live = liveLanes(count);
    __m512 px, py, pz;
    positionLanes(r, k0, px, py, pz);
    __mmask16 lanes = live;
    if (r.mask != nullptr) {
        lanes = static_cast<__mmask16>(lanes & nearestMaskLanes(r, px, py, pz, live));
    }
    _mm512_mask_storeu_ps(out.px, live, px);
    _mm512_mask_storeu_ps(out.py, live, py);
    _mm512_mask_storeu_ps(out.pz, live, pz);
    out.candidates = 0;
    out.exact = 0;
    if (std::popcount(static_cast<unsigned>(lanes)) < kMinGatherLanes) {
        for (unsigned m = lanes; m != 0; m &= m - 1) {
            sampleLane(r, k0, std::countr_zero(m), valueLo, valueHi, classify, out);
        }
        return;
    }
    const CornerLanes cl = cornerLanes(r, px, py, pz);
    const __m512 v = valueLanes(r, cl, lanes);
    _mm512_mask_storeu_ps(out.value, live, v);
    const __mmask16 lo = _mm512_mask_cmp_ps_mask(lanes, v, _mm512_set1_ps(valueLo), _CMP_GE_OQ);
    out.candidates = _mm512_mask_cmp_ps_mask(lo, v, _mm512_set1_ps(valueHi), _CMP_LE_OQ);
    if (classify != nullptr && out.candidates != 0) {
        if (std::popcount(out.candidates) < kMinGatherLanes) {
            for (std::uint32_t m = out.candidates; m != 0; m &= m - 1) {
                classifyScalar(r, *classify, std::countr_zero(m), out, classify->cellOverHRef);
            }
        } else {
            out.exact = classifyLanes(*classify, v, static_cast<__mmask16>(out.candidates), cl.ax,
                                      cl.ay, cl.az, cl.base, cl.dy, cl.dz, out, 0,
                                      _mm512_set1_ps(classify->cellOverHRef));
        }
    }
}

__attribute__((target("avx512f"))) void samplePointsAvx512(const ChunkRay& r, const float* px,
                                                           const float* py, const float* pz,
                                                           int count, float* value) {
    const __mmask16 live = liveLanes(count);
    const CornerLanes cl =
        cornerLanes(r, _mm512_maskz_loadu_ps(live, px), _mm512_maskz_loadu_ps(live, py),
                    _mm512_maskz_loadu_ps(live, pz));
    _mm512_mask_storeu_ps(value, live, valueLanes(r, cl, live));
}

__attribute__((target("avx512f"))) void sampleAlongAvx512(const ChunkRay& r, const double* t,
                                                          int count, float* value) {
    const __mmask16 live = liveLanes(count);
    const __m512d tLo = _mm512_maskz_loadu_pd(static_cast<__mmask8>(live), t);
    const __m512d tHi = _mm512_maskz_loadu_pd(static_cast<__mmask8>(live >> 8), t + 8);
    const CornerLanes cl =
        cornerLanes(r, positionAxis(tLo, tHi, r.ox, r.dx), positionAxis(tLo, tHi, r.oy, r.dy),
                    positionAxis(tLo, tHi, r.oz, r.dz));
    _mm512_mask_storeu_ps(value, live, valueLanes(r, cl, live));
}

// Packs the `lanes` of v to dst[0 ...] by a compress into a register and a plain 16-lane store
// (dst has room for 16 after the packed count): a compress straight to memory is microcoded on
// AMD Zen 4 and cost more than the gathers here (measured, docs/RENDERING.md).
__attribute__((target("avx512f"))) inline void appendLanes(float* dst, __mmask16 lanes, __m512 v) {
    _mm512_storeu_ps(dst, _mm512_maskz_compress_ps(lanes, v));
}
__attribute__((target("avx512f"))) inline void appendLanes(std::int32_t* dst, __mmask16 lanes,
                                                           __m512i v) {
    _mm512_storeu_si512(dst, _mm512_maskz_compress_epi32(lanes, v));
}

// sampleRun: three packing stages so that each gather works on up to 16 useful lanes.
//   A: positions of every cell (and of the end cells), the hard mask; the cells that pass are
//      packed.
//   B: values of the packed cells; the candidates (hull test) are packed again, into `out`.
//   C: classification of the packed candidates.
// Lane arithmetic is the chunk path's (the same helpers), so the bits are the scalar twin's.
__attribute__((target("avx512f"))) void sampleRunAvx512(const ChunkRay& r, std::int64_t k0,
                                                        int count, float valueLo, float valueHi,
                                                        const ChunkClassify* classify,
                                                        RunSamples& out, const RunEnds* ends) {
    const bool withEnds = ends != nullptr && (ends->before || ends->after);
    const __m512i iota = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    alignas(64) std::int32_t cellB[kRunCells + kChunkCells];
    int nB = 0;
    // B on 16 lanes: values, hull test, candidates appended to `out`.
    auto values = [&](__m512 px, __m512 py, __m512 pz, __m512i cell, __mmask16 lanes)
        __attribute__((target("avx512f"))) {
        const __m512 v = valueLanes(r, cornerLanes(r, px, py, pz), lanes);
        const __mmask16 lo = _mm512_mask_cmp_ps_mask(lanes, v, _mm512_set1_ps(valueLo), _CMP_GE_OQ);
        const __mmask16 cand = _mm512_mask_cmp_ps_mask(lo, v, _mm512_set1_ps(valueHi), _CMP_LE_OQ);
        appendLanes(out.px + nB, cand, px);
        appendLanes(out.py + nB, cand, py);
        appendLanes(out.pz + nB, cand, pz);
        appendLanes(out.value + nB, cand, v);
        appendLanes(cellB + nB, cand, cell);
        nB += std::popcount(static_cast<unsigned>(cand));
    };
    // B on fewer lanes than pay for gathers: the scalar twin.
    auto valuesScalar = [&](const float* px, const float* py, const float* pz,
                            const std::int32_t* cell, unsigned lanes) {
        for (unsigned m = lanes; m != 0; m &= m - 1) {
            const int i = std::countr_zero(m);
            const float p[3] = {px[i], py[i], pz[i]};
            const float v = valueScalar(r, p);
            if (v >= valueLo && v <= valueHi) {
                out.px[nB] = p[0];
                out.py[nB] = p[1];
                out.pz[nB] = p[2];
                out.value[nB] = v;
                cellB[nB++] = cell[i];
            }
        }
    };
    if (r.mask == nullptr && !withEnds) {
        // Every cell is live: no packing before the values.
        for (int g = 0; g < count; g += kChunkCells) {
            const __mmask16 live = liveLanes(count - g);
            __m512 px, py, pz;
            positionLanes(r, k0 + g, px, py, pz);
            const __m512i cell = _mm512_add_epi32(iota, _mm512_set1_epi32(g));
            if (std::popcount(static_cast<unsigned>(live)) < kMinGatherLanes) {
                alignas(64) float x[kChunkCells], y[kChunkCells], z[kChunkCells];
                alignas(64) std::int32_t c[kChunkCells];
                _mm512_store_ps(x, px);
                _mm512_store_ps(y, py);
                _mm512_store_ps(z, pz);
                _mm512_store_si512(c, cell);
                valuesScalar(x, y, z, c, live);
            } else {
                values(px, py, pz, cell, live);
            }
        }
    } else if (count <= kChunkCells && !withEnds) {
        // One chunk (a brick-by-brick walk's run): B on the lanes that pass, no packing pass.
        __m512 px, py, pz;
        positionLanes(r, k0, px, py, pz);
        const __mmask16 live = liveLanes(count);
        const auto lanes = static_cast<__mmask16>(live & nearestMaskLanes(r, px, py, pz, live));
        if (lanes != 0) {
            values(px, py, pz, iota, lanes);
        }
    } else {
        // A: positions and the hard mask; the cells that pass are packed, then B on them.
        alignas(64) float ax[kRunCells + kChunkCells];
        alignas(64) float ay[kRunCells + kChunkCells];
        alignas(64) float az[kRunCells + kChunkCells];
        alignas(64) std::int32_t cellA[kRunCells + kChunkCells];
        int nA = 0;
        // An end cell at its own midpoint, in cell order with the others.
        auto endCell = [&](const RunEndCell& e, int cell) {
            float p[3];
            positionAt(r, e.midMm, p);
            if (r.mask == nullptr || maskAtNearest(r, p)) {
                ax[nA] = p[0];
                ay[nA] = p[1];
                az[nA] = p[2];
                cellA[nA++] = cell;
            }
        };
        if (withEnds && ends->before) {
            endCell(ends->first, -1);
        }
        for (int g = 0; g < count; g += kChunkCells) {
            const __mmask16 live = liveLanes(count - g);
            __m512 px, py, pz;
            positionLanes(r, k0 + g, px, py, pz);
            const auto lanes =
                r.mask == nullptr
                    ? live
                    : static_cast<__mmask16>(live & nearestMaskLanes(r, px, py, pz, live));
            appendLanes(ax + nA, lanes, px);
            appendLanes(ay + nA, lanes, py);
            appendLanes(az + nA, lanes, pz);
            appendLanes(cellA + nA, lanes, _mm512_add_epi32(iota, _mm512_set1_epi32(g)));
            nA += std::popcount(static_cast<unsigned>(lanes));
        }
        if (withEnds && ends->after) {
            endCell(ends->last, count);
        }
        for (int s = 0; s < nA; s += kChunkCells) {
            const int m = std::min(kChunkCells, nA - s);
            if (m < kMinPackedGatherLanes) {
                valuesScalar(ax + s, ay + s, az + s, cellA + s,
                             (1u << static_cast<unsigned>(m)) - 1u);
            } else {
                values(_mm512_loadu_ps(ax + s), _mm512_loadu_ps(ay + s), _mm512_loadu_ps(az + s),
                       _mm512_loadu_si512(cellA + s), liveLanes(m));
            }
        }
    }
    out.count = nB;
    out.exact = 0;
    for (int i = 0; i < nB; ++i) {
        out.cell[i] = static_cast<std::int8_t>(cellB[i]);
    }
    if (classify == nullptr) {
        return;
    }
    // Each slot's length / h_ref: the run's, or an end cell's.
    auto ratioOf = [&](int cell) {
        return cell < 0 ? ends->first.cellOverHRef
                        : (cell >= count ? ends->last.cellOverHRef : classify->cellOverHRef);
    };
    const __m512 runRatio = _mm512_set1_ps(classify->cellOverHRef);
    for (int s = 0; s < nB; s += kChunkCells) {
        const int m = std::min(kChunkCells, nB - s);
        if (m < kMinPackedGatherLanes) {
            for (int i = s; i < s + m; ++i) {
                classifyScalar(r, *classify, i, out, ratioOf(cellB[i]));
            }
            continue;
        }
        __m512 ratio = runRatio;
        if (withEnds) {
            const __m512i cell = _mm512_loadu_si512(cellB + s);
            if (ends->before) {
                ratio = _mm512_mask_blend_ps(_mm512_cmpeq_epi32_mask(cell, _mm512_set1_epi32(-1)),
                                             ratio, _mm512_set1_ps(ends->first.cellOverHRef));
            }
            if (ends->after) {
                ratio =
                    _mm512_mask_blend_ps(_mm512_cmpeq_epi32_mask(cell, _mm512_set1_epi32(count)),
                                         ratio, _mm512_set1_ps(ends->last.cellOverHRef));
            }
        }
        const __mmask16 lanes = liveLanes(m);
        const CornerLanes cl =
            cornerLanes(r, _mm512_loadu_ps(out.px + s), _mm512_loadu_ps(out.py + s),
                        _mm512_loadu_ps(out.pz + s));
        const __mmask16 mixed =
            classifyLanes(*classify, _mm512_loadu_ps(out.value + s), lanes, cl.ax, cl.ay, cl.az,
                          cl.base, cl.dy, cl.dz, out, s, ratio);
        out.exact |= static_cast<std::uint64_t>(mixed) << static_cast<unsigned>(s);
    }
}

bool detectAvx512() {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") != 0;
}

#else

bool detectAvx512() {
    return false;
}

#endif

const bool kSimdAvailable = detectAvx512();

}  // namespace

// The ray asks for the AVX-512 code and the CPU has it; int32 lane indices and exact double(k0) +
// lane: beyond these the scalar twin is used.
static bool chunkSimdFits(const ChunkRay& ray, std::int64_t k0, const ChunkClassify* classify) {
    if (!ray.simd || !kSimdAvailable) {
        return false;
    }
    constexpr std::int64_t kMaxExactK = std::int64_t{1} << 52;
    const double voxels = static_cast<double>(ray.sz) * static_cast<double>(ray.nz);
    const bool gradientFits =
        classify == nullptr || classify->gradient == nullptr || 6.0 * voxels < 2147483647.0;
    return ray.nx >= 2 && voxels < 2147483647.0 && gradientFits && k0 > -kMaxExactK &&
           k0 < kMaxExactK;
}

void sampleChunk(const ChunkRay& ray, std::int64_t k0, int count, float valueLo, float valueHi,
                 const ChunkClassify* classify, ChunkSamples& out) {
#ifdef FOCAL_HAVE_AVX512_PATH
    if (chunkSimdFits(ray, k0, classify)) {
        sampleAvx512(ray, k0, count, valueLo, valueHi, classify, out);
        return;
    }
#endif
    sampleScalar(ray, k0, count, valueLo, valueHi, classify, out);
}

void sampleRun(const ChunkRay& ray, std::int64_t k0, int count, float valueLo, float valueHi,
               const ChunkClassify* classify, RunSamples& out, const RunEnds* ends) {
#ifdef FOCAL_HAVE_AVX512_PATH
    if (chunkSimdFits(ray, k0, classify)) {
        sampleRunAvx512(ray, k0, count, valueLo, valueHi, classify, out, ends);
        return;
    }
#endif
    sampleRunScalar(ray, k0, count, valueLo, valueHi, classify, out, ends);
}

bool shadingInLanes(const LightingSettings& light) {
    const float n = light.shininess;
    return n >= 0.0f && n <= 64.0f && n == std::floor(n);
}

void samplePoints(const ChunkRay& ray, const float* px, const float* py, const float* pz, int count,
                  float* value) {
#ifdef FOCAL_HAVE_AVX512_PATH
    if (chunkSimdFits(ray, 0, nullptr)) {
        samplePointsAvx512(ray, px, py, pz, count, value);
        return;
    }
#endif
    for (int i = 0; i < count; ++i) {
        const float p[3] = {px[i], py[i], pz[i]};
        value[i] = valueScalar(ray, p);
    }
}

void sampleAlong(const ChunkRay& ray, const double* t, int count, float* value) {
#ifdef FOCAL_HAVE_AVX512_PATH
    if (chunkSimdFits(ray, 0, nullptr)) {
        sampleAlongAvx512(ray, t, count, value);
        return;
    }
#endif
    for (int i = 0; i < count; ++i) {
        const float p[3] = {static_cast<float>(ray.ox + t[i] * ray.dx),
                            static_cast<float>(ray.oy + t[i] * ray.dy),
                            static_cast<float>(ray.oz + t[i] * ray.dz)};
        value[i] = valueScalar(ray, p);
    }
}

bool chunkSimdAvailable() {
    return kSimdAvailable;
}

}  // namespace focal::kernel
