# renderer/cache: The context / focal block cache kept between frames (METHOD §6-§7). May include:
# core, classify. The layering check (scripts/check_layering.sh) fails the build on any other
# include.
add_library(focal_renderer_cache STATIC
    context_cache.cpp
)
focal_renderer_module(focal_renderer_cache focal_renderer_core focal_renderer_classify)
