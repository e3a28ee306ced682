// GMP's allocation through per-thread free lists of exact block sizes (gmp_pool.cpp).
#pragma once

namespace mmca::analysis::detail {

/// Installs the pooled allocation functions (once per process; later calls do nothing).
void install_gmp_pool();

}  // namespace mmca::analysis::detail
