# renderer/features: Feature extraction: smoothing, gradient operators, the NMS boundary mask,
# feature volumes and the brick grid (METHOD §2, §7). May include: core, TBB. The layering check
# (scripts/check_layering.sh) fails the build on any other include.
add_library(focal_renderer_features STATIC
    smoothing.cpp
    gradient.cpp
    boundary_mask.cpp
    feature_volumes.cpp
    brick_grid.cpp
    reference_features.cpp
    noise_estimate.cpp
)
focal_renderer_module(focal_renderer_features focal_renderer_core)
