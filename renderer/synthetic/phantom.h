// The built-in procedural abdominal CT phantom and its ground-truth label volume (issue 2, item 7).
// Deterministic for a seed: same options, same bytes, on every machine and thread count.
// Default 256 x 256 x 60 at 0.7 x 0.7 x 2.5 mm, values in HU, like the paper's liver data.
#pragma once

#include <cstdint>

#include "renderer/volume.h"

namespace focal::synthetic {

// Label values in Phantom::labels (int16 volume, same geometry as ct).
enum class PhantomLabel : std::int16_t {
    Air = 0,
    Body = 1,  // fat, muscle, other soft tissue
    Liver = 2,
    Vessel = 3,  // contrast-enhanced vessels (hepatic and portal branches, aorta)
    Tumour = 4,  // hypodense lesions in the liver
    Bone = 5,    // spine and ribs
};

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

Phantom makeAbdominalPhantom(const PhantomOptions& options = {});

}  // namespace focal::synthetic
