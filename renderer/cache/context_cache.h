// ContextBlockCache: premultiplied RGBA per pixel and per aligned block of lattice cells, of the
// context and of a focal `dvr` region, kept between frames so that recastFocal() re-integrates only
// the blocks a focal move cuts or uncovers (METHOD §6 segments composite front to back; §7).
#pragma once

#include <atomic>
#include <climits>
#include <cmath>
#include <cstdint>
#include <vector>

#include "renderer/core/camera.h"
#include "renderer/core/render_settings.h"

namespace focal {

struct TransferFunction;

// Cells k of a ray's lattice with floor(k / kContextBlockCells) = j form block j. `boundary` and
// `dvr` context segments and `dvr` focal segments composite each block from (C, T) = (0, 1) and
// merge it into the ray (C += T C_j, T *= T_j), so a block wholly inside a context segment has one
// value whatever the focal shape, and one wholly inside the focal interval one value wherever the
// shape is: those values are what the cache keeps. 64 cells: one packed SIMD run.
inline constexpr int kContextBlockShift = 6;
inline constexpr std::int64_t kContextBlockCells = std::int64_t{1} << kContextBlockShift;
inline std::int64_t contextBlockOf(std::int64_t cell) {
    return cell >> kContextBlockShift;  // arithmetic shift: floor division for k < 0 too
}

// A block that a segment boundary (f_in or f_out) cuts composites in pieces of kCutPieceCells cells
// instead: each piece from (0, 1), merged into the ray in order. The pieces wholly inside one
// segment have values no shape move changes, so a move merges those and samples again only the
// pieces it cuts or moves into the other region (a cut block was 64 cells sampled per border,
// however small the move). Which blocks are cut depends on the segments alone, so the order of
// operations, and so the bits, are the same with the cache or without.
inline constexpr int kCutPieceShift = 3;
inline constexpr std::int64_t kCutPieceCells = std::int64_t{1} << kCutPieceShift;
inline constexpr int kCutPiecesPerBlock = 1 << (kContextBlockShift - kCutPieceShift);

// One block's composite; t < 0 marks "not known" (never computed, or cut by a focal interval).
// Which region it is the value of rides in the sign bit of r: a composite's red is +0 or positive
// (it starts at +0 and adds non-negative terms, and +0 + -0 = +0), so a set sign bit marks a focal
// block, with |r| its red, exactly; 16 bytes a block either way.
struct ContextBlockValue {
    float r = 0.0f;
    float g = 0.0f;
    float b = 0.0f;
    float t = -1.0f;
    bool known() const { return t >= 0.0f; }
    bool focal() const { return std::signbit(r); }
    float red() const { return std::fabs(r); }
    static ContextBlockValue of(float red, float green, float blue, float t, bool focal) {
        return {focal ? -std::fabs(red) : std::fabs(red), green, blue, t};
    }
};

// The pieces of the (at most two) blocks that the focal interval's ends cut on one pixel's ray,
// kept for the next frame: pieces[g][i] is the context value of piece i of block[g] (kNoBlock:
// group unused), pieces[g][kCutPiecesPerBlock + i] its focal value, tagged by region as
// ContextBlockValue is. Both regions are kept: a piece the focal end passes over and back again
// merges either way.
struct CutBlockPieces {
    static constexpr std::int64_t kNoBlock = INT64_MIN;
    std::int64_t block[2] = {kNoBlock, kNoBlock};
    ContextBlockValue pieces[2][2 * kCutPiecesPerBlock];

