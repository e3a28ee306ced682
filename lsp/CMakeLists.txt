# mmca::lsp — the language server behind `mmca lsp`: JSON-RPC 2.0 over stdio (LSP 3.17), with
# diagnostics from the compiler, hover, go to definition, completion and document symbols.
file(GLOB MMCA_LSP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mmca_lsp ${MMCA_LSP_SOURCES})
add_library(mmca::lsp ALIAS mmca_lsp)
target_include_directories(mmca_lsp PUBLIC include)
target_link_libraries(mmca_lsp PUBLIC mmca_compiler nlohmann_json::nlohmann_json)
