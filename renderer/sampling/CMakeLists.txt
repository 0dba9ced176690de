# renderer/sampling: Sampling the field along rays and on slices: the per-ray lattice, the SIMD
# chunk sampler and display slices (METHOD §0-§1, §3). May include: core, classify. The layering
# check (scripts/check_layering.sh) fails the build on any other include.
add_library(focal_renderer_sampling STATIC
    chunk_sampler.cpp
    slice_sampler.cpp
)
focal_renderer_module(focal_renderer_sampling focal_renderer_core focal_renderer_classify)
