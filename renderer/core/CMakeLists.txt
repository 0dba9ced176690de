# renderer/core: volume, camera, image, settings, hashing and the small math every stage shares
# (METHOD §0-§1).
# May include: the standard library, GLM and TBB only.
# The layering check (scripts/check_layering.sh) fails the build on any other include.
add_library(focal_renderer_core STATIC
    check.cpp
    volume.cpp
    image.cpp
    camera.cpp
    render_settings.cpp
)
focal_renderer_module(focal_renderer_core glm::glm TBB::tbb)
