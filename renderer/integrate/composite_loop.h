// The emission-absorption cell loop shared by `dvr` and `boundary` (METHOD §3, §4): per cell
// alpha' = clamp(alpha_tf * m * gamma * S, 0, 1), alpha_k = correctOpacity(alpha', dt/h_ref),
// C += T alpha_k c, T *= 1 - alpha_k; early termination at T <= eps. A policy supplies m and S.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "renderer/cache/context_cache.h"
#include "renderer/classify/shading.h"
#include "renderer/integrate/modes.h"

namespace focal::kernel {

// One segment's walk over its blocks, context or focal (see compositeCells): which blocks are
// merged from the pixel's cache, which are integrated (in stretches of consecutive blocks), and
// the stores. The segment's end blocks that its ends cut composite in pieces of kCutPieceCells
// (context_cache.h), merged and stored like blocks through the pixel's CutBlockPieces.
template <typename T>
class ContextBlockRun {
public:
    ContextBlockRun(const PixelBlocks& px, const RayLattice& lattice, const Segment& seg,
                    AccumulatorT<T>& acc, T terminationEps, FrameCounters& counters,
                    RayRecord& record)
        : m_px(px),
          m_lattice(lattice),
          m_seg(seg),
          m_acc(acc),
          m_eps(terminationEps),
          m_counters(counters),
          m_record(record),
          m_focal(seg.role == SegmentRole::Focal),
          // A ghosted front composites other values than the same blocks behind the shape.
          m_cacheable(std::is_same_v<T, float> && px.values != nullptr &&
                      seg.opacityFactor == 1.0f) {}

    // Before cell k is composited into `block`: merges the open unit (block, or piece of a cut
    // block) when k lies in a new one; returns the end (exclusive) of k's unit. The ray stops
    // only where a cell makes its T <= eps (emit), as without blocks: a merge never stops it
    // (with eps >= 1 a merged empty block would otherwise end it).
    std::int64_t open(std::int64_t k, AccumulatorT<T>& block) {
        if (k < m_openEnd && k >= m_open) {
            return m_openEnd;  // most cells: the open unit's
        }
        if (m_open != kNone) {
            flush(block, true);
        }
        m_open = unitOf(k);
        m_openEnd = nextUnit(m_open);
        return m_openEnd;
    }

    // The segment's units in order (blocks, and the pieces of its cut end blocks): known ones
    // merged, each run of the others integrated by one walk(kFrom, kTo) -> bool (false:
    // terminated), which composites through open(). One walk per run, across blocks and pieces
    // alike: a walk split at each cut block cost a context-off frame 18 % (measured).
    template <typename Walk>
    void integrate(const SegmentCells& cells, AccumulatorT<T>& block, Walk&& walk) {
        const std::int64_t bFirst = contextBlockOf(cells.range.first);
        const std::int64_t bLast = contextBlockOf(cells.range.last);
        // Only the segment's end blocks can be cut: decide those two once (per block it was a
        // tenth of a focal move, merges included).
        m_firstUncut = uncutAt(bFirst);
        m_lastUncut = uncutAt(bLast);
        m_bFirst = bFirst;
        m_bLast = bLast;
        if (m_cacheable && m_px.cut != nullptr) {
            // The region's half of each group (CutBlockPieces).
            const std::ptrdiff_t half = m_focal ? kCutPiecesPerBlock : 0;
            ContextBlockValue* first = m_firstUncut ? nullptr : m_px.cut->of(bFirst);
            ContextBlockValue* last = m_lastUncut ? nullptr : m_px.cut->of(bLast);
            m_firstPieces = first != nullptr ? first + half : nullptr;
            m_lastPieces = last != nullptr ? last + half : nullptr;
            // Which pieces of the two end blocks lie wholly inside the segment, decided once
            // (asked per piece, it was two lattice times each of several tests per piece).
            m_firstInside = m_firstPieces != nullptr ? piecesInside(bFirst) : 0u;
            m_lastInside = m_lastPieces != nullptr ? piecesInside(bLast) : 0u;
        }
        const std::int64_t end = cells.range.last + 1;
        for (std::int64_t u = unitOf(cells.range.first); u < end;) {
            if (const std::int64_t merged = mergeMiddleBlocks(u); merged > 0) {
                (m_focal ? m_counters.focalBlocksCached : m_counters.contextBlocksCached) +=
                    static_cast<std::uint64_t>(merged);
                u += merged * kContextBlockCells;
                m_nextStore = u;
                continue;
            }
            if (const ContextBlockValue* v = knownUnit(u)) {
                if (merge(*v)) {
                    ++(isPiece(u) ? m_counters.cutPiecesCached
                                  : (m_focal ? m_counters.focalBlocksCached
                                             : m_counters.contextBlocksCached));
                    u = nextUnit(u);
                    m_nextStore = u;
                    continue;
                }
            }
            std::int64_t uEnd = nextUnit(u);  // the run's end (exclusive), a unit boundary
            while (uEnd < end && knownUnit(uEnd) == nullptr) {
                uEnd = nextUnit(uEnd);
            }
            m_nextStore = u;
            const bool go =
                walk(std::max(cells.range.first, u), std::min(cells.range.last, uEnd - 1));
            if (m_open != kNone) {
                // The last unit walked: complete, or cut short where the ray terminated (which
                // depends on T_acc: merged, not stored).
                flush(block, go);
            }
            if (!go) {
                return;
            }
            storeIdentityBefore(uEnd);  // walked units nothing was composited in
            u = uEnd;
        }
    }

private:
    static constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::min();

