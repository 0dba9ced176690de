# renderer/cpu: CpuRenderer, the reference and fall-back backend: tiles over TBB, the reference
# mode, the incremental recast (METHOD §1, §4, §7-§8). May include: the renderer interface and
# every stage folder but eval and synthetic.
# The layering check (scripts/check_layering.sh) fails the build on any other include.
add_library(focal_renderer_cpu STATIC
    cpu_renderer.cpp
)
focal_renderer_module(focal_renderer_cpu focal_renderer_api focal_renderer_integrate)
