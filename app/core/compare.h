// The comparison behind `focal compare` and the workbench's A/B view: render a preset on a volume
// as `focal render` does, and compare two images (METHOD §4 metrics: RMSE, max |error|, PSNR, SSIM
// over covered pixels) with the signed and the viewable difference.
#pragma once

#include "io/preset_io.h"
#include "renderer/core/frame_stats.h"
#include "renderer/core/image.h"
#include "renderer/core/progress.h"
#include "renderer/core/volume.h"
#include "renderer/eval/image_metrics.h"
#include "renderer/features/feature_volumes.h"

namespace focal::app {

struct RenderedPreset {
    Image image;
    double medianMs = 0.0;  // median render() time of `repeat` frames
    FrameStats stats;       // of the last frame
};

// `preset` on `volume` at width x height through PresetScene + CpuRenderer (`focal render`);
// `features` as PresetScene takes it.
RenderedPreset renderPresetImage(const io::Preset& preset, const VolumePtr& volume,
                                 const Volume* labels, int width, int height, int repeat = 1,
                                 const ProgressCallback& progress = {},
                                 FeatureCache* features = nullptr);

struct Comparison {
    ImageMetrics metrics;
    Image signedDiff;  // a - b per channel
    Image visual;      // differenceVisual(a, b, gain)
};
// Throws std::invalid_argument when the sizes differ.
Comparison compareRenders(const Image& a, const Image& b, float gain);

}  // namespace focal::app
