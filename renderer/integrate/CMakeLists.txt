# renderer/integrate: Per-mode integrators: the segment walk with skipping and compositing for
# boundary, dmip, iso, dvr, mip and the debug views (METHOD §4-§7). May include: core, features,
# classify, focal, sampling, cache. The layering check (scripts/check_layering.sh) fails the build
# on any other include.
add_library(focal_renderer_integrate STATIC
    modes.cpp
    dvr.cpp
    boundary.cpp
    dmip.cpp
    iso.cpp
    mip.cpp
    debug.cpp
)
focal_renderer_module(focal_renderer_integrate focal_renderer_core focal_renderer_features
                      focal_renderer_classify focal_renderer_focal focal_renderer_sampling
                      focal_renderer_cache)
