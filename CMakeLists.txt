cmake_minimum_required(VERSION 3.25)
project(mmca VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Hybrid-automaton control of mobile manipulators, verified before it moves a robot")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(MMCA_BUILD_TESTS "Build the Catch2 test suites" ON)
option(MMCA_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(MMCA_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# The robot library (INTERFACE lookup falls back to it) is found at run time relative to the
# executable: BINDIR/MMCA_ROBOT_LIB_RELDIR, i.e. share/mmca/lib, which the build tree mirrors
# (cmake/Install.cmake). MMCA_ROBOT_LIB_DIR is its source, for tests that name it.
include(GNUInstallDirs)
file(RELATIVE_PATH MMCA_ROBOT_LIB_RELDIR /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_DATADIR}/mmca/lib)
set(MMCA_ROBOT_LIB_DIR ${PROJECT_SOURCE_DIR}/robots/lib)

include(cmake/Dependencies.cmake)
include(cmake/Paths.cmake)

# One component, one folder, one target, added in dependency order.
foreach(component dsl compiler robots runtime robots/sim plot analysis simulation hardware report
                  tools lsp python)
  add_subdirectory(${component})
endforeach()

if(MMCA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(MMCA_FUZZ)
  add_subdirectory(tests/fuzz)  # the libFuzzer targets (preset `fuzz` builds no test suites)
endif()
if(MMCA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# install(), the exported CMake package, pkg-config and CPack (after every target exists).
include(cmake/Install.cmake)
