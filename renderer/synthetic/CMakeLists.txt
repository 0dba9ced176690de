# renderer/synthetic: Procedural volumes: analytic test fields and the abdominal CT phantom. May
# include: core. The layering check (scripts/check_layering.sh) fails the build on any other
# include.
add_library(focal_renderer_synthetic STATIC
    analytic_volumes.cpp
    phantom.cpp
)
focal_renderer_module(focal_renderer_synthetic focal_renderer_core)
