// CpuRenderer (METHOD §1, §4, §7, §8): resolves settings, bakes TF LUTs and per-brick tables, then
// traces each pixel (or each pixel of a mask: the incremental recast) of a fixed 16 x 16 tile grid
// in parallel, draws the focal outline rim; integer counters per tile, no per-sample allocation.
#include "renderer/cpu/cpu_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "renderer/core/hash.h"
#include "renderer/focal/segments.h"
#include "renderer/integrate/modes.h"

namespace focal {

namespace {

using kernel::FrameKernel;
using kernel::RayKernel;
using kernel::RayRecord;

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Everything resolved once per frame, independent of T and V.
struct FrameSetup {
    RenderSettings s;
    const Volume* volume = nullptr;
    const FeatureVolumes* features = nullptr;
    // Reference mode: the parts `features` holds, computed again in double from the volume (the
    // reference must not share the float / int16 features it judges), from the renderer's
    // ReferenceFeatureCache.
    ReferenceFeaturesPtr reference;
    const BrickGrid* bricks = nullptr;  // null when skipping is off
    const Volume* labels = nullptr;
    const FocalShape* shape = nullptr;  // null: no focal region this frame
    bool doublePath = false;
    double stepMm = 1.0;
    double gradEps = 0.0;
    TransferFunction emptyTf;
    const TransferFunction* contextTf = nullptr;
    const TransferFunction* focalTf = nullptr;
    TfLut ownContextLut;
    TfLut ownFocalLut;
    const TfLut* contextLut = nullptr;
    const TfLut* focalLut = nullptr;
    // Per brick: 0 where the context / focal classification can see it, else the distance to
    // the nearest such brick (brickSkipDistances); shared with the cache that holds them.
    std::shared_ptr<const std::vector<std::uint8_t>> contextSkip;
    std::shared_ptr<const std::vector<std::uint8_t>> focalSkip;
    DBox3 indexBox;
    dvec3 eye{0.0};
    dvec3 viewAxis{0.0, 0.0, 1.0};
    double zNear = 0.0;
    double zFar = 1.0;
    std::uint64_t bricksVisible = 0;
    bool simd = true;  // CpuRendererOptions::simd
    // RenderInputs::cancelled, asked before each tile.
    const std::function<bool()>* cancelled = nullptr;
};

bool brickHasFinite(const BrickInfo& b) {
    return b.minValue <= b.maxValue;
}

// The tables of one frame from its grid, mode and LUTs (the LUTs are those of key's TFs).
BrickTables computeBrickTables(const FrameSetup& f, const BrickTablesKey& key,
                               BrickTableCache& cache) {
    const BrickGrid& g = *f.bricks;
    const int n = g.brickCount();
    std::vector<std::uint8_t> contextVisible(static_cast<std::size_t>(n), 0);
    std::vector<std::uint8_t> focalVisible(static_cast<std::size_t>(n), 0);
    std::uint64_t visible = 0;
    for (int id = 0; id < n; ++id) {
        const BrickInfo& b = g.brick(id);
        // A brick with no finite voxel classifies every sample as transparent (NaN -> alpha 0).
        const bool finite = brickHasFinite(b);
        // iso sees the bricks whose range may hold v; its walk crosses the others by their side.
        const bool ctx = key.mode == ContextMode::Iso
                             ? kernel::isoBrickClass(b, key.isoValueHu) == 0
                             : finite && !f.contextLut->transparentOver(b.minValue, b.maxValue) &&
                                   (!key.needMask || b.anyMask);
        const bool foc = finite && !f.focalLut->transparentOver(b.minValue, b.maxValue);
        contextVisible[static_cast<std::size_t>(id)] = ctx ? 1 : 0;
        focalVisible[static_cast<std::size_t>(id)] = foc ? 1 : 0;
        visible += ctx ? 1u : 0u;
    }
    BrickTables t;
    t.bricksVisible = visible;
    t.contextSkip = cache.skipDistances(g, contextVisible);
    t.focalSkip = cache.skipDistances(g, focalVisible);
    return t;
}

// The frame's brick tables, from `cache` when it holds those of an equal key (the common case:
// the camera or the focal shape moved).
void buildVisibility(FrameSetup& f, BrickTableCache& cache) {
    if (f.bricks == nullptr) {
        return;
    }
    BrickTablesKey key;
    key.grid = *f.bricks;
    key.mode = f.s.context.mode;
    key.isoValueHu = key.mode == ContextMode::Iso ? f.s.context.iso.valueHu : 0.0f;
    key.needMask = key.mode == ContextMode::Boundary && f.bricks->hasMask();
    key.contextTf = *f.contextTf;
    key.focalTf = *f.focalTf;
    std::optional<BrickTables> tables = cache.find(key);
    if (!tables) {
        tables = computeBrickTables(f, key, cache);
        cache.store(key, *tables);
    }
    f.contextSkip = tables->contextSkip;
    f.focalSkip = tables->focalSkip;
    f.bricksVisible = tables->bricksVisible;
}

// Resolves settings and tables (from `tables`, the renderer's own cache unless the inputs bring
// one); returns false when there is nothing to render.
bool setupFrame(const RenderInputs& in, const RenderSettings& settings, bool forceDouble,
                const CpuRendererOptions& options, BrickTableCache& tables,
                ReferenceFeatureCache& referenceFeatures, FrameSetup& f) {
    if (in.volume == nullptr) {
        return false;
    }
    f.s = settings;
    f.s.validate();
    const Volume& vol = *in.volume;
    f.volume = &vol;
    f.features = in.features;
    f.labels = in.labels;
    f.cancelled = in.cancelled;
    f.shape = CpuRenderer::activeShape(in, f.s);
    const double sMin = vol.minSpacingMm();
    SamplingSettings& smp = f.s.sampling;
    if (smp.reference) {
        f.doublePath = true;
        f.stepMm = resolvedStepMm(f.s, sMin);
        smp.jitter = false;
        smp.earlyTerminationEps = 0.0f;
        f.s.skip.bricks = false;
    } else {
        f.doublePath = forceDouble;
        f.stepMm = resolvedStepMm(f.s, sMin);
    }
    f.contextTf = in.contextTf != nullptr ? in.contextTf : &f.emptyTf;
    f.focalTf = in.focalTf != nullptr ? in.focalTf : f.contextTf;
    if (in.contextLut != nullptr && in.contextTf != nullptr) {
        f.contextLut = in.contextLut;
    } else {
        f.ownContextLut = TfLut(*f.contextTf);
        f.contextLut = &f.ownContextLut;
    }
    if (in.focalLut != nullptr && in.focalTf != nullptr) {
        f.focalLut = in.focalLut;
    } else if (f.focalTf == f.contextTf) {
        f.focalLut = f.contextLut;
    } else {
        f.ownFocalLut = TfLut(*f.focalTf);
        f.focalLut = &f.ownFocalLut;
    }
    const bool skipUsable = f.s.skip.bricks && !f.doublePath && in.bricks != nullptr &&
                            !in.bricks->empty() && in.bricks->volumeDims() == vol.dims();
    f.bricks = skipUsable ? in.bricks : nullptr;
    buildVisibility(f, in.brickTables != nullptr ? *in.brickTables : tables);
    f.simd = options.simd;

    f.gradEps = in.features != nullptr
                    ? static_cast<double>(in.features->epsilon())
                    : 1e-6 * static_cast<double>(vol.maxValue() - vol.minValue()) / sMin;
    if (!smp.reference) {
        referenceFeatures.clear();
    } else if (in.features != nullptr && in.features->hasMagnitude()) {
        f.reference = referenceFeatures.get(
            vol, in.features->settings(),
            FeatureRequest{in.features->hasGradient(), in.features->hasMask()}, in.cancelled);
        if (f.reference == nullptr) {
            return false;  // abandoned while building: the frame stays as cleared
        }
        f.gradEps = f.reference->epsilon();
    }
    const ivec3 n = vol.dims();
    f.indexBox = DBox3{dvec3(-0.5), dvec3(n) - dvec3(0.5)};
    return true;
}

void setupDepth(const CameraFrame& cam, FrameSetup& f) {
    f.eye = cam.eyeMm;
    f.viewAxis = cam.forward;
    double lo = kInfinity;
    double hi = -kInfinity;
    for (int c = 0; c < 8; ++c) {
        const dvec3 idx((c & 1) ? f.indexBox.hi.x : f.indexBox.lo.x,
                        (c & 2) ? f.indexBox.hi.y : f.indexBox.lo.y,
                        (c & 4) ? f.indexBox.hi.z : f.indexBox.lo.z);
        const double z = glm::dot(f.volume->worldFromIndex(idx) - f.eye, f.viewAxis);
        lo = std::fmin(lo, z);
        hi = std::fmax(hi, z);
    }
    f.zNear = lo;
    f.zFar = hi > lo ? hi : lo + 1.0;
}

template <typename T, typename V>
FrameKernel<T, V> makeKernel(const FrameSetup& f, const V* voxels) {
    FrameKernel<T, V> k;
    k.field = kernel::VoxelSampler<V, T>::make(voxels, f.volume->dims());
    k.field.simd = f.simd;
    k.volume = f.volume;
    k.features = f.features;
    k.reference = f.reference.get();
    k.bricks = f.bricks;
    k.context = kernel::Classifier<T>{f.contextLut, f.contextTf, nullptr,
                                      static_cast<T>(f.contextTf->hRefMm)};
    k.focal =
        kernel::Classifier<T>{f.focalLut, f.focalTf, nullptr, static_cast<T>(f.focalTf->hRefMm)};
    if (f.labels != nullptr && f.labels->dims() == f.volume->dims()) {
        if (f.contextTf->hasLabelObjects()) {
            k.context.labels = f.labels;
        }
        if (f.focalTf->hasLabelObjects()) {
            k.focal.labels = f.labels;
        }
    }
    if (!(k.context.hRefMm > T(0))) {
        k.context.hRefMm = T(1);
    }
    if (!(k.focal.hRefMm > T(0))) {
        k.focal.hRefMm = T(1);
    }
    k.contextSkip = f.bricks != nullptr ? f.contextSkip->data() : nullptr;
    k.focalSkip = f.bricks != nullptr ? f.focalSkip->data() : nullptr;
    k.ctx = f.s.context;
    k.foc = f.s.focal;
    k.light = f.s.lighting;
    k.terminationEps = static_cast<T>(f.s.sampling.earlyTerminationEps);
    k.gradEps = static_cast<T>(f.gradEps);
    k.gradWorldFromIndex = glm::transpose(f.volume->indexFromWorldLinear());
    k.voxelMm = f.volume->minSpacingMm();
    return k;
}

// Where one pixel's context blocks live in a ContextBlockCache (tile null: no cache).
struct PixelCacheSlot {
    ContextBlockCache* cache = nullptr;
    ContextBlockCache::Tile* tile = nullptr;
    int index = 0;             // the pixel within its tile, row-major
    bool fresh = false;        // a whole-image render: the pixel's span is allocated anew
    bool focalBlocks = false;  // the focal region keeps blocks (focal `dvr`)
};

// The pixel's PixelBlocks: its span of the cache when there is one that matches this ray.
template <typename T>
PixelBlocks pixelBlocks(const RayKernel<T>& rk, double rayA, double rayB, const SegmentList& segs,
                        const PixelCacheSlot& slot) {
    PixelBlocks pb;
    pb.rayA = rayA;
    pb.rayB = rayB;
    if (slot.tile == nullptr) {
        return pb;
    }
    const CellRange range = rk.lattice.cells(rayA, rayB);
    if (range.empty()) {
        return pb;
    }
    const std::int64_t first = contextBlockOf(range.first);
    const std::int64_t count = contextBlockOf(range.last) - first + 1;
    ContextBlockCache::PixelSpan& span = slot.tile->spans[static_cast<std::size_t>(slot.index)];
    std::vector<ContextBlockValue>& values = slot.tile->values;
    if (slot.fresh) {
        span = {};
        if (count <= std::int64_t{1} << 20 &&
            slot.cache->reserve(static_cast<std::uint64_t>(count))) {
            span = {first, static_cast<std::uint32_t>(values.size()),
                    static_cast<std::uint32_t>(count), ContextBlockCache::kNoFocalValues,
                    slot.cache->focalGeneration()};
            values.resize(values.size() + static_cast<std::size_t>(count));  // all unknown
        }
    }
    if (span.count != 0 && span.firstBlock == first && span.count == count) {
        pb.values = values.data() + span.offset;
        // The focal values: allocated (all unknown) when the ray first meets a focal region
        // that keeps blocks, so a view keeps them only for the pixels the lens has visited.
        std::vector<ContextBlockValue>& focalValues = slot.tile->focalValues;
        const bool metFocal = std::any_of(segs.begin(), segs.end(), [](const Segment& sg) {
            return sg.role == SegmentRole::Focal;
        });
        if (span.focalOffset == ContextBlockCache::kNoFocalValues && slot.focalBlocks && metFocal &&
            focalValues.size() + static_cast<std::size_t>(count) < UINT32_MAX &&
            slot.cache->reserveMore(static_cast<std::uint64_t>(count))) {
            // The generation is left as it was: the pieces' focal halves may be older.
            span.focalOffset = static_cast<std::uint32_t>(focalValues.size());
            focalValues.resize(focalValues.size() + static_cast<std::size_t>(count));
        }
        if (span.focalOffset != ContextBlockCache::kNoFocalValues) {
            pb.focalValues = focalValues.data() + span.focalOffset;
        }
        const std::uint32_t generationSeen = span.focalGeneration;
        if (span.focalGeneration != slot.cache->focalGeneration()) {
            if (pb.focalValues != nullptr) {
                forgetFocalBlocks(pb.focalValues, count);  // of another focal TF or mode
            }
            span.focalGeneration = slot.cache->focalGeneration();
        }
        pb.firstBlock = first;
        pb.count = count;
        pb.read = !slot.fresh;
        // The blocks holding the segments' inner ends (f_in, f_out) composite in pieces: keep
        // a group of pieces for each.
        std::int64_t cutBlock[2] = {CutBlockPieces::kNoBlock, CutBlockPieces::kNoBlock};
        int cuts = 0;
        for (const Segment& sg : segs) {
            for (const double t : {sg.t0, sg.t1}) {
                if (t > rayA && t < rayB && cuts < 2) {
                    const std::int64_t j = contextBlockOf(rk.lattice.cellOf(t));
                    if (cuts == 0 || cutBlock[0] != j) {
                        cutBlock[cuts++] = j;
                    }
                }
            }
        }
        std::vector<CutBlockPieces>& cut = slot.tile->cut;
        if (cuts > 0 || !cut.empty()) {
            if (cut.empty()) {
                cut.resize(slot.tile->spans.size());
            }
            CutBlockPieces& pieces = cut[static_cast<std::size_t>(slot.index)];
            if (slot.fresh) {
                pieces = {};
            } else if (span.focalGeneration != generationSeen) {
                pieces.forgetFocal();
            }
            pieces.holdFor(cutBlock[0], cutBlock[1]);
            pb.cut = &pieces;
        }
    }
    return pb;
}

template <typename T, typename V>
RgbaT<T> tracePixel(const FrameKernel<T, V>& fk, const FrameSetup& f, const DRay& wr, double jitter,
                    FrameCounters& counters, RayRecord& record, int* segCount,
                    const PixelCacheSlot& slot = {}) {
    const dmat3& ainv = f.volume->indexFromWorldLinear();
    const dvec3 oIdx = f.volume->indexFromWorld(wr.origin);
    const dvec3 dIdx = ainv * wr.direction;
    const DInterval box = clipRayToBox(DRay{oIdx, dIdx}, f.indexBox);
    std::optional<DInterval> focal;
    if (f.shape != nullptr && !box.empty()) {
        focal = f.shape->intersect(wr);
    }
    const SegmentList segs =
        buildSegments(box, focal, f.s.context.mode, f.s.context.front, f.s.context.ghostFactor);
    if (segCount != nullptr) {
        *segCount = segs.count;
    }
    if (segs.count == 0) {
        return {};
    }
    ++counters.raysCast;
    RayKernel<T> rk;
    rk.oIdx = kernel::Vec3<T>(oIdx);
    rk.dIdx = kernel::Vec3<T>(dIdx);
    rk.oIdxD = oIdx;
    rk.dIdxD = dIdx;
    rk.dirWorld = kernel::Vec3<T>(wr.direction);
    rk.lattice = RayLattice(f.stepMm, jitter);
    rk.dIdxLength = glm::length(dIdx);
    for (int a = 0; a < 3; ++a) {
        const double d = static_cast<double>(rk.dIdx[a]);
        rk.invDIdx[a] = d != 0.0 && std::isfinite(1.0 / d) ? 1.0 / d : 0.0;
    }
    const double range = f.zFar - f.zNear;
    rk.depthOffset = (glm::dot(wr.origin - f.eye, f.viewAxis) - f.zNear) / range;
    rk.depthRate = glm::dot(wr.direction, f.viewAxis) / range;

    if (f.s.debug != DebugView::None) {
        return kernel::debugPixel(fk, rk, segs, f.s.debug, counters);
    }
    // The ray's context domain, as buildSegments clips it.
    const PixelBlocks blocks = pixelBlocks(rk, std::fmax(box.t0, 0.0), box.t1, segs, slot);
    AccumulatorT<T> acc;
    for (const Segment& s : segs) {
        if (s.role == SegmentRole::Focal) {
            kernel::integrateFocal(fk, rk, s, acc, counters, record, blocks);
        } else {
            kernel::integrateContext(fk, rk, s, acc, counters, record, blocks);
        }
        if (acc.terminated(fk.terminationEps)) {
            break;
        }
    }
    return acc.result();
}

// The focal outline of one frame: the rim pixels and the premultiplied colour drawn over them.
struct OutlinePass {
    PixelMask rim;
    vec4 colour{0.0f};  // premultiplied (opacity * rgb, opacity)
    bool active = false;
};

// Outline over a premultiplied pixel: o + (1 - o.alpha) * p (keeps 0 <= rgb <= alpha <= 1).
inline vec4 overOutline(const OutlinePass& o, const vec4& p) {
    const float keep = 1.0f - o.colour.w;
    return vec4(o.colour.x + keep * p.x, o.colour.y + keep * p.y, o.colour.z + keep * p.z,
                std::fmin(o.colour.w + keep * p.w, 1.0f));
}

// mask: null = every pixel of the region; otherwise only its set pixels are traced and written.
// cache: null, or the cache this frame fills (fresh) or reads and updates.
template <typename T, typename V>
void renderTiles(const FrameSetup& f, const V* voxels, const CameraFrame& cam,
                 const PixelRegion& region, const PixelMask* mask, const OutlinePass& outline,
                 ContextBlockCache* cache, bool cacheFresh, Image& image,
                 std::vector<FrameCounters>& tileCounters) {
    const FrameKernel<T, V> fk = makeKernel<T, V>(f, voxels);
    const int w = image.width();
    const int h = image.height();
    const int tilesX = (w + CpuRenderer::kTileSize - 1) / CpuRenderer::kTileSize;
    const int tilesY = (h + CpuRenderer::kTileSize - 1) / CpuRenderer::kTileSize;
    tileCounters.assign(static_cast<std::size_t>(tilesX * tilesY), FrameCounters{});
    const bool jitter = f.s.sampling.jitter;
    const std::uint32_t seed = f.s.sampling.seed;
    // Only the region's tiles, one a task: the few dozen tiles of a focal move differ a lot in
    // cost (a 5-px move 1.3 % faster than the image's whole tile range under TBB's auto
    // partitioner, paired, measured).
    const int rtx0 = region.x0 / CpuRenderer::kTileSize;
    const int rty0 = region.y0 / CpuRenderer::kTileSize;
    const int rtw =
        std::max((region.x1 + CpuRenderer::kTileSize - 1) / CpuRenderer::kTileSize - rtx0, 0);
    const int rth =
        std::max((region.y1 + CpuRenderer::kTileSize - 1) / CpuRenderer::kTileSize - rty0, 0);
    if (rtw == 0 || rth == 0) {
        return;
    }
    tbb::parallel_for(
        tbb::blocked_range<int>(0, rtw * rth, 1),
        [&](const tbb::blocked_range<int>& r) {
            for (int i = r.begin(); i != r.end(); ++i) {
                const int tx = rtx0 + i % rtw;
                const int ty = rty0 + i / rtw;
                const int tile = ty * tilesX + tx;
                const int x0 = std::max(tx * CpuRenderer::kTileSize, region.x0);
                const int y0 = std::max(ty * CpuRenderer::kTileSize, region.y0);
                const int x1 = std::min((tx + 1) * CpuRenderer::kTileSize, region.x1);
                const int y1 = std::min((ty + 1) * CpuRenderer::kTileSize, region.y1);
                if (x0 >= x1 || y0 >= y1 || (f.cancelled != nullptr && (*f.cancelled)())) {
                    continue;  // an abandoned frame leaves the tiles it did not reach as they are
                }
                FrameCounters& c = tileCounters[static_cast<std::size_t>(tile)];
                PixelCacheSlot slot;
                if (cache != nullptr) {
                    slot.cache = cache;
                    slot.tile = &cache->tile(tile);
                    slot.fresh = cacheFresh;
                    slot.focalBlocks = f.shape != nullptr && f.s.focal.mode == FocalMode::Dvr;
                }
                for (int y = y0; y < y1; ++y) {
                    for (int x = x0; x < x1; ++x) {
                        if (mask != nullptr && !mask->test(x, y)) {
                            continue;
                        }
                        const DRay wr = cam.rayD(static_cast<double>(x), static_cast<double>(y));
                        const double j =
                            jitter
                                ? static_cast<double>(pixelJitter(
                                      static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y),
                                      static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h),
                                      seed))
                                : 0.0;
                        RayRecord rec = image.hasDepth() ? RayRecord{} : RayRecord::unwanted();
                        slot.index = (y - ty * CpuRenderer::kTileSize) * CpuRenderer::kTileSize +
                                     (x - tx * CpuRenderer::kTileSize);
                        const RgbaT<T> px = tracePixel(fk, f, wr, j, c, rec, nullptr, slot);
                        const vec4 out(static_cast<float>(px.r), static_cast<float>(px.g),
                                       static_cast<float>(px.b), static_cast<float>(px.a));
                        image.at(x, y) = outline.active && outline.rim.test(x, y)
                                             ? overOutline(outline, out)
                                             : out;
                        if (image.hasDepth()) {
                            image.depthAt(x, y) = static_cast<float>(rec.firstHitT);
                        }
                    }
                }
            }
        },
        tbb::simple_partitioner());
}

