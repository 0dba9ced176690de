// GlSkipTables: the per-brick skip tables of METHOD §7 on the GPU: which bricks the context and
// focal classification can see, and the Chebyshev distance to the nearest visible one, as one
// RG8UI brick texture the ray caster reads. Recomputed only when what they depend on changes.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/classify/transfer_function.h"
#include "renderer/core/render_settings.h"
#include "renderer/features/brick_grid.h"
#include "renderer/gl/gl_context.h"

namespace focal::gl {

// What one frame's tables depend on: the grid (by value, O(1)), the mode's rule and the ranges
// where each region's TF has positive opacity (all the visibility test reads of a TF).
struct SkipTablesKey {
    BrickGrid grid;
    bool contextSkips = false;
    bool focalSkips = false;
    bool dmip = false;
    float dmipLoHu = 0.0f;
    bool needMask = false;
    std::vector<ValueRange> contextRanges;
    std::vector<ValueRange> focalRanges;
    bool operator==(const SkipTablesKey& o) const;
};

// Which regions skip in this frame, and what their tables are made from (GlRenderer's rule:
// boundary, dvr and dmip contexts and the focal dvr mode skip; iso and mip walk every cell).
// dmipOfMagnitude: dmip maximises |g|, not the value, so its bricks are judged by the mask only.
SkipTablesKey skipTablesKey(const BrickGrid& grid, const RenderSettings& settings,
                            const TransferFunction& contextTf, const TransferFunction& focalTf,
                            bool focalShape, bool dmipOfMagnitude = false);

class GlSkipTables {
public:
    // Compiles the passes on `context` (current on this thread); throws GlError with the log.
    explicit GlSkipTables(GlContext& context);
    ~GlSkipTables();
    GlSkipTables(const GlSkipTables&) = delete;
    GlSkipTables& operator=(const GlSkipTables&) = delete;

    // Makes the table for `key` unless the last one was made for an equal key. Throws GlError.
    void update(const SkipTablesKey& key);
    // RG8UI, brick counts in size: r the context's distance, g the focal region's (0 visible).
    // 0 before the first update or when the key's grid is empty.
    unsigned texture() const { return m_table; }
    // The table read back, two bytes a brick (context, focal), brick id order (tests).
    std::vector<std::uint8_t> readBack() const;
    // How often the passes ran (a camera or focal move must not add one).
    int builds() const { return m_builds; }

private:
    GlContext& m_context;
    unsigned m_visibility = 0, m_distance = 0;  // programs
    unsigned m_bricks = 0, m_table = 0, m_scratch = 0, m_ranges = 0;
    bool m_haveKey = false;
    SkipTablesKey m_key;
    BrickGrid m_uploadedGrid;
    bool m_haveGrid = false;
    int m_builds = 0;
};

}  // namespace focal::gl
