// The absolute paths the suites use, as the macros they always were (force-included into every
// suite's sources by mmca_add_test_suite). Their values live in one generated source per suite
// (build/tests/<dir>/<suite>_MMCA_SOURCE_DIR.cpp, written by mmca_test_paths in tests/CMakeLists.txt),
// not in -D flags: a path in the compile command makes every test object a ccache miss in a
// clone at another path (CI), while the generated file is one tiny object.
#pragma once

extern const char* const mmca_test_path_MMCA_SOURCE_DIR;  // the source tree
extern const char* const mmca_test_path_MMCA_BINARY_DIR;  // the build tree
extern const char* const mmca_test_path_MMCA_EXE;         // build/bin/mmca

#define MMCA_SOURCE_DIR (mmca_test_path_MMCA_SOURCE_DIR)
#define MMCA_BINARY_DIR (mmca_test_path_MMCA_BINARY_DIR)
#define MMCA_EXE (mmca_test_path_MMCA_EXE)