// What the context's blocks depend on besides the focal region (ContextBlockCache).
ContextCacheKey contextCacheKey(const RenderInputs& in, const FrameSetup& f, int width,
                                int height) {
    ContextCacheKey k;
    k.width = width;
    k.height = height;
    k.camera = *in.camera;
    k.sampling = f.s.sampling;
    k.stepMm = f.stepMm;
    k.context = f.s.context;
    k.lighting = f.s.lighting;
    k.volume = f.volume;
    k.features = f.features;
    k.labels = f.labels;
    k.contextTfHash = transferFunctionHash(*f.contextTf);
    return k;
}

// The whole frame, or only the set pixels of `mask` (same per-pixel code either way).
void renderFrame(const RenderInputs& inputs, const RenderSettings& settings,
                 const CpuRendererOptions& options, BrickTableCache& tables,
                 ReferenceFeatureCache& referenceFeatures, const PixelRegion& requested,
                 const PixelMask* mask, Image& image, FrameStats& stats) {
    const auto t0 = std::chrono::steady_clock::now();
    stats = FrameStats{};
    PixelRegion region = requested.clipped(image.width(), image.height());
    if (mask != nullptr) {
        const PixelRect mb = mask->bounds();
        region = PixelRegion{std::max(region.x0, mb.x0), std::max(region.y0, mb.y0),
                             std::min(region.x1, mb.x1), std::min(region.y1, mb.y1)};
        if (region.x1 <= region.x0 || region.y1 <= region.y0) {
            region = PixelRegion{0, 0, 0, 0};
        }
    }
    std::uint64_t pixels = 0;
    for (int y = region.y0; y < region.y1; ++y) {
        for (int x = region.x0; x < region.x1; ++x) {
            if (mask != nullptr && !mask->test(x, y)) {
                continue;
            }
            ++pixels;
            image.at(x, y) = vec4(0.0f);
            if (image.hasDepth()) {
                image.depthAt(x, y) = kInfinity;
            }
        }
    }
    stats.pixels = pixels;
    FrameSetup f;
    if (inputs.camera == nullptr || inputs.camera->validate().has_value() || stats.pixels == 0 ||
        !setupFrame(inputs, settings, false, options, tables, referenceFeatures, f)) {
        stats.frameMs = msSince(t0);
        return;
    }
    const CameraFrame cam = cameraFrame(*inputs.camera, image.width(), image.height());
    setupDepth(cam, f);
    PixelRegion cast = region;
    if (f.s.context.mode == ContextMode::Off) {
        // METHOD §7: with the context off only pixels whose rays meet the shape are cast; the
        // shape's screen bound contains every such pixel (the rest stays background).
        PixelRect b;
        if (f.shape != nullptr) {
            b = f.shape->screenBounds(*inputs.camera, image.width(), image.height());
        }
        cast = PixelRegion{std::max(region.x0, b.x0), std::max(region.y0, b.y0),
                           std::min(region.x1, b.x1), std::min(region.y1, b.y1)};
        if (cast.x1 <= cast.x0 || cast.y1 <= cast.y0) {
            cast = PixelRegion{0, 0, 0, 0};
        }
    }
    // The outline (docs/FOCAL.md): an inner rim of the footprint, a function of the per-pixel
    // ray-vs-shape test only, so a recast of the changed footprints reproduces it exactly.
    OutlinePass outline;
    const int outlineRadius = outlineRadiusPx(f.s.focal.outlineWidthPx);
    if (f.shape != nullptr && outlineRadius > 0 && cast.x1 > cast.x0 && cast.y1 > cast.y0) {
        const PixelMask footprint =
            focalFootprint(f.shape, *inputs.camera, image.width(), image.height(), outlineRadius);
        outline.rim =
            outlineRim(footprint, image.width(), image.height(), f.s.focal.outlineWidthPx);
        const float a = outlineOpacity(f.s.focal.outlineWidthPx);
        const vec3 c = f.s.focal.outlineColour;
        outline.colour = vec4(a * c.x, a * c.y, a * c.z, a);
        outline.active = !outline.rim.bounds().empty();
    }
    stats.bricksTotal =
        f.bricks != nullptr ? static_cast<std::uint64_t>(f.bricks->brickCount()) : 0;
    stats.bricksVisible = f.bricksVisible;
    stats.setupMs = msSince(t0);

    // The block cache: a whole-image frame fills it anew, any other frame of the same key reads
    // and updates it (values are bit-exact, so the image is the same either way). Used when the
    // context keeps blocks (boundary and dvr composite in them, dmip takes their maxima) or the
    // focal region does (dvr): with iso or no context it keeps the focal blocks alone.
    ContextBlockCache* cache = nullptr;
    bool cacheFresh = false;
    const ContextMode ctxMode = f.s.context.mode;
    const bool contextBlocks = ctxMode == ContextMode::Boundary || ctxMode == ContextMode::Dvr ||
                               ctxMode == ContextMode::Dmip;
    const bool focalBlocks = f.shape != nullptr && f.s.focal.mode == FocalMode::Dvr;
    if (inputs.contextCache != nullptr && !f.doublePath && f.s.debug == DebugView::None &&
        (contextBlocks || focalBlocks)) {
        const ContextCacheKey key = contextCacheKey(inputs, f, image.width(), image.height());
        const bool whole = mask == nullptr && region.x0 == 0 && region.y0 == 0 &&
                           region.x1 == image.width() && region.y1 == image.height();
        if (whole) {
            const int tilesX =
                (image.width() + CpuRenderer::kTileSize - 1) / CpuRenderer::kTileSize;
            const int tilesY =
                (image.height() + CpuRenderer::kTileSize - 1) / CpuRenderer::kTileSize;
            inputs.contextCache->begin(key, tilesX, tilesY, CpuRenderer::kTileSize);
            cache = inputs.contextCache;
            cacheFresh = true;
        } else if (inputs.contextCache->valid() && inputs.contextCache->key() == key) {
            cache = inputs.contextCache;
        }
        if (cache != nullptr) {
            cache->useFocal(focalBlocksHash(f.s.focal, *f.focalTf));
        }
    }

    const auto t1 = std::chrono::steady_clock::now();
    std::vector<FrameCounters> tiles;
    const Volume& vol = *f.volume;
    if (vol.voxelType() == VoxelType::Int16) {
        const std::int16_t* v = vol.int16Voxels().data();
        if (f.doublePath) {
            renderTiles<double>(f, v, cam, cast, mask, outline, nullptr, false, image, tiles);
        } else {
            renderTiles<float>(f, v, cam, cast, mask, outline, cache, cacheFresh, image, tiles);
        }
    } else {
        const float* v = vol.floatVoxels().data();
        if (f.doublePath) {
            renderTiles<double>(f, v, cam, cast, mask, outline, nullptr, false, image, tiles);
        } else {
            renderTiles<float>(f, v, cam, cast, mask, outline, cache, cacheFresh, image, tiles);
        }
    }
    if (cacheFresh) {
        cache->finish();
    }
    for (const FrameCounters& c : tiles) {
        stats.counters += c;
    }
    stats.tiles = tiles.size();
    stats.traceMs = msSince(t1);
    stats.frameMs = msSince(t0);
}

}  // namespace

