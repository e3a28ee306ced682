# Catch2 v2 is one large header: its main is compiled once, here, and linked into every suite.
add_library(mmca_catch_main OBJECT common/catch_main.cpp)
target_link_libraries(mmca_catch_main PUBLIC Catch2::Catch2)
# The counting operator new of the no-allocation tests (common/alloc_counter.hpp): a suite that
# checks a hot path lists $<TARGET_OBJECTS:mmca_alloc_counter> among its sources.
add_library(mmca_alloc_counter OBJECT common/alloc_counter.cpp)

# Per-test limit of the Catch2 suites (s). The coverage preset raises it: at -O0 with gcov's
# atomic counters the door and end-to-end runs take several times longer, and a test killed at
# its limit writes no .gcda, so its coverage would be lost.
set(MMCA_TEST_TIMEOUT 600 CACHE STRING "ctest TIMEOUT of each Catch2 test case, in seconds")

# mmca_add_test_suite(NAME SOURCES... LIBS ...): one Catch2 executable per component,
# every TEST_CASE discovered as its own ctest.
function(mmca_add_test_suite name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:mmca_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${ARG_LIBS})
  # MMCA_SOURCE_DIR, MMCA_BINARY_DIR, MMCA_EXE in every source of the suite (cmake/Paths.cmake).
  mmca_target_paths(${name} MMCA_SOURCE_DIR "${PROJECT_SOURCE_DIR}"
                    MMCA_BINARY_DIR "${PROJECT_BINARY_DIR}" MMCA_EXE "${PROJECT_BINARY_DIR}/bin/mmca")
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT ${MMCA_TEST_TIMEOUT})
  set_property(GLOBAL APPEND PROPERTY MMCA_TEST_SUITES ${name})
endfunction()

foreach(component dsl ir compiler robots runtime sim analysis reach simulation hardware plot
                  report lsp python install fuzz)
  add_subdirectory(${component})
endforeach()

# ctest registers every test case by its name, and a ';' in a name splits it as a CMake list:
# the halves match no case and "pass" without running anything. This test lists every suite's
# cases and fails on such a name.
get_property(suites GLOBAL PROPERTY MMCA_TEST_SUITES)
set(suite_files)
foreach(suite ${suites})
  list(APPEND suite_files "$<TARGET_FILE:${suite}>")
endforeach()
add_test(NAME tests:case_names_without_semicolons
         COMMAND /bin/sh ${CMAKE_CURRENT_SOURCE_DIR}/common/check_case_names.sh ${suite_files})
