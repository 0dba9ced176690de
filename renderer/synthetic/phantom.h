// The built-in procedural abdominal CT phantom and its ground-truth labels, HU.
// METHOD §0 geometry; default 256 x 256 x 60 at 0.7 x 0.7 x 2.5 mm (the paper's liver data).
// Same options, same bytes for any thread count (voxels: + * sqrt only; anatomy: sin/cos of libm).
#pragma once

#include <cstdint>

#include "renderer/core/volume.h"

namespace focal::synthetic {

// Label values in Phantom::labels (int16 volume, same geometry as ct).
enum class PhantomLabel : std::int16_t {
    Air = 0,
    Body = 1,  // fat, muscle, other soft tissue
    Liver = 2,
    Vessel = 3,  // contrast-enhanced vessels (hepatic and portal branches, aorta)
    Tumour = 4,  // hypodense lesions in the liver
    Bone = 5,    // spine and ribs (cortical and cancellous)
    Fat = 6,     // subcutaneous and visceral fat
    Muscle = 7,  // abdominal wall, paraspinal and psoas muscles, intervertebral discs
};
// Every material boundary of the noise-free phantom is a label boundary, except cortical /
// cancellous bone inside Bone: the feature tests (METHOD §8) compare the boundary mask with labels.
// Body (1) is the other soft tissue: kidneys, spleen, bowel, spinal canal.

struct PhantomOptions {
    ivec3 dims{256, 256, 60};
    dvec3 spacingMm{0.7, 0.7, 2.5};
    std::uint32_t seed = 1;
    bool noise = true;  // CT-like noise; off gives the noise-free phantom for feature tests
};

struct Phantom {
    VolumePtr ct;      // int16 HU
    VolumePtr labels;  // int16 PhantomLabel values
};

// The anatomy always fills the box (it is defined relative to the box extents), so any dims and
// spacing work; this keeps the default physical size (179.2 x 179.2 x 150 mm) for other dims.
PhantomOptions phantomOptionsForDims(ivec3 dims, std::uint32_t seed = 1, bool noise = true);

// Throws std::invalid_argument for dims < 1 or non-finite / non-positive spacing.
Phantom makeAbdominalPhantom(const PhantomOptions& options = {});

// Nominal HU of the materials (noise-free interior values), for tests and presets.
struct PhantomHu {
    static constexpr double kAir = -1000.0;
    static constexpr double kFat = -100.0;
    static constexpr double kMuscle = 50.0;
    static constexpr double kLiver = 110.0;  // portal-venous phase
    static constexpr double kSpleen = 120.0;
    static constexpr double kKidney = 160.0;
    static constexpr double kBowel = 40.0;
    static constexpr double kCanal = 15.0;
    static constexpr double kVessel = 200.0;  // portal and hepatic veins, IVC
    static constexpr double kAorta = 230.0;
    static constexpr double kTumour = 30.0;
    static constexpr double kCortical = 700.0;  // vertebral cortex and posterior arch
    static constexpr double kCancellous = 250.0;
    static constexpr double kRib = 550.0;
    static constexpr double kNoiseSigma = 12.0;  // HU, white
};

}  // namespace focal::synthetic
