# Tests: one gtest executable per area, registered with ctest through gtest_discover_tests.
# Labels: unit (fast, synthetic), data (../shared/data; reported as skipped when absent),
# gui (needs xvfb-run), stress (seeded numeric attack). Every test has a TIMEOUT.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(focal_test_util STATIC test_util.cpp)
target_include_directories(focal_test_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(focal_test_util PUBLIC GTest::gtest PRIVATE focal_warnings)
target_compile_definitions(focal_test_util PRIVATE FOCAL_DEFAULT_DATA_DIR="${FOCAL_DATA_DIR}")

# focal_add_gtest(TARGET LABEL TIMEOUT_S SOURCES... LIBS lib...)
function(focal_add_gtest target label timeout)
    cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
    add_executable(${target} ${ARG_UNPARSED_ARGUMENTS})
    target_link_libraries(${target} PRIVATE focal_test_util GTest::gtest_main focal_warnings ${ARG_LIBS})
    gtest_discover_tests(${target}
        DISCOVERY_TIMEOUT 60
        PROPERTIES LABELS ${label} TIMEOUT ${timeout}
                   SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
                   ENVIRONMENT "FOCAL_DATA_DIR=${FOCAL_DATA_DIR}")
endfunction()

focal_add_gtest(renderer_tests unit 120
    renderer/volume_test.cpp
    renderer/analytic_volumes_test.cpp
    renderer/camera_test.cpp
    renderer/camera_framing_test.cpp
    renderer/transfer_function_test.cpp
    renderer/tf_rendering_fields_test.cpp
    renderer/image_metrics_test.cpp
    renderer/gradient_test.cpp
    renderer/boundary_mask_test.cpp
    renderer/auto_tau_test.cpp
    renderer/feature_volumes_test.cpp
    renderer/brick_grid_test.cpp renderer/chunk_sampler_test.cpp
    renderer/phantom_test.cpp
    renderer/focal_shape_test.cpp
    LIBS focal_renderer)
focal_add_gtest(render_tests unit 300 renderer/compositing_test.cpp renderer/ray_lattice_test.cpp renderer/modes_test.cpp renderer/cpu_renderer_test.cpp renderer/skipping_test.cpp renderer/renderer_isolation_test.cpp renderer/cell_compositor_test.cpp renderer/run_visitor_test.cpp renderer/reference_features_test.cpp LIBS focal_renderer)
focal_add_gtest(golden_tests unit 300 renderer/golden_test.cpp LIBS focal_io focal_renderer)
target_compile_definitions(golden_tests PRIVATE FOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
focal_add_gtest(paper_figure_tests unit 300 renderer/paper_figures_test.cpp renderer/focal_objects_test.cpp LIBS focal_app_core)
target_compile_definitions(paper_figure_tests PRIVATE FOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Float vs double (METHOD §4): the phantom (unit) and the liver CT presets (data, skipped
# without it).
focal_add_gtest(precision_tests unit 300 renderer/precision_test.cpp LIBS focal_app_core)
target_compile_definitions(precision_tests PRIVATE FOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
focal_add_gtest(precision_data_tests data 600 renderer/precision_test.cpp LIBS focal_app_core)
target_compile_definitions(precision_data_tests PRIVATE FOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FOCAL_PRECISION_DATA=1)
if(FOCAL_SANITIZE)
    # The sanitizers look for memory and UB errors, which 128^2 reaches on the same paths: at
    # 256^2 this one test took 113 s of the ASan pass's 196 s on 2 cores (Release: 32 s).
    target_compile_definitions(precision_data_tests PRIVATE FOCAL_PRECISION_DEFAULT_SIZE=128)
endif()
if(FOCAL_BUILD_GL)
    # GL backend against the CPU renderer, headless through EGL (llvmpipe here; label gl).
    focal_add_gtest(gl_tests gl 600 renderer/gl_parity_test.cpp LIBS focal_renderer focal_renderer_gl)
    focal_add_gtest(gl_feature_tests gl 600 renderer/gl_features_test.cpp LIBS focal_io focal_renderer focal_renderer_gl)
    if(FOCAL_SANITIZE)
        # The sanitizer pass on 24 of the liver CT's 119 slices (the whole CT took 93 s of it).
        target_compile_definitions(gl_feature_tests PRIVATE FOCAL_GL_FEATURES_SLAB=24)
    endif()
    focal_add_gtest(render_service_gl_tests gl 300 app/render_service_gl_test.cpp LIBS focal_app_core focal_renderer_gl)
    # `focal render --backend gl` with GL made to fail: the message, and the CPU's image bit for bit.
    add_test(NAME gl_cli_forced_failure_falls_back COMMAND sh -c "d=$(mktemp -d) && $<TARGET_FILE:focal> render phantom:48x48x24 --preset ${PROJECT_SOURCE_DIR}/presets/liver-dvr.json --size 40x40 --backend cpu --float $d/cpu.pfm --stats $d/cpu.json && FOCAL_GL_FAIL=context $<TARGET_FILE:focal> render phantom:48x48x24 --preset ${PROJECT_SOURCE_DIR}/presets/liver-dvr.json --size 40x40 --backend gl --float $d/gl.pfm --stats $d/gl.json 2>$d/err && grep -q 'FOCAL_GL_FAIL=context; rendering on the CPU' $d/err && cmp $d/cpu.pfm $d/gl.pfm && grep -q '\"backend\": \"cpu\"' $d/gl.json && rm -rf $d")
    add_test(NAME gl_cli_backend_gl_reports_gl COMMAND sh -c "d=$(mktemp -d) && $<TARGET_FILE:focal> render phantom:48x48x24 --preset ${PROJECT_SOURCE_DIR}/presets/liver-dvr.json --size 40x40 --backend gl --stats $d/gl.json && grep -q '\"backend\": \"gl\"' $d/gl.json && grep -q '\"gl_renderer\": \"[^\"]' $d/gl.json && rm -rf $d")
    # `focal render --backend gl` builds the features on the GPU for a mode that reads the gradient.
    add_test(NAME gl_cli_gpu_features_reported COMMAND sh -c "d=$(mktemp -d) && $<TARGET_FILE:focal> render phantom:48x48x24 --preset ${PROJECT_SOURCE_DIR}/presets/liver-boundary.json --size 32x32 --backend gl --stats $d/gl.json && grep -q '\"gpu_features\": {\"gradient_ms\": [0-9]' $d/gl.json && grep -q '\"backend\": \"gl\"' $d/gl.json && rm -rf $d")
    set_tests_properties(gl_cli_forced_failure_falls_back gl_cli_backend_gl_reports_gl gl_cli_gpu_features_reported PROPERTIES LABELS gl TIMEOUT 300)
endif()
add_subdirectory(io)
if(FOCAL_BUILD_BENCH)
    add_subdirectory(bench)
endif()
focal_add_gtest(data_tests data 300 data/real_data_load_test.cpp data/features_data_test.cpp data/auto_tau_data_test.cpp data/reader_warnings_data_test.cpp LIBS focal_io)
focal_add_gtest(app_tests unit 120 app/slice_mapping_test.cpp app/orbit_controller_test.cpp app/undo_script_test.cpp app/app_state_test.cpp app/focal_overlay_test.cpp app/session_test.cpp app/tf_edit_test.cpp app/settings_store_test.cpp app/focal_handles_test.cpp app/preset_lookup_test.cpp app/measurement_test.cpp LIBS focal_app_core focal_cli)
# Autosave: forks writers and kills them mid-save (its own executable: no other test's threads).
focal_add_gtest(autosave_tests unit 300 app/autosave_test.cpp LIBS focal_app_core)
focal_add_gtest(compare_tests unit 120 app/compare_command_test.cpp LIBS focal_cli)
focal_add_gtest(bench_tests unit 120 app/bench_convergence_test.cpp LIBS focal_cli)
focal_add_gtest(stress_tests stress 600 app/stress_test.cpp LIBS focal_cli)
target_compile_definitions(stress_tests PRIVATE FOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME stress_cli_count300 COMMAND sh -c "d=$(mktemp -d) && $<TARGET_FILE:focal> stress --seed 1 --count 300 --size 32 --out $d/f && rm -rf $d")
add_test(NAME stress_cli_inject_nan_replay COMMAND sh -c "d=$(mktemp -d) && ( $<TARGET_FILE:focal> stress --seed 1 --count 3 --size 16 --inject-nan --out $d/f >$d/a 2>&1 || test $? -eq 3 ) && grep -q 'fails again' $d/a && ( $<TARGET_FILE:focal> stress --replay $d/f >$d/b 2>&1 || test $? -eq 3 ) && grep -q 'replayed 1 reproducer(s), 1 fail' $d/b && rm -rf $d")
set_tests_properties(stress_cli_count300 stress_cli_inject_nan_replay PROPERTIES LABELS stress TIMEOUT 900)
if(FOCAL_BUILD_GUI)  # scripted workbench runs in a real window under xvfb-run (label gui)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
    add_executable(gui_tests app/gui_script_test.cpp)
    target_link_libraries(gui_tests PRIVATE focal_test_util GTest::gtest_main PkgConfig::STB focal_warnings)
    target_compile_definitions(gui_tests PRIVATE FOCAL_BINARY="$<TARGET_FILE:focal>")
    add_dependencies(gui_tests focal)
    add_test(NAME gui_script COMMAND gui_tests)
    # RUN_SERIAL: the render thread runs at nice 10 and starves when other tests load the CPU.
    set_tests_properties(gui_script PROPERTIES LABELS gui TIMEOUT 300 RESOURCE_LOCK xvfb RUN_SERIAL TRUE)
    add_executable(gui_session_tests app/gui_session_test.cpp)
    target_link_libraries(gui_session_tests PRIVATE focal_test_util focal_io GTest::gtest_main PkgConfig::STB focal_warnings)
    target_compile_definitions(gui_session_tests PRIVATE FOCAL_BINARY="$<TARGET_FILE:focal>" FOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(gui_session_tests focal)
    add_test(NAME gui_session COMMAND gui_session_tests)
    set_tests_properties(gui_session PROPERTIES LABELS gui TIMEOUT 400 RESOURCE_LOCK xvfb RUN_SERIAL TRUE)
endif()
# Install into a temporary prefix and run the installed focal by preset name; with dpkg-deb, the
# Debian package and its Depends (label package; the Release pass of ./test.sh runs them).
add_test(NAME package_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/install_test.sh
         ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} $<BOOL:${FOCAL_BUILD_GUI}>)
set_tests_properties(package_install PROPERTIES LABELS package TIMEOUT 300 RESOURCE_LOCK focal_install)
find_program(FOCAL_DPKG_DEB dpkg-deb)
if(FOCAL_DPKG_DEB)
    add_test(NAME package_deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/deb_test.sh
             ${CMAKE_CPACK_COMMAND} ${PROJECT_BINARY_DIR} $<BOOL:${FOCAL_BUILD_GUI}> $<BOOL:${FOCAL_BUILD_GL}>)
    set_tests_properties(package_deb PROPERTIES LABELS package TIMEOUT 300 RESOURCE_LOCK focal_install)
endif()
focal_add_gtest(recast_tests unit 300 renderer/incremental_recast_test.cpp renderer/focal_outline_test.cpp renderer/segment_units_test.cpp renderer/unit_store_test.cpp renderer/block_merge_test.cpp renderer/block_run_test.cpp LIBS focal_renderer)
focal_add_gtest(change_set_tests unit 300 app/change_set_test.cpp LIBS focal_app_core)
focal_add_gtest(render_cancel_tests unit 300 renderer/render_cancel_test.cpp LIBS focal_renderer)
focal_add_gtest(render_service_tests unit 300 app/render_service_test.cpp app/adaptive_quality_test.cpp LIBS focal_app_core)
