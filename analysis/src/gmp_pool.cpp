// GMP's limb arrays through per-thread free lists.
//
// The exact LPs of the guard pass create and destroy millions of small rationals (a 1,000-node
// automaton: ~50,000 systems), and every mpq copy costs glibc two malloc/free pairs; the profile
// of bench_guards was dominated by malloc, free and the page faults of a heap that grows and is
// trimmed again. GMP lets a program supply its allocation functions (mp_set_memory_functions),
// and it passes the block size to free and realloc, so a block can go back on a free list of
// its exact size and be handed out again for that size only. Every block, pooled or not, comes
// from the functions installed before the pool (GMP's malloc-based defaults, or whatever the
// host process set) and goes back to them, so blocks allocated before the pool was installed
// are safe to pool, and the lists release their blocks when the thread ends.
#include "gmp_pool.hpp"

#include <gmp.h>

#include <cstddef>
#include <cstring>

#include "block_pool.hpp"

namespace mmca::analysis::detail {

namespace {

// The allocation functions in place before the pool (set once, before any pool call).
void* (*g_next_allocate)(std::size_t) = nullptr;
void* (*g_next_reallocate)(void*, std::size_t, std::size_t) = nullptr;
void (*g_next_free)(void*, std::size_t) = nullptr;

struct NextFunctions {
  static void* allocate(std::size_t n) { return g_next_allocate(n); }  // GMP aborts on failure
  static void release(void* p, std::size_t n) { g_next_free(p, n); }
};
// exact sizes of 1..8 limbs (up to 512-bit numbers), a pure cache of at most kPoolBudgetBytes
// per thread (the guard pass frees and re-creates tens of thousands of rationals at a time)
using LimbPool = BlockPool<NextFunctions, sizeof(mp_limb_t), 8, kPoolBudgetBytes>;

void* pool_allocate(std::size_t n) {
  return LimbPool::allocate(n);
}

void pool_free(void* p, std::size_t n) {
  LimbPool::release(p, n);
}

void* pool_reallocate(void* p, std::size_t old_n, std::size_t new_n) {
  if (!LimbPool::pooled(old_n) && !LimbPool::pooled(new_n))
    return g_next_reallocate(p, old_n, new_n);
  void* q = LimbPool::allocate(new_n);
  std::memcpy(q, p, old_n < new_n ? old_n : new_n);
  LimbPool::release(p, old_n);
  return q;
}

}  // namespace

std::size_t gmp_pool_free_bytes() {
  return LimbPool::free_bytes();
}
std::size_t gmp_pool_returned_bytes() {
  return LimbPool::returned_bytes();
}

void install_gmp_pool() {
  static const bool installed = [] {
    mp_get_memory_functions(&g_next_allocate, &g_next_reallocate, &g_next_free);
    mp_set_memory_functions(pool_allocate, pool_reallocate, pool_free);
    return true;
  }();
  (void)installed;
}

}  // namespace mmca::analysis::detail
