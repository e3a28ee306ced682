# The `mmca` driver: main.cpp over mmca_commands, the command layer (driver.cpp, one
# cmd_<name>.cpp per subcommand, the shared option, output and plot helpers). Each subcommand
# file registers itself (tools/include/mmca/tools/command.hpp), so a new subcommand is one new
# file. mmca_commands is an OBJECT library so that every registration is linked into each
# executable that uses it: `mmca` and the command-line fuzz target (tests/fuzz).
file(GLOB MMCA_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cmd_*.cpp)
add_library(mmca_commands OBJECT
  src/driver.cpp src/command.cpp ${MMCA_COMMAND_SOURCES}
  src/frontend_options.cpp src/option_checks.cpp src/signals.cpp src/run_plots.cpp src/run_summary.cpp src/run_verification.cpp
  src/door_plot.cpp src/robot_sweep.cpp)
target_include_directories(mmca_commands PUBLIC include)
target_compile_definitions(mmca_commands PRIVATE MMCA_VERSION="${PROJECT_VERSION}")
# `mmca graph` renders SVG in-process with Graphviz (libgvc).
target_link_libraries(mmca_commands PUBLIC
  CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::GVC
  mmca_dsl mmca_ir mmca_compiler mmca_robots mmca_runtime mmca_sim mmca_analysis
  mmca_simulation mmca_plot mmca_report mmca_hardware mmca_lsp)

add_executable(mmca src/main.cpp)
target_link_libraries(mmca PRIVATE mmca_commands)