const FocalShape* CpuRenderer::activeShape(const RenderInputs& inputs,
                                           const RenderSettings& settings) {
    return settings.focal.enabled && inputs.focalShape != nullptr && !inputs.focalShape->isEmpty()
               ? inputs.focalShape
               : nullptr;
}

void CpuRenderer::render(const RenderInputs& inputs, const RenderSettings& settings,
                         const PixelRegion& requested, Image& image, FrameStats& stats) {
    renderFrame(inputs, settings, m_options, m_brickTables, m_referenceFeatures, requested, nullptr,
                image, stats);
}

void CpuRenderer::render(const RenderInputs& inputs, const RenderSettings& settings,
                         const PixelMask& mask, Image& image, FrameStats& stats) {
    renderFrame(inputs, settings, m_options, m_brickTables, m_referenceFeatures,
                PixelRegion::whole(), &mask, image, stats);
}

PixelMask CpuRenderer::focalChangeMask(const RenderInputs& inputs, const RenderSettings& settings,
                                       const FocalShape* previousShape, int width, int height) {
    if (inputs.camera == nullptr) {
        return PixelMask{};
    }
    const PixelMask& before = footprint(previousShape, *inputs.camera, width, height);
    const PixelMask& after =
        footprint(activeShape(inputs, settings), *inputs.camera, width, height);
    return PixelMask::unite(before, after);
}