    // Units are named by their first cell: block j's is 64 j, piece p's 8 p (a block's and its
    // first piece's coincide, but a block is either cut or not).
    bool isPiece(std::int64_t u) const { return cutAt(contextBlockOf(u)); }
    std::int64_t unitOf(std::int64_t k) const {
        const std::int64_t j = contextBlockOf(k);
        return cutAt(j) ? (k >> kCutPieceShift) << kCutPieceShift : j << kContextBlockShift;
    }
    std::int64_t nextUnit(std::int64_t u) const {
        return u + (isPiece(u) ? kCutPieceCells : kContextBlockCells);
    }
    ContextBlockValue* piecesOf(std::int64_t j) const {
        return j == m_bFirst ? m_firstPieces : (j == m_bLast ? m_lastPieces : nullptr);
    }
    const ContextBlockValue* knownUnit(std::int64_t u) const {
        const std::int64_t j = contextBlockOf(u);
        return cutAt(j) ? knownPiece(piecesOf(j), u >> kCutPieceShift) : known(j);
    }

    // From unit u on, merges the known blocks strictly between the segment's end blocks (never
    // cut, so their slots are direct) while merge() would; returns how many. The tests of merge()
    // with its threshold hoisted: no merge records a hit, so it is fixed for the stretch (a 5-px
    // focal move 3 % faster than block by block through knownUnit(), paired, session 10).
    std::int64_t mergeMiddleBlocks(std::int64_t u) {
        if (!m_cacheable || !m_px.read) {
            return 0;
        }
        const std::int64_t j0 = contextBlockOf(u);
        const std::int64_t i0 = j0 - m_px.firstBlock;
        if (j0 <= m_bFirst || j0 >= m_bLast || i0 < 0) {
            return 0;
        }
        const std::int64_t iEnd = std::min(m_bLast - m_px.firstBlock, m_px.count);
        const ContextBlockValue* values = m_focal ? m_px.focalValues : m_px.values;
        if (values == nullptr) {
            return 0;
        }
        const T thr = m_record.firstHitT == kInfinity ? std::max(T(0.5), m_eps) : m_eps;
        Vec3<T> c = m_acc.colour;
        T t = m_acc.transmittance;
        std::int64_t i = i0;
        for (; i < iEnd; ++i) {
            const ContextBlockValue& v = values[i];
            if (!v.known() || v.focal() != m_focal) {
                break;
            }
            const T vt = static_cast<T>(v.t);
            if (t * vt <= thr) {
                break;
            }
            c += t * Vec3<T>(static_cast<T>(v.red()), static_cast<T>(v.g), static_cast<T>(v.b));
            t *= vt;
        }
        m_acc.colour = c;
        m_acc.transmittance = t;
        return i - i0;
    }

