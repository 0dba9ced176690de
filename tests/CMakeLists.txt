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
    LIBS focal_renderer)