const PixelMask& CpuRenderer::footprint(const FocalShape* shape, const Camera& camera, int width,
                                        int height) {
    if (shape == nullptr) {
        return m_noFootprint;
    }
    for (std::size_t i = 0; i < m_footprints.size(); ++i) {
        const FootprintMemo& m = m_footprints[i];
        if (m.used && m.width == width && m.height == height && m.shape == *shape &&
            m.camera == camera) {
            m_nextFootprint = 1 - i;  // least recently used next: a reference held stays valid
            return m.mask;
        }
    }
    FootprintMemo& m = m_footprints[m_nextFootprint];
    m_nextFootprint = 1 - m_nextFootprint;
    m.mask = focalFootprint(shape, camera, width, height);
    m.used = true;
    m.shape = *shape;
    m.camera = camera;
    m.width = width;
    m.height = height;
    return m.mask;
}

void CpuRenderer::recastFocal(const RenderInputs& inputs, const RenderSettings& settings,
                              const FocalShape* previousShape, Image& image, FrameStats& stats) {
    const auto t0 = std::chrono::steady_clock::now();
    const PixelMask mask =
        focalChangeMask(inputs, settings, previousShape, image.width(), image.height());
    const double maskMs = msSince(t0);
    render(inputs, settings, mask, image, stats);
    stats.setupMs += maskMs;
    stats.frameMs = msSince(t0);
}