    // Merges a known value unless the ray's T crosses 1/2 or the termination threshold in it:
    // such a unit is integrated instead, which finds the hit cell, or where the ray stops.
    bool merge(const ContextBlockValue& v) {
        const T t = static_cast<T>(v.t);
        const T rayT = m_acc.transmittance * t;
        if ((m_record.firstHitT == kInfinity && rayT <= T(0.5)) || rayT <= m_eps) {
            return false;
        }
        m_acc.addBlock(Vec3<T>(static_cast<T>(v.red()), static_cast<T>(v.g), static_cast<T>(v.b)),
                       t);
        return true;
    }

    void flush(AccumulatorT<T>& block, bool complete) {
        m_acc.addBlock(block.colour, block.transmittance);
        if (!m_cacheable) {
            // Nothing to store (no cache, or a ghosted front): the merge is all there is.
            block = AccumulatorT<T>{};
            m_open = kNone;
            m_openEnd = kNone;
            return;
        }
        storeIdentityBefore(m_open);
        if (complete) {
            storeUnit(m_open, block.colour, block.transmittance);
        }
        m_nextStore = m_openEnd;
        block = AccumulatorT<T>{};
        m_open = kNone;
        m_openEnd = kNone;
    }
    // Cells of block j clipped to the ray's context domain lie wholly inside this segment.
    bool uncutAt(std::int64_t j) const { return blockInsideSegment(m_lattice, j, m_px, m_seg); }
    // The same for the segment's blocks: those between its end blocks lie inside its cells
    // (tau(first + 1) > t0, tau(last) < t1), so only the end blocks need the test.
    bool uncut(std::int64_t j) const {
        if (j > m_bFirst && j < m_bLast) {
            return true;
        }
        return j == m_bFirst ? m_firstUncut : (j == m_bLast ? m_lastUncut : uncutAt(j));
    }
    // An end block that the segment's end cuts: composited in pieces.
    bool cutAt(std::int64_t j) const {
        return (j == m_bFirst && !m_firstUncut) || (j == m_bLast && !m_lastUncut);
    }
    ContextBlockValue* slot(std::int64_t j) const {
        const std::int64_t i = j - m_px.firstBlock;
        ContextBlockValue* values = m_focal ? m_px.focalValues : m_px.values;
        return m_cacheable && values != nullptr && i >= 0 && i < m_px.count && uncut(j) ? values + i
                                                                                        : nullptr;
    }
    const ContextBlockValue* known(std::int64_t j) const {
        if (!m_px.read) {
            return nullptr;
        }
        const ContextBlockValue* v = slot(j);
        return v != nullptr && v->known() && v->focal() == m_focal ? v : nullptr;
    }
    // Bit i: piece i of block j has its cells (clipped to the ray's context domain) wholly
    // inside the segment.
    unsigned piecesInside(std::int64_t j) const {
        unsigned inside = 0;
        for (int i = 0; i < kCutPiecesPerBlock; ++i) {
            const std::int64_t p = j * kCutPiecesPerBlock + i;
            const double lo = std::max(m_lattice.tau(p * kCutPieceCells), m_px.rayA);
            const double hi = std::min(m_lattice.tau((p + 1) * kCutPieceCells), m_px.rayB);
            if (m_seg.t0 <= lo && hi <= m_seg.t1) {
                inside |= 1u << static_cast<unsigned>(i);
            }
        }
        return inside;
    }
    // Piece p of a cut end block whose group is `pieces`, when its cells lie wholly inside the
    // segment; null otherwise or without a group.
    ContextBlockValue* pieceSlot(ContextBlockValue* pieces, std::int64_t p) const {
        if (pieces == nullptr) {
            return nullptr;
        }
        const unsigned inside = pieces == m_firstPieces ? m_firstInside : m_lastInside;
        const auto i = static_cast<unsigned>(p & (kCutPiecesPerBlock - 1));
        return ((inside >> i) & 1u) != 0 ? pieces + i : nullptr;
    }
    const ContextBlockValue* knownPiece(ContextBlockValue* pieces, std::int64_t p) const {
        if (!m_px.read) {
            return nullptr;
        }
        const ContextBlockValue* v = pieceSlot(pieces, p);
        return v != nullptr && v->known() && v->focal() == m_focal ? v : nullptr;
    }
    void storeUnit(std::int64_t u, const Vec3<T>& c, T t) {
        if constexpr (std::is_same_v<T, float>) {
            const std::int64_t j = contextBlockOf(u);
            ContextBlockValue* v = cutAt(j) ? pieceSlot(piecesOf(j), u >> kCutPieceShift) : slot(j);
            if (v != nullptr) {
                *v = ContextBlockValue::of(c.x, c.y, c.z, t, m_focal);
            }
        }
    }
    // The units from m_nextStore up to uEnd (exclusive) were walked and composited nothing.
    void storeIdentityBefore(std::int64_t uEnd) {
        for (std::int64_t u = m_nextStore; u < uEnd; u = nextUnit(u)) {
            storeUnit(u, Vec3<T>(0), T(1));
        }
        m_nextStore = std::max(m_nextStore, uEnd);
    }

