// renderPresetImage / compareRenders (see the header): the one implementation `focal compare` and
// the workbench A/B view share, so their RMSE and max error are the same numbers.
// METHOD §4; ms = median of render() alone (features and bricks are built once, outside it).
#include "app/core/compare.h"

#include <algorithm>
#include <vector>

#include "app/core/preset_scene.h"
#include "renderer/cpu/cpu_renderer.h"

namespace focal::app {

RenderedPreset renderPresetImage(const io::Preset& preset, const VolumePtr& volume,
                                 const Volume* labels, int width, int height, int repeat,
                                 const ProgressCallback& progress, FeatureCache* features) {
    const PresetScene scene(preset, volume, labels, width, height, progress, features);
    CpuRenderer renderer;
    RenderedPreset r;
    r.image = Image(width, height);
    RenderSettings settings = preset.settings;
    std::vector<double> ms;
    for (int i = 0; i < std::max(1, repeat); ++i) {
        renderer.render(scene.inputs(), settings, r.image, r.stats);
        ms.push_back(r.stats.frameMs);
    }
    std::sort(ms.begin(), ms.end());
    r.medianMs = ms[ms.size() / 2];
    return r;
}

Comparison compareRenders(const Image& a, const Image& b, float gain) {
    Comparison c;
    c.metrics = compareImages(a, b);
    c.signedDiff = signedDifference(a, b);
    c.visual = differenceVisual(a, b, gain);
    return c;
}

}  // namespace focal::app