    ContextBlockValue* of(std::int64_t j) {
        return block[0] == j ? pieces[0] : (block[1] == j ? pieces[1] : nullptr);
    }
    // The region's half of block j's group (focal: its focal values), or null.
    ContextBlockValue* of(std::int64_t j, bool focal) {
        ContextBlockValue* group = of(j);
        return group != nullptr ? group + (focal ? kCutPiecesPerBlock : 0) : nullptr;
    }
    // Keeps the groups of blocks j0 and j1 (kNoBlock: none) and gives the ones missing a group
    // whose block is neither, emptied.
    void holdFor(std::int64_t j0, std::int64_t j1);
    void forgetFocal();
};

// The blocks of one pixel's ray: values[j - firstBlock] for j in [firstBlock, firstBlock + count)
// are their context values, focalValues[j - firstBlock] their focal values (each region keeps its
// own, so a block the focal region uncovers or covers again merges; null until the pixel's ray
// first meets a focal region that keeps blocks, or when the cache had no room for them).
// rayA / rayB: the ray's context domain [max(box.t0, 0), box.t1) in mm, for the "uncut" test.
struct PixelBlocks {
    ContextBlockValue* values = nullptr;  // null: no cache for this pixel
    ContextBlockValue* focalValues = nullptr;
    std::int64_t firstBlock = 0;
    std::int64_t count = 0;
    double rayA = 0.0;
    double rayB = 0.0;
    bool read = false;              // known values may be merged instead of re-integrated
    CutBlockPieces* cut = nullptr;  // the cut blocks' pieces (null: none kept)
};

// Drops the focal values of one pixel's blocks (a new focal generation).
inline void forgetFocalBlocks(ContextBlockValue* focalValues, std::int64_t count) {
    for (std::int64_t i = 0; i < count; ++i) {
        focalValues[i] = ContextBlockValue{};
    }
}

// What a cache's values depend on besides the focal region; equal keys = reusable values.
struct ContextCacheKey {
    int width = 0;
    int height = 0;
    Camera camera;
    SamplingSettings sampling;
    double stepMm = 0.0;  // the resolved h
    ContextSettings context;
    LightingSettings lighting;
    const void* volume = nullptr;
    const void* features = nullptr;
    const void* labels = nullptr;
    std::uint64_t contextTfHash = 0;
    bool operator==(const ContextCacheKey&) const = default;
};

// FNV-1a of everything a TF's classification reads (forEachRenderingField: points, objects,
// outside, h_ref; not names).
std::uint64_t transferFunctionHash(const TransferFunction& tf);
// What a focal block's value depends on beyond the key: the focal mode, its shading and its TF.
std::uint64_t focalBlocksHash(const FocalSettings& focal, const TransferFunction& focalTf);

// Owned by the caller (the workbench's render service, the bench) and passed in RenderInputs:
// a whole-image render fills it, a masked render (recastFocal) reads and updates it. Only the
// float path uses it; values are bit-exact copies, so results never depend on it.
class ContextBlockCache {
public:
    // Above this many context block values (16 bytes each) a frame keeps no cache: 512 MiB. A
    // 512^2 liver view at boundary's default step keeps 3.9 M (63 MiB); a 1024^2 one about four
    // times as many. Focal values come on top, within the same bound, only for the pixels whose
    // rays met a focal `dvr` region.
    static constexpr std::uint64_t kDefaultMaxBlocks = std::uint64_t{32} << 20;
    explicit ContextBlockCache(std::uint64_t maxBlocks = kDefaultMaxBlocks)
        : m_maxBlocks(maxBlocks) {}

    static constexpr std::uint32_t kNoFocalValues = UINT32_MAX;
    struct PixelSpan {
        std::int64_t firstBlock = 0;
        std::uint32_t offset = 0;
        std::uint32_t count = 0;  // 0: this pixel has no blocks kept
        // Its focal values in Tile::focalValues (kNoFocalValues: none yet).
        std::uint32_t focalOffset = kNoFocalValues;
        // The focal generation its focal values belong to (older ones are dropped on use).
        std::uint32_t focalGeneration = 0;
    };
    // One tile of the renderer's tile grid (tileSize^2 pixels, row-major).
    struct Tile {
        std::vector<PixelSpan> spans;
        std::vector<ContextBlockValue> values;
        std::vector<ContextBlockValue> focalValues;
        // Per pixel (tileSize^2, row-major), allocated when a pixel of the tile first meets a
        // focal interval that cuts its blocks; empty before.
        std::vector<CutBlockPieces> cut;
    };

    // Forget everything (e.g. when memory is wanted back).
    void clear();
    bool valid() const { return m_valid; }
    const ContextCacheKey& key() const { return m_key; }
    std::uint64_t blockCount() const;
    std::uint64_t memoryBytes() const;

    // Renderer side: a full render starts a cache for `key` over a tilesX x tilesY grid...
    void begin(const ContextCacheKey& key, int tilesX, int tilesY, int tileSize);
    // Each frame that uses the cache names its focalBlocksHash first. A change starts a new
    // generation: focal values stored before it are not read (a pixel drops them when it is next
    // cast), so a focal TF edit keeps the context values and none of the focal ones.
    void useFocal(std::uint64_t focalHash);
    std::uint32_t focalGeneration() const { return m_focalGeneration; }
    // Room for n more blocks of one pixel (thread-safe); false once the frame passed maxBlocks,
    // which makes finish() drop the cache (memory stays bounded for tiny steps).
    bool reserve(std::uint64_t n);
    // Room for n more values in any frame of the cache (thread-safe); false, and nothing kept,
    // when they would pass maxBlocks (the cache stays valid: those values are just not kept).
    bool reserveMore(std::uint64_t n);
    // ... and ends it; false (and a cleared cache) when it did not fit.
    bool finish();
    Tile& tile(int index) { return m_tiles[static_cast<std::size_t>(index)]; }
    int tileSize() const { return m_tileSize; }

private:
    std::uint64_t m_maxBlocks;
    ContextCacheKey m_key;
    std::vector<Tile> m_tiles;
    int m_tileSize = 0;
    bool m_valid = false;
    std::uint64_t m_focalHash = 0;
    std::uint32_t m_focalGeneration = 0;
    std::atomic<std::uint64_t> m_reserved{0};
    std::atomic<bool> m_overflow{false};
};

}  // namespace focal
