// Samples f along a run of interior lattice cells (and the clipped segment end cells next to it),
// 16 at a time: positions and trilinear values of int16 volumes (METHOD §0, §1), with AVX-512 when
// the CPU has it, else the same arithmetic in scalar code: both give the same bits (tested).
#pragma once

#include <cstddef>
#include <cstdint>

#include "renderer/classify/transfer_function.h"
#include "renderer/core/render_settings.h"

namespace focal::kernel {

constexpr int kChunkCells = 16;

// One ray's view of an int16 volume, as VoxelSampler<int16_t, float> and RayKernel<float> hold it.
struct ChunkRay {
    const std::int16_t* data = nullptr;
    int nx = 1, ny = 1, nz = 1;
    std::ptrdiff_t sy = 1, sz = 1;
    float hx = 0, hy = 0, hz = 0;  // n - 1 per axis
    // The double ray (RayKernel::oIdxD, dIdxD): positions are float(o + mid * d), computed in
    // double and rounded once, so they are the double path's positions rounded to float.
    double ox = 0, oy = 0, oz = 0;  // ray origin, index space
    double dx = 0, dy = 0, dz = 0;  // ray direction, index units per mm
    double stepMm = 1.0;            // lattice h
    double jitter = 0.0;            // lattice j
    // Optional hard boundary mask of the same grid: a cell whose nearest voxel (round half up,
    // clamped, as FeatureVolumes::maskNearest) is not a boundary voxel is never a candidate.
    const std::uint8_t* mask = nullptr;
    // Whether the AVX-512 code may run (when the CPU has it): a per-ray choice, so that renderers
    // of one process may differ (tests and the bench compare the two; the bits are the same).
    bool simd = true;
};

// A ChunkRay's grid part for an x-fastest int16 volume of nx x ny x nz voxels (the ray's origin,
// direction, lattice and mask left as they are by default).
inline ChunkRay chunkGrid(const std::int16_t* data, int nx, int ny, int nz) {
    ChunkRay r;
    r.data = data;
    r.nx = nx;
    r.ny = ny;
    r.nz = nz;
    r.sy = nx;
    r.sz = static_cast<std::ptrdiff_t>(nx) * ny;
    r.hx = static_cast<float>(nx - 1);
    r.hy = static_cast<float>(ny - 1);
    r.hz = static_cast<float>(nz - 1);
    return r;
}

// For i < count (1 ... kChunkCells): mid_i = (double(k0 + i) + 0.5 + j) * h,
// p_i = float(o + mid_i * d) (double arithmetic, one rounding) and, for cells that pass the mask
// (all when there is none), value_i = f(p_i), bit for bit as RayKernel::at and VoxelSampler.
// Optional classification of the candidates, as the `dvr` cell loop does it with no label volume
// and m = S = 1: (r, g, b, a) = TfLut::lookup(value), alpha = fastCorrectOpacity(clamp(a *
// opacityFactor, 0, 1), cellOverHRef), 0 where a <= 0. Lanes whose LUT cell is Mixed are left to
// the scalar code (bit `exact`).
struct ChunkClassify {
    TfLut::Tables lut;
    float opacityFactor = 1.0f;
    float cellOverHRef = 1.0f;
    // `boundary`'s silhouette (paper Eq. 2) with an integer exponent: alpha = fastCorrectOpacity(
    // clamp(a * opacityFactor * S, 0, 1), ...), S = silhouetteTerm(g, view, kn, ks, n, gradEps) of
    // g = FeatureVolumes::gradientAt(p) (int16 triplets times gradScale), stored in gx, gy, gz.
    const std::int16_t* gradient = nullptr;  // null: no gradient (and no silhouette)
    bool silhouette = false;                 // false: S = 1, g only for shading
    float gradScale = 0.0f;
    float viewX = 0.0f, viewY = 0.0f, viewZ = 1.0f;
    float kn = 1.0f, ks = 0.0f, gradEps = 0.0f;
    int exponent = 0;  // 0 ... 64
    // The Blinn-Phong headlight of the cell loop (shadeHeadlight(rgb, headlightCosine(g, view,
    // gradEps), light)) applied to red, green, blue; needs the gradient and an integer shininess
    // in [0, 64] (shadingInLanes).
    bool shade = false;
    LightingSettings light;
};
// Whether the lanes can shade with these settings (the exponent by repeated squaring).
bool shadingInLanes(const LightingSettings& light);

// candidates: bit i set when valueLo <= value_i <= valueHi (a NaN value is never a candidate) and
// the mask, if given, is set at p_i, so
// a caller whose classification is exactly zero outside that hull can pass over the other cells.
struct ChunkSamples {
    float px[kChunkCells];
    float py[kChunkCells];
    float pz[kChunkCells];
    float value[kChunkCells];
    std::uint32_t candidates = 0;
    // with a ChunkClassify, for the candidates that are not `exact`:
    float red[kChunkCells];
    float green[kChunkCells];
    float blue[kChunkCells];
    float opacity[kChunkCells];  // the LUT's alpha per h_ref, before any factor
    float alpha[kChunkCells];
    float gx[kChunkCells];  // with a silhouette: the gradient it used
    float gy[kChunkCells];
    float gz[kChunkCells];
    std::uint32_t exact = 0;
};
void sampleChunk(const ChunkRay& ray, std::int64_t k0, int count, float valueLo, float valueHi,
                 const ChunkClassify* classify, ChunkSamples& out);

// The candidates among up to kRunCells consecutive interior cells, packed in cell order: slot s
// holds cell k0 + cell[s] with what ChunkSamples holds for a candidate (and its classification
// when one was asked for; bit s of `exact`: a Mixed LUT cell, left to the scalar code).
constexpr int kRunCells = 64;
struct RunSamples {
    int count = 0;
    std::int8_t cell[kRunCells];  // -1 ... kRunCells - 1 (-1: RunEnds::before)
    // kChunkCells more: the AVX-512 path packs by whole-vector stores
    float px[kRunCells + kChunkCells];
    float py[kRunCells + kChunkCells];
    float pz[kRunCells + kChunkCells];
    float value[kRunCells + kChunkCells];
    float red[kRunCells];
    float green[kRunCells];
    float blue[kRunCells];
    float opacity[kRunCells];
    float alpha[kRunCells];
    float gx[kRunCells];
    float gy[kRunCells];
    float gz[kRunCells];
    std::uint64_t exact = 0;
};
// sampleChunk over count (1 ... kRunCells) cells, keeping the candidates only, with the same bits.
// The AVX-512 path packs the cells that pass the hard mask, then the candidates, 16 to a vector
// before the trilinear gathers and before the classification: with a sparse mask or a sparse TF
// a gather works on whole vectors instead of a few live lanes.
//
// ends: the segment's clipped end cells next to the run, which a cell loop samples at their own
// midpoints with their own length: cell k0 - 1 (before) and cell k0 + count (after), given by
// their midpoint and length / h_ref (alpha = fastCorrectOpacity(..., that ratio)). They are
// sampled with the run's cells, as slots with cell -1 and count, so they share its vectors (a
// clipped cell by the scalar cell loop was ~9 % of a 5-px focal move, measured). count plus the
// ends must not pass kRunCells.
struct RunEndCell {
    double midMm = 0.0;
    float cellOverHRef = 1.0f;
};
struct RunEnds {
    bool before = false;
    bool after = false;
    RunEndCell first;  // cell k0 - 1, when `before`
    RunEndCell last;   // cell k0 + count, when `after`
};
void sampleRun(const ChunkRay& ray, std::int64_t k0, int count, float valueLo, float valueHi,
               const ChunkClassify* classify, RunSamples& out, const RunEnds* ends = nullptr);

// value_i = f(p_i) at given index-space points for i < count (1 ... kChunkCells), bit for bit as
// VoxelSampler<int16_t, float>; the ray's origin, direction, lattice and mask are not read. For
// scalar probes that come in batches (iso's bisection, central differences).
void samplePoints(const ChunkRay& ray, const float* px, const float* py, const float* pz, int count,
                  float* value);

// value_i = f(p_i) with p_i = float(o + t_i d) (double, one rounding, as RayKernel::at) for
// i < count (1 ... kChunkCells), bit for bit as VoxelSampler; for probes off the lattice (iso's
// bisection).
void sampleAlong(const ChunkRay& ray, const double* t, int count, float* value);

// Whether this CPU has the AVX-512 code; the functions above run it where ChunkRay::simd asks.
bool chunkSimdAvailable();

}  // namespace focal::kernel
