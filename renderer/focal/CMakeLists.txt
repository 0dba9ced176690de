# renderer/focal: The focal region: shapes and their exact ray intervals, the footprint, framing and
# the per-ray segments with the front treatment (METHOD §6). May include: core. The layering check
# (scripts/check_layering.sh) fails the build on any other include.
add_library(focal_renderer_focal STATIC
    focal_shape.cpp
    focal_footprint.cpp
    focal_framing.cpp
    segments.cpp
)
focal_renderer_module(focal_renderer_focal focal_renderer_core)
