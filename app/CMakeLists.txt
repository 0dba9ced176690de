# The `focal` executable: no subcommand opens the workbench (ImGui + GLFW + OpenGL);
# info | convert | features | render | bench | stress | compare run headless.
# focal_cli holds the headless subcommands (testable without a window); the GUI is the only code here
# that includes ImGui, GLFW or OpenGL.
find_package(CLI11 REQUIRED)

add_library(focal_cli STATIC
    cli/cli_common.cpp
    cli/info_command.cpp
    cli/convert_command.cpp
)
target_include_directories(focal_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(focal_cli PUBLIC focal_io focal_renderer CLI11::CLI11 PRIVATE focal_warnings)

add_executable(focal main.cpp)
target_link_libraries(focal PRIVATE focal_cli focal_warnings)
