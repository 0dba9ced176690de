# Google Benchmark scenarios (label: bench; not run by ctest). One executable per area; add yours below.
# Raw output of every run quoted in docs/ goes under docs/bench/.
find_package(benchmark REQUIRED)

add_executable(focal_bench_features feature_bench.cpp)
target_link_libraries(focal_bench_features PRIVATE focal_io focal_renderer benchmark::benchmark_main focal_warnings)
add_executable(focal_bench_phantom_shape phantom_shape_bench.cpp)
target_link_libraries(focal_bench_phantom_shape PRIVATE focal_renderer benchmark::benchmark_main focal_warnings)
add_executable(focal_bench_classification classification_bench.cpp)
target_link_libraries(focal_bench_classification PRIVATE focal_renderer benchmark::benchmark_main focal_warnings)
add_executable(focal_bench_render render_bench.cpp)
target_link_libraries(focal_bench_render PRIVATE focal_io focal_renderer benchmark::benchmark_main focal_warnings)
target_compile_definitions(focal_bench_render PRIVATE FOCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(focal_bench_focal bench_focal.cpp)
target_link_libraries(focal_bench_focal PRIVATE focal_io focal_renderer benchmark::benchmark_main focal_warnings)
add_executable(focal_bench_sampler sampler_bench.cpp)
target_link_libraries(focal_bench_sampler PRIVATE focal_renderer benchmark::benchmark_main focal_warnings)
add_executable(focal_bench_render_service render_service_bench.cpp)
target_link_libraries(focal_bench_render_service PRIVATE focal_app_core benchmark::benchmark_main focal_warnings)
