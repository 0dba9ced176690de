# renderer/gl: GlRenderer, the OpenGL 4.3 compute backend held to the CPU renderer by parity tests,
# and its headless EGL context (METHOD §8 "Backends", docs/GL.md). May include: the renderer
# interface, every stage folder but integrate, eval and synthetic, cpu (its fall-back), and GL
# through libepoxy; never ImGui or GLFW.
# The layering check (scripts/check_layering.sh) fails the build on any other include.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

# The shader is embedded as a string so that the binary needs no data files next to it.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/shaders/raycast.comp.glsl FOCAL_RAYCAST_GLSL)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/shaders/features.comp.glsl FOCAL_FEATURES_GLSL)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/shaders/skip.comp.glsl FOCAL_SKIP_GLSL)
configure_file(shader_source.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/shader_source.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS shaders/raycast.comp.glsl
                                                               shaders/features.comp.glsl
                                                               shaders/skip.comp.glsl)

add_library(focal_renderer_gl STATIC
    gl_context.cpp
    gl_features.cpp
    gl_renderer.cpp
    gl_skip.cpp
    gl_util.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/shader_source.cpp
)
focal_renderer_module(focal_renderer_gl focal_renderer_cpu PkgConfig::EPOXY)