CpuRenderer::RayResult CpuRenderer::traceRay(const RenderInputs& inputs,
                                             const RenderSettings& settings, const DRay& worldRay,
                                             double jitter, bool doublePrecision) const {
    RayResult out;
    out.firstHitT = kInfinity;
    FrameSetup f;
    if (inputs.camera == nullptr || !setupFrame(inputs, settings, doublePrecision, m_options,
                                                m_brickTables, m_referenceFeatures, f)) {
        return out;
    }
    setupDepth(cameraFrame(*inputs.camera, 1, 1), f);
    if (f.s.sampling.reference) {
        jitter = 0.0;
    }
    RayRecord rec;
    auto run = [&](auto tag, const auto* voxels) {
        using T = decltype(tag);
        using V = std::remove_cv_t<std::remove_pointer_t<decltype(voxels)>>;
        const FrameKernel<T, V> fk = makeKernel<T, V>(f, voxels);
        out.colour =
            castRgba<double>(tracePixel(fk, f, worldRay, jitter, out.counters, rec, &out.segments));
    };
    const Volume& vol = *f.volume;
    if (vol.voxelType() == VoxelType::Int16) {
        if (f.doublePath) {
            run(0.0, vol.int16Voxels().data());
        } else {
            run(0.0f, vol.int16Voxels().data());
        }
    } else {
        if (f.doublePath) {
            run(0.0, vol.floatVoxels().data());
        } else {
            run(0.0f, vol.floatVoxels().data());
        }
    }
    out.firstHitT = rec.firstHitT;
    return out;
}

}  // namespace focal
