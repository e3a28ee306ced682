// Force-included (-include) into every translation unit of robots_tests, including the copy of
// the robots sources it compiles, before any Eigen header: EIGEN_RUNTIME_NO_MALLOC is defined for
// the whole target, and eigen_assert is kept alive under NDEBUG. A failed "heap allocation is
// forbidden" check is counted (test_no_malloc.cpp reads the count); any other failed Eigen
// assertion is a bug and aborts the suite with its location.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace mmca_test {

inline long& eigen_malloc_violations() {
  static long count = 0;
  return count;
}

inline void eigen_assert_failed(const char* expr, const char* file, int line) {
  if (std::strstr(expr, "heap allocation is forbidden") != nullptr) {
    ++eigen_malloc_violations();
    return;
  }
  std::fprintf(stderr, "%s:%d: Eigen assertion failed: %s\n", file, line, expr);
  std::abort();
}

}  // namespace mmca_test

#define eigen_assert(x) \
  ((x) ? static_cast<void>(0) : ::mmca_test::eigen_assert_failed(#x, __FILE__, __LINE__))
