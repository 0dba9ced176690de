// CpuRenderer: a fixed grid of 16 x 16 pixel tiles over tbb::parallel_for, the same code path for
// every pixel, so 1 and 8 threads give the same bits (METHOD §8); the reference mode (double,
// h = s_min/16, TF from control points, no jitter / termination / skipping) as ground truth (§4).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "renderer/classify/compositing.h"
#include "renderer/features/reference_features.h"
#include "renderer/focal/focal_footprint.h"
#include "renderer/renderer.h"

namespace focal {

// How one CpuRenderer computes (never what: every choice gives the same bits).
struct CpuRendererOptions {
    // The chunk sampler's AVX-512 code where the CPU has it, else its scalar twin (tests and the
    // bench compare the two).
    bool simd = true;
};

class CpuRenderer final : public Renderer {
public:
    static constexpr int kTileSize = 16;

    CpuRenderer() = default;
    explicit CpuRenderer(const CpuRendererOptions& options) : m_options(options) {}
    const CpuRendererOptions& options() const { return m_options; }

    void render(const RenderInputs& inputs, const RenderSettings& settings,
                const PixelRegion& region, Image& image, FrameStats& stats) override;
    // Whole image.
    void render(const RenderInputs& inputs, const RenderSettings& settings, Image& image,
                FrameStats& stats) {
        render(inputs, settings, PixelRegion::whole(), image, stats);
    }
    // Only the pixels set in `mask` (those inside the image); every other pixel of `image` is left
    // as it is. Each recast pixel gets exactly the bits render() gives it (the same per-pixel
    // code, outline included). stats.pixels counts the mask's pixels, rays_cast the recast rays.
    void render(const RenderInputs& inputs, const RenderSettings& settings, const PixelMask& mask,
                Image& image, FrameStats& stats);

    // METHOD §7, recast only what changed: `image` holds a full render of the same inputs and
    // settings except the focal shape, focal TF or focal settings (same camera, context, volume,
    // features and image size); recasts the pixels whose rays meet `previousShape` or the new
    // shape, after which `image` equals a full render() bit for bit. previousShape: the shape
    // `image` was rendered with, null when that frame had no focal region (focal.enabled false).
    void recastFocal(const RenderInputs& inputs, const RenderSettings& settings,
                     const FocalShape* previousShape, Image& image, FrameStats& stats);
    // The pixels recastFocal() recasts: the union of both footprints inside the image. The
    // renderer keeps the last two footprints it computed, so a recast after a recast (the
    // previous shape's footprint is the last one's new shape) or after this call computes one
    // footprint, not two (each is ~0.25 ms of a 100 px sphere, measured).
    PixelMask focalChangeMask(const RenderInputs& inputs, const RenderSettings& settings,
                              const FocalShape* previousShape, int width, int height);
    // The shape a frame of these inputs and settings draws (null: no focal region).
    static const FocalShape* activeShape(const RenderInputs& inputs,
                                         const RenderSettings& settings);

    // One world ray through exactly the per-pixel code of render() (for tests and probes): the
    // lattice jitter is given; doublePrecision runs the double path with the exact TF at the
    // settings' step (reference settings still force h = s_min/16, no jitter/termination/skip).
    struct RayResult {
        RgbaT<double> colour;
        double firstHitT = 0.0;  // +inf when nothing reached alpha 0.5
        FrameCounters counters;
        int segments = 0;
    };
    RayResult traceRay(const RenderInputs& inputs, const RenderSettings& settings,
                       const DRay& worldRay, double jitter, bool doublePrecision) const;

private:
    // focalFootprint(shape, camera, width, height), from the memo when it holds that one.
    const PixelMask& footprint(const FocalShape* shape, const Camera& camera, int width,
                               int height);
    struct FootprintMemo {
        bool used = false;
        FocalShape shape;
        Camera camera;
        int width = 0;
        int height = 0;
        PixelMask mask;
    };
    std::array<FootprintMemo, 2> m_footprints;
    std::size_t m_nextFootprint = 0;
    PixelMask m_noFootprint;
    CpuRendererOptions m_options;
    // The brick tables of this renderer's recent frames, when the inputs bring no cache: owned
    // state, so renderers never see each other's tables (traceRay is const; the cache locks).
    mutable BrickTableCache m_brickTables;
    // The reference mode's double features of this renderer's last reference frames (same
    // volume, feature settings and parts); freed by its first frame that is not a reference one.
    mutable ReferenceFeatureCache m_referenceFeatures;
};

}  // namespace focal
