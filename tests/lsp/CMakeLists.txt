# lsp_tests: the wire helpers (framing, URIs, UTF-16 positions) against hand-computed values,
# scripted sessions with the server (diagnostics at the CLI's locations, hover, definition,
# completion, document symbols, dependents re-checked), and `mmca lsp` over real stdio.
if(NOT TARGET mmca_lsp)
  return()
endif()
mmca_add_test_suite(lsp_tests
  SOURCES test_protocol.cpp test_session.cpp test_stdio.cpp
  LIBS mmca::lsp)
add_dependencies(lsp_tests mmca)
# The TextMate grammar (editors/vscode) on every shipped spec, in Python's unittest.
add_test(NAME lsp:grammar COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_grammar.py
                                  ${PROJECT_SOURCE_DIR})
