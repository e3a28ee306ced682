# compiler_tests: golden diagnostic samples (golden/*.mmca), semantic unit tests, lowering of the
# door sample, library lookup, and end-to-end tests of `mmca check | compile | graph`.
mmca_add_test_suite(compiler_tests
  SOURCES
    test_golden.cpp
    test_sema.cpp
    test_lookup.cpp
    test_e2e.cpp
    test_hardening.cpp
    test_cli_options.cpp
    test_fold.cpp
  LIBS mmca::compiler mmca::ir)
target_include_directories(compiler_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# test_fold.cpp: the folding internals and the IR tests' random trees and reference evaluator
target_include_directories(compiler_tests PRIVATE ${PROJECT_SOURCE_DIR}/compiler/src/compiler
                                                  ${PROJECT_SOURCE_DIR}/tests/ir)
add_dependencies(compiler_tests mmca)

# The golden files' update mode (scripts/update_golden.py) against the hand-written expectations.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME compiler:update_golden
           COMMAND ${Python3_EXECUTABLE} -m unittest -v test_update_golden
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(compiler:update_golden PROPERTIES ENVIRONMENT
    "MMCA_SOURCE_DIR=${PROJECT_SOURCE_DIR};MMCA_EXE=$<TARGET_FILE:mmca>;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 300)
endif()
