// ContextBlockCache storage and the TF fingerprint of its key (METHOD §6, §7). The values are
// written and read by the integrators (integrate/unit_store.h) through PixelBlocks views that
// CpuRenderer hands out per pixel; this file only keeps the memory and the key.
#include "renderer/cache/context_cache.h"

#include <bit>
#include <cstring>
#include <type_traits>

#include "renderer/classify/transfer_function.h"

namespace focal {

namespace {

struct Fnv1a {
    std::uint64_t h = 14695981039346656037ull;
    void bytes(const void* p, std::size_t n) {
        const auto* c = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) {
            h = (h ^ c[i]) * 1099511628211ull;
        }
    }
    void f(float v) {
        const auto u = std::bit_cast<std::uint32_t>(v);
        bytes(&u, sizeof u);
    }
    void i(std::int64_t v) { bytes(&v, sizeof v); }
};

}  // namespace

std::uint64_t transferFunctionHash(const TransferFunction& tf) {
    Fnv1a h;
    forEachRenderingField(tf, [&h](const auto& x) {
        using X = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<X, float>) {
            h.f(x);  // by its bits
        } else {
            h.i(static_cast<std::int64_t>(x));  // sizes, labels, flags and enums
        }
    });
    return h.h;
}

std::uint64_t focalBlocksHash(const FocalSettings& focal, const TransferFunction& focalTf) {
    Fnv1a h;
    h.i(static_cast<std::int64_t>(focal.mode));
    h.i(focal.shading ? 1 : 0);
    h.i(static_cast<std::int64_t>(transferFunctionHash(focalTf)));
    return h.h;
}

void CutBlockPieces::holdFor(std::int64_t j0, std::int64_t j1) {
    bool keep[2];
    for (int g = 0; g < 2; ++g) {
        keep[g] = block[g] != kNoBlock && (block[g] == j0 || block[g] == j1);
    }
    for (const std::int64_t j : {j0, j1}) {
        if (j == kNoBlock || of(j) != nullptr) {
            continue;
        }
        // At most two blocks are wanted, and j is not held: a group not kept is free.
        const int g = keep[0] ? 1 : 0;
        block[g] = j;
        keep[g] = true;
        for (ContextBlockValue& v : pieces[g]) {
            v = ContextBlockValue{};
        }
    }
}

void CutBlockPieces::forgetFocal() {
    for (auto& group : pieces) {
        forgetFocalBlocks(group + kCutPiecesPerBlock, kCutPiecesPerBlock);
    }
}

void ContextBlockCache::useFocal(std::uint64_t focalHash) {
    if (focalHash != m_focalHash) {
        m_focalHash = focalHash;
        ++m_focalGeneration;
    }
}

void ContextBlockCache::clear() {
    m_tiles.clear();
    m_tiles.shrink_to_fit();
    m_key = ContextCacheKey{};
    m_tileSize = 0;
    m_valid = false;
}

std::uint64_t ContextBlockCache::blockCount() const {
    std::uint64_t n = 0;
    for (const Tile& t : m_tiles) {
        n += t.values.size() + t.focalValues.size();
    }
    return n;
}

std::uint64_t ContextBlockCache::memoryBytes() const {
    std::uint64_t n = 0;
    for (const Tile& t : m_tiles) {
        n += (t.values.capacity() + t.focalValues.capacity()) * sizeof(ContextBlockValue) +
             t.spans.capacity() * sizeof(PixelSpan) + t.cut.capacity() * sizeof(CutBlockPieces);
    }
    return n;
}

void ContextBlockCache::begin(const ContextCacheKey& key, int tilesX, int tilesY, int tileSize) {
    m_key = key;
    m_tileSize = tileSize;
    m_tiles.resize(static_cast<std::size_t>(tilesX) * static_cast<std::size_t>(tilesY));
    for (Tile& t : m_tiles) {
        t.spans.assign(static_cast<std::size_t>(tileSize) * static_cast<std::size_t>(tileSize),
                       PixelSpan{});
        t.values.clear();  // keeps its capacity: the next frame of the same size reuses it
        t.focalValues.clear();
        t.cut.clear();  // allocated again (all unknown) where a focal interval cuts blocks
    }
    m_reserved = 0;
    m_overflow = false;
    m_valid = true;
}

bool ContextBlockCache::reserve(std::uint64_t n) {
    if (m_overflow.load(std::memory_order_relaxed)) {
        return false;
    }
    if (m_reserved.fetch_add(n, std::memory_order_relaxed) + n > m_maxBlocks) {
        m_overflow = true;
        return false;
    }
    return true;
}

bool ContextBlockCache::reserveMore(std::uint64_t n) {
    if (m_reserved.fetch_add(n, std::memory_order_relaxed) + n > m_maxBlocks) {
        m_reserved.fetch_sub(n, std::memory_order_relaxed);
        return false;
    }
    return true;
}

bool ContextBlockCache::finish() {
    if (m_overflow) {
        clear();
        return false;
    }
    // Tiles grow pixel by pixel; give back what growth left over (the next frame of a similar
    // view needs about as much, so this copies rarely).
    for (Tile& t : m_tiles) {
        for (std::vector<ContextBlockValue>* v : {&t.values, &t.focalValues}) {
            if (v->capacity() > v->size() + v->size() / 2) {
                v->shrink_to_fit();
            }
        }
    }
    return m_valid;
}

}  // namespace focal
