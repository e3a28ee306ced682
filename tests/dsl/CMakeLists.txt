# dsl_tests: source manager, lexer, parser and the diagnostics engine with its renderers.
mmca_add_test_suite(dsl_tests
  SOURCES
    test_source_manager.cpp
    test_lexer.cpp
    test_parser.cpp
    test_diagnostics.cpp
  LIBS mmca::dsl)
