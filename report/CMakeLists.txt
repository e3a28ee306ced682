# mmca::report — the automaton graph (Graphviz), the self-contained HTML page of `mmca report`,
# and the live view of `mmca run --monitor`.
file(GLOB MMCA_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mmca_report ${MMCA_REPORT_SOURCES})
add_library(mmca::report ALIAS mmca_report)
target_include_directories(mmca_report PUBLIC include)
target_link_libraries(mmca_report PUBLIC mmca_plot mmca_ir mmca_dsl nlohmann_json::nlohmann_json
                                  PRIVATE PkgConfig::GVC)
# The live view needs the engine's access functions and Boost.Beast (header-only, Boost 1.74).
target_link_libraries(mmca_report PUBLIC mmca_runtime PRIVATE Boost::headers)
find_package(Threads REQUIRED)
target_link_libraries(mmca_report PRIVATE Threads::Threads)
