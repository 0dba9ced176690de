# focal_renderer: one static library per stage folder, linked in the direction the layering allows
# (docs/DEVELOPING.md draws it). The standard library, GLM and TBB only; no ImGui, GLFW, ITK, JSON
# or file IO anywhere here, and GL only in gl/. `focal_renderer` is the whole CPU renderer.

# focal_renderer_module(TARGET DEPS...): repo-rooted includes, the numeric warning set, no FMA
# contraction (the SIMD lanes and the scalar code must round the same way, bit for bit), and the
# folders it may use linked PUBLIC so that its users see the same headers.
function(focal_renderer_module target)
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} PUBLIC ${ARGN} PRIVATE focal_warnings_numeric)
    target_compile_options(${target} PRIVATE -ffp-contract=off)
    # GLM: radians everywhere, and no implicit experimental extensions beyond those we name.
    target_compile_definitions(${target} PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
    add_dependencies(${target} focal_check_layering)
endfunction()

# Every #include of a renderer folder must be one its CMakeLists.txt names (and nothing outside
# the renderer's allowed libraries): checked before any renderer object compiles.
add_custom_target(focal_check_layering ALL
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_layering.sh ${PROJECT_SOURCE_DIR}
    COMMENT "Checking the include layering of renderer/, io/ and app/")

add_subdirectory(core)
add_subdirectory(features)
add_subdirectory(classify)
add_subdirectory(focal)
add_subdirectory(sampling)
add_subdirectory(cache)
add_subdirectory(integrate)
add_subdirectory(eval)
add_subdirectory(synthetic)

# The backend interface every renderer implements (renderer.h, render_inputs.h) and the brick
# tables a caller may keep between frames (brick_tables.h).
add_library(focal_renderer_api STATIC renderer.cpp brick_tables.cpp)
focal_renderer_module(focal_renderer_api focal_renderer_core focal_renderer_features
                      focal_renderer_classify focal_renderer_focal focal_renderer_cache)

add_subdirectory(cpu)
if(FOCAL_BUILD_GL)
    add_subdirectory(gl)
endif()

add_library(focal_renderer INTERFACE)
target_link_libraries(focal_renderer INTERFACE focal_renderer_cpu focal_renderer_eval
                      focal_renderer_synthetic focal_renderer_sampling)
