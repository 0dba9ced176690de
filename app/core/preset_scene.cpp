// PresetScene (see the header): the one place where a frame is assembled from a preset, so
// `focal render`, `focal compare` and the workbench's A/B view render the same scene the same way.
// METHOD §7: the feature request comes from requiredFeatures(settings).
#include "app/core/preset_scene.h"

#include <chrono>

namespace focal::app {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PresetScene::PresetScene(const io::Preset& preset, const VolumePtr& volume, const Volume* labels,
                         int width, int height, const ProgressCallback& progress,
                         FeatureCache* features)
    : m_camera(io::resolveCamera(preset, *volume,
                                 static_cast<double>(width) / static_cast<double>(height))),
      m_contextLut(preset.contextTf),
      m_focalLut(preset.focalTf) {
    const RenderSettings& s = preset.settings;
    const auto tFeat = std::chrono::steady_clock::now();
    const FeatureRequest req = requiredFeatures(s);
    if (req.mask || req.gradient || s.debug == DebugView::GradientMagnitude || s.skip.bricks) {
        m_features = features != nullptr
                         ? features->get(volume, preset.features, req, progress)
                         : FeatureVolumes::build(volume, preset.features, req, progress);
    }
    m_featuresMs = msSince(tFeat);
    const auto tBricks = std::chrono::steady_clock::now();
    if (s.skip.bricks) {
        m_bricks = BrickGrid::build(*volume, m_features.get(), s.skip.brickSize);
    }
    m_bricksMs = msSince(tBricks);
    m_shape = io::resolveFocalShape(preset, *volume);
    m_inputs.volume = volume.get();
    m_inputs.camera = &m_camera;
    m_inputs.features = m_features.get();
    m_inputs.bricks = m_bricks.empty() ? nullptr : &m_bricks;
    m_inputs.contextTf = &preset.contextTf;
    m_inputs.focalTf = &preset.focalTf;
    m_inputs.contextLut = &m_contextLut;
    m_inputs.focalLut = &m_focalLut;
    m_inputs.labels = labels;
    m_inputs.focalShape = m_shape ? &*m_shape : nullptr;
}

}  // namespace focal::app
