# The `mmca` driver: main.cpp plus one cmd_<name>.cpp per subcommand. Each subcommand file
# registers itself (tools/include/mmca/tools/command.hpp), so a new subcommand is one new file.
file(GLOB MMCA_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cmd_*.cpp)
add_executable(mmca src/main.cpp src/command.cpp ${MMCA_COMMAND_SOURCES})
target_include_directories(mmca PRIVATE include)
target_compile_definitions(mmca PRIVATE MMCA_VERSION="${PROJECT_VERSION}")
target_link_libraries(mmca PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(dep mmca_dsl mmca_ir mmca_compiler mmca_robots mmca_runtime mmca_sim mmca_analysis
            mmca_simulation mmca_plot mmca_report mmca_hardware)
  if(TARGET ${dep})
    target_link_libraries(mmca PRIVATE ${dep})
  endif()
endforeach()
# Shared front-end driver helpers (format option, diagnostics printing) used by several commands;
# `mmca graph` renders SVG in-process with Graphviz.
target_sources(mmca PRIVATE src/frontend_options.cpp src/signals.cpp src/run_plots.cpp src/door_plot.cpp
  src/robot_sweep.cpp)
target_link_libraries(mmca PRIVATE PkgConfig::GVC)
