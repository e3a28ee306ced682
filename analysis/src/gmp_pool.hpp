// GMP's allocation through per-thread free lists of exact block sizes (gmp_pool.cpp).
#pragma once

#include <cstddef>

namespace mmca::analysis::detail {

/// Installs the pooled allocation functions (once per process; later calls do nothing).
void install_gmp_pool();
/// The bytes of free limb blocks the calling thread's list keeps (at most kPoolBudgetBytes).
std::size_t gmp_pool_free_bytes();
/// The bytes of limb blocks the calling thread freed over the budget (a counter).
std::size_t gmp_pool_returned_bytes();

}  // namespace mmca::analysis::detail
