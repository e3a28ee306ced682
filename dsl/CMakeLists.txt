# mmca::dsl — the front end: source manager, tokens, lexer, parser, AST and the diagnostics
# engine with its text, JSON and SARIF renderers. nlohmann-json is public: Diagnostic::extra.
# mmca_ir only for limits.hpp: the parser and the IR reader share one nesting limit.
file(GLOB MMCA_DSL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mmca_dsl ${MMCA_DSL_SOURCES})
add_library(mmca::dsl ALIAS mmca_dsl)
target_include_directories(mmca_dsl PUBLIC include)
target_link_libraries(mmca_dsl PUBLIC nlohmann_json::nlohmann_json PRIVATE mmca_ir)  # limits.hpp
