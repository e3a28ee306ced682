# compiler_tests: golden diagnostic samples (golden/*.mmca), semantic unit tests, lowering of the
# door sample, library lookup, and end-to-end tests of `mmca check | compile | graph`.
mmca_add_test_suite(compiler_tests
  SOURCES
    test_golden.cpp
    test_sema.cpp
    test_lookup.cpp
    test_e2e.cpp
    test_hardening.cpp
  LIBS mmca::compiler mmca::ir)
target_include_directories(compiler_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(TARGET mmca)
  add_dependencies(compiler_tests mmca)
endif()
