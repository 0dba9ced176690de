# renderer/classify: Classification and per-cell optics: transfer functions, objects, LUTs, step
# correction, silhouette and headlight shading (METHOD §3-§4). May include: core. The layering check
# (scripts/check_layering.sh) fails the build on any other include.
add_library(focal_renderer_classify STATIC
    transfer_function.cpp
)
focal_renderer_module(focal_renderer_classify focal_renderer_core)
