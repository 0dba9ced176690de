# The `focal` executable: no subcommand opens the workbench (ImGui + GLFW + OpenGL);
# info | convert | features | render | bench | stress | compare run headless.
# focal_cli holds the headless subcommands (testable without a window); the GUI is the only code here
# that includes ImGui, GLFW or OpenGL.
find_package(CLI11 REQUIRED)

add_library(focal_cli STATIC
    cli/cli_common.cpp
    cli/commands.cpp
    cli/info_command.cpp
    cli/features_command.cpp
    cli/convert_command.cpp
    cli/render_command.cpp
    cli/compare_command.cpp
    cli/stress_scenes.cpp
    cli/stress_command.cpp
    cli/bench_report.cpp
    cli/bench_command.cpp
    cli/backend.cpp
)
target_include_directories(focal_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(focal_cli PUBLIC focal_app_core focal_io focal_renderer CLI11::CLI11 PRIVATE focal_warnings)
if(FOCAL_BUILD_GL)
    target_link_libraries(focal_cli PUBLIC focal_renderer_gl)
    target_compile_definitions(focal_cli PRIVATE FOCAL_HAVE_GL)
endif()

# focal_app_core: the workbench's testable logic (AppState, undo, camera controller, slice <-> world,
# scripts, background loading) and what it shares with the headless commands (PresetScene, the A/B
# comparison, the phantom's labels); no ImGui, GL or CLI11. focal_cli builds on it; app/core and
# app/gui never include app/cli (scripts/check_layering.sh). focal_gui: the ImGui/GLFW/GL workbench.
add_library(focal_app_core STATIC
    core/app_state.cpp
    core/orbit_controller.cpp
    core/slice_view_math.cpp
    core/script.cpp
    core/settings_keys.cpp
    core/load_task.cpp
    core/render_service.cpp
    core/adaptive_quality.cpp
    core/gl_self_test.cpp
    core/change_set.cpp
    core/slice_overlay.cpp
    core/session.cpp
    core/autosave.cpp
    core/tf_edit.cpp
    core/settings_store.cpp
    core/ui_scale.cpp
    core/preset_scene.cpp
    core/compare.cpp
    core/preset_lookup.cpp
    core/measurement.cpp
)
target_include_directories(focal_app_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(focal_app_core PUBLIC focal_io focal_renderer PRIVATE focal_warnings)
if(FOCAL_BUILD_GL)
    target_link_libraries(focal_app_core PUBLIC focal_renderer_gl)
    target_compile_definitions(focal_app_core PRIVATE FOCAL_HAVE_GL)
endif()
target_compile_definitions(focal_app_core PRIVATE FOCAL_VERSION="${PROJECT_VERSION}")
# Presets by name: the installed ones relative to the installed executable (so a moved prefix still
# finds them), and the source tree's for an executable inside this build tree.
file(RELATIVE_PATH FOCAL_PRESETS_FROM_BINDIR "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/focal/presets")
set_source_files_properties(core/preset_lookup.cpp PROPERTIES COMPILE_DEFINITIONS
    "FOCAL_PRESETS_FROM_BINDIR=\"${FOCAL_PRESETS_FROM_BINDIR}\";FOCAL_BUILD_DIR=\"${PROJECT_BINARY_DIR}\";FOCAL_SOURCE_PRESET_DIR=\"${PROJECT_SOURCE_DIR}/presets\"")

if(FOCAL_BUILD_GUI)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
    pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
    pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
    find_package(glfw3 3.3 REQUIRED)
    add_library(focal_gui STATIC
        gui/workbench.cpp
        gui/workbench_state.cpp
        gui/workbench_loading.cpp
        gui/workbench_script.cpp
        gui/workbench_render.cpp
        gui/workbench_export.cpp
        gui/workbench_capture.cpp
        gui/workbench_autosave.cpp
        gui/workbench_layout.cpp
        gui/ab_window.cpp
        gui/shortcuts.cpp
        gui/ui_style.cpp
        gui/gl_texture.cpp
        gui/screenshot.cpp
        gui/imgui_helpers.cpp
        gui/slice_view.cpp
        gui/viewport.cpp
        gui/data_panel.cpp
        gui/slice_panel.cpp
        gui/view_panel.cpp
        gui/scene_panels.cpp
        gui/session_panels.cpp
        gui/measurement_panel.cpp
        gui/tf_editor.cpp
    )
    target_link_libraries(focal_gui
        PUBLIC focal_app_core
        PRIVATE PkgConfig::IMGUI PkgConfig::EPOXY PkgConfig::STB glfw ${CMAKE_DL_LIBS} focal_warnings)
endif()

add_executable(focal main.cpp)
install(TARGETS focal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_link_libraries(focal PRIVATE focal_cli focal_warnings)
if(FOCAL_BUILD_GUI)
    target_link_libraries(focal PRIVATE focal_gui)
    target_compile_definitions(focal PRIVATE FOCAL_HAVE_GUI=1)
endif()
