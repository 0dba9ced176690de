// PresetScene: everything one preset needs to be rendered on one volume — features and bricks as
// the settings require (METHOD §7: nothing the modes do not read), camera and focal shape resolved
// relative to the volume centre, TF LUTs — and the RenderInputs that point into it.
#pragma once

#include <optional>

#include "io/preset_io.h"
#include "renderer/classify/transfer_function.h"
#include "renderer/core/camera.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/focal/focal_shape.h"
#include "renderer/render_inputs.h"
#include "renderer/renderer.h"

namespace focal::app {

class PresetScene {
public:
    // `preset` and `volume` (and `labels`, may be null) must outlive the scene; RenderInputs point
    // into them. Progress of the feature build goes to `progress`. With `features` (may be null)
    // the parts come from that cache (the workbench's A/B view shares its render service's); the
    // bytes are the same either way.
    PresetScene(const io::Preset& preset, const VolumePtr& volume, const Volume* labels, int width,
                int height, const ProgressCallback& progress = {},
                FeatureCache* features = nullptr);
    PresetScene(const PresetScene&) = delete;
    PresetScene& operator=(const PresetScene&) = delete;

    const RenderInputs& inputs() const { return m_inputs; }
    double featuresMs() const { return m_featuresMs; }
    double bricksMs() const { return m_bricksMs; }

private:
    FeatureVolumesPtr m_features;
    BrickGrid m_bricks;
    Camera m_camera;
    std::optional<FocalShape> m_shape;
    TfLut m_contextLut;
    TfLut m_focalLut;
    RenderInputs m_inputs;
    double m_featuresMs = 0.0;
    double m_bricksMs = 0.0;
};

}  // namespace focal::app

namespace focal::cli {
// `focal render` and `focal compare` assemble their frames with it too, and name it unqualified.
using app::PresetScene;
}  // namespace focal::cli
