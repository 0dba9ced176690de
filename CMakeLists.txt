# Focal: focal region-based volume rendering workbench.
# Top level: options, the warnings and sanitizer interface targets, and the three libraries
# (renderer -> io -> app) plus tests. See docs/ARCHITECTURE.md.
cmake_minimum_required(VERSION 3.16)
project(focal VERSION 0.1.0 LANGUAGES C CXX)  # C is required by ITK's HDF5 check

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FOCAL_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(FOCAL_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(FOCAL_BUILD_TESTS "Build the tests" ON)
option(FOCAL_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(FOCAL_BUILD_GUI "Build the ImGui/GLFW workbench" ON)
option(FOCAL_BUILD_GL "Build the OpenGL backend (renderer/gl, EGL through libepoxy)" ON)
set(FOCAL_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real CT volumes used by the data tests (skipped when absent)")

# Warnings for our own code only: third-party headers come in as SYSTEM includes.
add_library(focal_warnings INTERFACE)
target_compile_options(focal_warnings INTERFACE
    -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wimplicit-fallthrough $<$<BOOL:${FOCAL_WERROR}>:-Werror>)
# Numeric code is where silent narrowing bites.
add_library(focal_warnings_numeric INTERFACE)
target_link_libraries(focal_warnings_numeric INTERFACE focal_warnings)
target_compile_options(focal_warnings_numeric INTERFACE -Wconversion -Wsign-conversion)

if(FOCAL_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)  # install layout (app/ and packaging/)
find_package(glm REQUIRED)
find_package(TBB REQUIRED)

add_subdirectory(renderer)
add_subdirectory(io)
add_subdirectory(app)
add_subdirectory(packaging)

if(FOCAL_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
