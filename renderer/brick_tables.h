// BrickTableCache: the per-brick skip tables of recent frames (which bricks each region's
// classification can see, and the chessboard distance to them: METHOD §7), owned by a caller or a
// renderer and keyed by value on everything they are computed from, never by a hash or a serial.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "renderer/classify/transfer_function.h"
#include "renderer/core/render_settings.h"
#include "renderer/features/brick_grid.h"

namespace focal {

// One frame's tables, per brick id: 0 where the context / focal classification can see the brick,
// else the distance to the nearest such brick (brickSkipDistances); bricksVisible counts the
// context's visible bricks. Immutable once made, so frames and caches share them.
struct BrickTables {
    std::shared_ptr<const std::vector<std::uint8_t>> contextSkip;
    std::shared_ptr<const std::vector<std::uint8_t>> focalSkip;
    std::uint64_t bricksVisible = 0;
};

// What a frame's tables are computed from, held by value. The LUTs a frame classifies with are
// those of its TFs (RenderInputs), so the TFs stand for them.
struct BrickTablesKey {
    BrickGrid grid;  // a copy shares the grid's summaries: compared by value, a copy in O(1)
    ContextMode mode = ContextMode::Boundary;
    float isoValueHu = 0.0f;  // iso's v; 0 in the other modes
    bool needMask = false;    // boundary on a grid with a mask: bricks without one are invisible
    TransferFunction contextTf;
    TransferFunction focalTf;

    bool operator==(const BrickTablesKey& o) const {
        return mode == o.mode && isoValueHu == o.isoValueHu && needMask == o.needMask &&
               grid == o.grid && sameForRendering(contextTf, o.contextTf) &&
               sameForRendering(focalTf, o.focalTf);
    }
};

// The tables of the last two keys, and the skip distances of the last two visibility tables.
// The tables cost ~0.5 ms on the liver's 61k bricks and the distances ~4 ms (measured), more than
// a small context-off frame, and do not change while only the camera or the focal shape moves.
// Safe to share between threads (a frame locks it twice); copies share the tables.
class BrickTableCache {
public:
    BrickTableCache() = default;
    BrickTableCache(const BrickTableCache& other);
    BrickTableCache& operator=(const BrickTableCache& other);

    // The tables stored for a key equal to `key`, if any.
    std::optional<BrickTables> find(const BrickTablesKey& key);
    void store(const BrickTablesKey& key, const BrickTables& tables);
    // brickSkipDistances(grid, visible), or the distances stored for an equal table of the same
    // brick counts (a TF edit that moves no visibility keeps them).
    std::shared_ptr<const std::vector<std::uint8_t>> skipDistances(
        const BrickGrid& grid, const std::vector<std::uint8_t>& visible);
    // Forgets everything (and lets go of the grids it held).
    void clear();

private:
    struct Entry {
        BrickTablesKey key;
        BrickTables tables;
    };
    struct Distances {
        ivec3 counts{-1};
        std::vector<std::uint8_t> visible;
        std::shared_ptr<const std::vector<std::uint8_t>> distances;
    };
    mutable std::mutex m_mutex;
    // Least recently used next: the two keys a view alternates between both stay.
    std::array<std::optional<Entry>, 2> m_entries;
    std::size_t m_nextEntry = 0;
    std::array<Distances, 2> m_distances;
    std::size_t m_nextDistances = 0;
};

}  // namespace focal
