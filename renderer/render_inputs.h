// RenderInputs: non-owning pointers to everything one frame reads (METHOD §0-§7), and optional
// caches it may update. The caller keeps the objects alive during render(); nothing here is
// copied or owned.
// Null means "absent": no features (modes needing them draw nothing), no bricks (no skipping), no
// focal TF (the context TF is used), no labels (label objects never match), no LUTs (baked per
// frame).
#pragma once

#include <functional>

#include "renderer/brick_tables.h"
#include "renderer/cache/context_cache.h"
#include "renderer/classify/transfer_function.h"
#include "renderer/core/camera.h"
#include "renderer/core/volume.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/focal/focal_shape.h"

namespace focal {

struct RenderInputs {
    const Volume* volume = nullptr;            // required
    const Camera* camera = nullptr;            // required
    const FeatureVolumes* features = nullptr;  // as requiredFeatures(settings) asks
    const BrickGrid* bricks = nullptr;         // built with the same features (mask bits)
    const TransferFunction* contextTf = nullptr;
    const TransferFunction* focalTf = nullptr;
    const Volume* labels = nullptr;          // int16 label volume, same geometry as volume
    const TfLut* contextLut = nullptr;       // optional: baked from contextTf by the caller
    const TfLut* focalLut = nullptr;         // optional: baked from focalTf by the caller
    const FocalShape* focalShape = nullptr;  // focal region; null or focal.enabled false: none
    // Optional, and the one thing render() writes besides the image: whole-image renders fill it,
    // masked ones (recastFocal) read and update it; the image never depends on it.
    ContextBlockCache* contextCache = nullptr;
    // Optional: the per-brick skip tables of recent frames, read and extended by render(); null:
    // the renderer's own. Keyed by value, so one cache may serve any renderers and inputs.
    BrickTableCache* brickTables = nullptr;
    // Optional: asked before each tile is traced, from any tracing thread (so it must be
    // thread-safe); true abandons the frame: the pixels of the tiles not reached stay as render()
    // cleared them (transparent), so the caller drops the image. Null: never abandoned.
    const std::function<bool()>* cancelled = nullptr;
};

}  // namespace focal
