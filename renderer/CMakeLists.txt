# focal_renderer: math, data, sampling, integration, threading. GLM + TBB + the standard library
# only (no ImGui, GL, ITK, JSON or file IO): a target that does not link them cannot include them.
add_library(focal_renderer STATIC
    check.cpp
    volume.cpp
    synthetic/phantom.cpp
    synthetic/analytic_volumes.cpp
    camera.cpp
    focal_shape.cpp
    focal_footprint.cpp
    transfer_function.cpp
    image.cpp
    image_metrics.cpp
    gradient.cpp
    smoothing.cpp
    boundary_mask.cpp
    feature_volumes.cpp
    brick_grid.cpp
    slice_sampler.cpp
    render_settings.cpp segments.cpp context_cache.cpp cpu_renderer.cpp modes/modes.cpp modes/dvr.cpp modes/boundary.cpp modes/dmip.cpp modes/iso.cpp modes/mip.cpp modes/debug.cpp simd/chunk_sampler.cpp
)
target_include_directories(focal_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(focal_renderer PUBLIC glm::glm TBB::tbb PRIVATE focal_warnings_numeric)
# No FMA contraction: the SIMD lanes and the scalar code must round the same way (bit for bit).
target_compile_options(focal_renderer PRIVATE -ffp-contract=off)
# GLM: radians everywhere, and no implicit experimental extensions beyond those we name.
target_compile_definitions(focal_renderer PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
