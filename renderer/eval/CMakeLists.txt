# renderer/eval: Image metrics against a reference (METHOD §4). May include: core.
# The layering check (scripts/check_layering.sh) fails the build on any other include.
add_library(focal_renderer_eval STATIC
    image_metrics.cpp
)
focal_renderer_module(focal_renderer_eval focal_renderer_core)