    const PixelBlocks& m_px;
    const RayLattice& m_lattice;
    const Segment& m_seg;
    AccumulatorT<T>& m_acc;
    T m_eps;
    FrameCounters& m_counters;
    RayRecord& m_record;
    bool m_focal;  // the focal segment's blocks (tagged apart from the context's)
    bool m_cacheable;
    std::int64_t m_open = kNone;     // the open unit (its first cell) ...
    std::int64_t m_openEnd = kNone;  // ... and the next unit's
    std::int64_t m_nextStore = 0;    // the first unit not yet stored
    std::int64_t m_bFirst = kNone;   // the segment's end blocks (set by integrate)
    std::int64_t m_bLast = kNone;
    bool m_firstUncut = false;
    bool m_lastUncut = false;
    ContextBlockValue* m_firstPieces = nullptr;  // the end blocks' groups of pieces, when kept
    ContextBlockValue* m_lastPieces = nullptr;
    unsigned m_firstInside = 0;  // their pieces inside the segment (piecesInside)
    unsigned m_lastInside = 0;
};

// Policy: bool pre(p, T& m) (false: cell contributes nothing, skip the sample);
//         T post(p, Vec3<T>& g, bool& haveG) (extra opacity factor, may fetch the gradient);
//         const std::uint8_t* hardMask() (what pre() tests, when that is all it does, or null);
//         bool chunkOpacity(ChunkClassify&) (true when the chunk can compute m * post() too,
//         after filling in what it needs).
// The float / int16 path samples interior cells in packed runs (sampleRun, bit for bit the
// scalar f) and composites them in order, so the picture is the same with SIMD on or off.
//
// blocks: the pixel's view of the ContextBlockCache (values null: none). Context and focal
// segments alike composite in its blocks: each block of kContextBlockCells cells composites from
// (0, 1) and merges into acc; the ray's T at a cell is T_acc * T_block, which early termination and
// the first hit test. With blocks.values, known blocks wholly inside the segment are merged from
// the cache when T_acc * T_block crosses neither threshold in them (T_block only falls along a
// block, so its final value tells), else integrated: bit for bit what integrating them all gives.
// The blocks integrated whole are stored (a terminated one depends on T_acc and is not).
template <typename T, typename V, typename Policy>
inline void compositeCells(const FrameKernel<T, V>& fk, const RayKernel<T>& ray, const Segment& seg,
                           const Classifier<T>& cls, const std::uint8_t* skipDistance, bool shading,
                           const Policy& policy, AccumulatorT<T>& acc, FrameCounters& counters,
                           RayRecord& record, const PixelBlocks& blocks) {
    const T factor = static_cast<T>(seg.opacityFactor);
    if (!(factor > T(0))) {
        return;
    }
    const double invHRef = 1.0 / static_cast<double>(cls.hRefMm);
    // The block being composited; merged into acc when the next one opens.
    AccumulatorT<T> block;
    AccumulatorT<T>& target = block;
    // A classified cell: shade, composite, note the hit; false when the ray terminates.
    // shaded: col is already lit (the chunk shaded it, bit for bit as below).
    // midOf() -> double: the cell's midpoint, asked for only when it becomes the first hit (the
    // chunk path's cells need no LatticeCell otherwise).
    auto emit = [&](auto&& midOf, const Vec3<T>& p, Vec3<T> col, T alpha, Vec3<T> g, bool haveG,
                    bool shaded = false) {
        if (!(alpha > T(0))) {
            return true;
        }
        if (shading && !shaded) {
            if (!haveG) {
                g = gradientWorld(fk, p);
            }
            col = shadeHeadlight(col, headlightCosine(g, ray.dirWorld, fk.gradEps), fk.light);
        }
        target.add(col, alpha);
        // The ray's T: acc's, times the open block's (what merging it would give, same rounding).
        const T rayT = acc.transmittance * block.transmittance;
        if (record.firstHitT == kInfinity && rayT <= T(0.5)) {
            record.firstHitT = midOf();
        }
        return !(rayT <= fk.terminationEps);
    };
    // One cell; classify() gives cls(f(p), p) (computed here, or taken from a chunk).
    // maskTested: the chunk already found the hard mask set here, which is all pre() decides.
    auto body = [&](const LatticeCell& c, const Vec3<T>& p, auto&& classify,
                    bool maskTested = false) {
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
    };
    auto visit = [&](const LatticeCell& c, const Vec3<T>& p) {
        return body(c, p, [&] { return cls(fk.field(p), p); });
    };
    // Hull of the values the classification can see: alpha is exactly 0 outside it (TfLut), so
    // a chunk's cells outside it need no classification. Label objects see any value.
    float hullLo = -std::numeric_limits<float>::infinity();
    float hullHi = std::numeric_limits<float>::infinity();
    if (cls.lut != nullptr && cls.labels == nullptr) {
        const std::vector<ValueRange>& pos = cls.lut->positiveRanges();
        if (pos.empty()) {
            hullLo = std::numeric_limits<float>::infinity();  // nothing is a candidate
            hullHi = -hullLo;
        } else {
            // widened a little: soft object edges are computed in float here, double there
            hullLo = pos.front().lo - (1e-5f * std::fabs(pos.front().lo) + 1e-5f);
            hullHi = pos.back().hi + (1e-5f * std::fabs(pos.back().hi) + 1e-5f);
        }
    }
    // The block a cell is composited in is opened (the previous one merged) just before the cell.
    ContextBlockRun<T>* blockRun = nullptr;
    // visitCells over k0..k1, opening each block where its cells start.
    auto scalarCells = [&](const SegmentCells& cells, std::int64_t k0, std::int64_t k1) {
        for (std::int64_t k = k0; k <= k1;) {
            const std::int64_t kEnd = std::min(k1, blockRun->open(k, block) - 1);
            if (!visitCells(ray, cells, k, kEnd, counters, visit)) {
                return false;
            }
            k = kEnd + 1;
        }
        return true;
    };
    // The chunk sampler's view of the ray and its classification: the same for every run of the
    // segment, so set up once (per run it cost ~5 % of the anchor frame, measured).
    constexpr bool kChunked = std::is_same_v<T, float> && std::is_same_v<V, std::int16_t>;
    ChunkRay chunk;
    ChunkClassify classify;
    const ChunkClassify* classifyIn = nullptr;
    bool chunkOpacity = false;  // the chunk computes the cell's whole opacity
    if constexpr (kChunked) {
        chunk = chunkRay(fk.field, ray, policy.hardMask());
        // The LUT is looked up in the chunk too (same bits); plain emission-absorption also
        // takes the chunk's corrected opacity.
        if (cls.lut != nullptr && cls.labels == nullptr) {
            classify.lut = cls.lut->tables();
            classify.opacityFactor = factor;
            classify.cellOverHRef = static_cast<float>(ray.lattice.step() * invHRef);
            classifyIn = &classify;
            chunkOpacity = policy.chunkOpacity(classify);
            // Shading reads the feature gradient (gradientWorld): the chunk fetches it.
            if (chunkOpacity && shading && classify.gradient == nullptr && fk.features != nullptr &&
                fk.features->gradientPart() != nullptr) {
                classify.gradient = fk.features->gradientPart()->quantised.front().data();
                classify.gradScale = fk.features->gradientScale();
            }
            // ... and shades it in the lanes too, when its exponent allows.
            if (chunkOpacity && shading && classify.gradient != nullptr &&
                shadingInLanes(fk.light)) {
                classify.shade = true;
                classify.light = fk.light;
                classify.viewX = static_cast<float>(ray.dirWorld.x);
                classify.viewY = static_cast<float>(ray.dirWorld.y);
                classify.viewZ = static_cast<float>(ray.dirWorld.z);
                classify.gradEps = static_cast<float>(fk.gradEps);
            }
        }
    }
    // Slots whose colour and opacity the chunk gave whole, lit when lighting is on: these
    // composite in the register loop of compositeSlots.
    const bool slotsComplete =
        classifyIn != nullptr && chunkOpacity && (!shading || classify.shade);
    // Composites slots [slot, ...) of a run that starts at cell k while each is complete (not
    // `exact`) and lies before cell `cellLimit` of the run: emit()'s operations with the
    // accumulator in registers (through memory it was a store-to-load wait per cell, on the
    // chain of T). Stops after the first cell at which the ray's T reaches the hit (1/2, while
    // there is no hit) or the termination threshold, and leaves that cell's tests to the caller
    // (crossed = true). Returns the next slot.
    auto compositeSlots = [&](const RunSamples& s, int slot, int cellLimit, bool& crossed) {
        T cr = target.colour.x, cg = target.colour.y, cb = target.colour.z;
        T t = target.transmittance;
        // The ray's T is accT * t; accT does not change inside one block.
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
        target.colour = Vec3<T>(cr, cg, cb);
        target.transmittance = t;
        return slot;
    };
    auto visitRun = [&](const SegmentCells& cells, std::int64_t k0, std::int64_t k1) {
        if constexpr (kChunked) {
            // Interior cells in chunks; the two clipped end cells through visitCells.
            const std::int64_t i0 = std::max(k0, cells.range.first + 1);
            const std::int64_t i1 = std::min(k1, cells.range.last - 1);
            if (i1 >= i0) {
                // The segment's clipped end cells in this run (k0 < i0: its first cell; k1 > i1:
                // its last) are sampled with the chunks next to them (RunEnds), as slots with
                // cell -1 and n: by the scalar cell loop they were 9 % of a 5-px focal move, and
                // the move is 6.4 % faster (paired, session 11). A dropped one (no length) goes
                // through visitCells as before.
                auto endCell = [&](std::int64_t kEnd, RunEndCell& e) {
                    const LatticeCell c = cells.cell(kEnd);
                    e = RunEndCell{c.mid, static_cast<float>(c.length * invHRef)};
                    return c.length > 0.0;
                };
                RunEnds ends;
                bool firstPending = k0 < i0 && endCell(k0, ends.first);
                bool lastPending = k1 > i1 && endCell(k1, ends.last);
                if (!firstPending && !scalarCells(cells, k0, i0 - 1)) {
                    return false;
                }
                // Runs of up to 64 cells: the hard mask and the TF hull thin them, and packing
                // the survivors 16 to a vector pays for the cells a terminating ray samples past
                // its end (at most one run): the anchor frame 6 % faster than 16-cell runs,
                // context off 22 % (docs/RENDERING.md, fourth round).
                RunSamples s;
                for (std::int64_t k = i0; k <= i1;) {
                    ends.before = firstPending;
                    const std::int64_t room = kRunCells - (ends.before ? 1 : 0);
                    ends.after = lastPending && i1 - k + 1 < room;
                    const int n = static_cast<int>(std::min(room, i1 - k + 1));
                    sampleRun(chunk, k, n, hullLo, hullHi, classifyIn, s,
                              ends.before || ends.after ? &ends : nullptr);
                    const int before = ends.before ? 1 : 0;
                    firstPending = false;
                    lastPending = lastPending && !ends.after;
                    // Cells outside the hull classify to alpha 0 and add nothing: not in s.
                    // The ray terminated at slot `slot` (cell k + cell[slot]).
                    auto terminate = [&](int slot) {
                        const int i = s.cell[slot];
                        counters.cellsSampled += static_cast<std::uint64_t>(before + i + 1);
                        counters.cellsTerminated +=
                            static_cast<std::uint64_t>(cells.range.last - (k + i));
                        return false;
                    };
                    for (int slot = 0; slot < s.count;) {
                        const int i = s.cell[slot];
                        // Cells of this slot's unit: the run's cells before the next one.
                        const int cellLimit = static_cast<int>(
                            std::min<std::int64_t>(blockRun->open(k + i, block) - k, kRunCells));
                        if (slotsComplete && ((s.exact >> slot) & 1u) == 0) {
                            bool crossed = false;
                            slot = compositeSlots(s, slot, cellLimit, crossed);
                            if (crossed) {
                                // emit()'s tests of that cell, in its order.
                                const int last = slot - 1;
                                const T rayT = acc.transmittance * block.transmittance;
                                if (record.firstHitT == kInfinity && rayT <= T(0.5)) {
                                    record.firstHitT = cells.cell(k + s.cell[last]).mid;
                                }
                                if (rayT <= fk.terminationEps) {
                                    return terminate(last);
                                }
                            }
                            continue;
                        }
                        const Vec3<T> p(s.px[slot], s.py[slot], s.pz[slot]);
                        const std::int64_t kc = k + i;
                        const bool classified =
                            classifyIn != nullptr && ((s.exact >> slot) & 1u) == 0;
                        bool go = true;
                        if (!classified) {
                            go = body(cells.cell(kc), p, [&] { return cls(s.value[slot], p); });
                        } else if (chunkOpacity) {
                            const bool haveG = classify.gradient != nullptr;
                            go = emit(
                                [&] { return cells.cell(kc).mid; }, p,
                                Vec3<T>(s.red[slot], s.green[slot], s.blue[slot]), s.alpha[slot],
                                haveG ? Vec3<T>(s.gx[slot], s.gy[slot], s.gz[slot]) : Vec3<T>(0),
                                haveG, classify.shade);
                        } else {
                            go = body(
                                cells.cell(kc), p,
                                [&] {
                                    return Vec4<T>(s.red[slot], s.green[slot], s.blue[slot],
                                                   s.opacity[slot]);
                                },
                                chunk.mask != nullptr);
                        }
                        if (!go) {
                            return terminate(slot);
                        }
                        ++slot;
                    }
                    counters.cellsSampled +=
                        static_cast<std::uint64_t>(n + before + (ends.after ? 1 : 0));
                    k += n;
                }
                // The last cell when it was dropped or found no room in the last chunk.
                return (k1 > i1 && !ends.after) ? scalarCells(cells, i1 + 1, k1) : true;
            }
        }
        return scalarCells(cells, k0, k1);
    };
    const SegmentCells cells(ray.lattice, seg.t0, seg.t1);
    if (cells.range.empty()) {
        return;
    }
    ContextBlockRun<T> run(blocks, ray.lattice, seg, acc, fk.terminationEps, counters, record);
    blockRun = &run;
    run.integrate(cells, block, [&](std::int64_t kFrom, std::int64_t kTo) {
        return walkVisibleCells(ray, cells, kFrom, kTo, fk.bricks, skipDistance, counters,
                                visitRun);
    });
}

}  // namespace focal::kernel
