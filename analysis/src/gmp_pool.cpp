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

#include <array>
#include <cstddef>
#include <cstring>

namespace mmca::analysis::detail {

namespace {

constexpr std::size_t kLimbBytes = sizeof(mp_limb_t);
constexpr std::size_t kClasses = 8;     // exact sizes of 1..8 limbs (up to 512-bit numbers)
constexpr std::size_t kMaxFree = 4096;  // blocks kept per size and thread (at most 1.2 MB)

// The allocation functions in place before the pool (set once, before any pool call).
void* (*g_next_allocate)(std::size_t) = nullptr;
void* (*g_next_reallocate)(void*, std::size_t, std::size_t) = nullptr;
void (*g_next_free)(void*, std::size_t) = nullptr;

struct FreeBlock {
  FreeBlock* next;
};

// A thread's free lists. Trivially destructible, so every access is a plain thread-local
// load (no initialization guard on the hot path); the lists are released by Release below.
struct Pool {
  std::array<FreeBlock*, kClasses> head;
  std::array<std::size_t, kClasses> count;
  bool release_registered;
  bool gone;  // released: frees from later thread-exit destructors go to the next functions
};
thread_local Pool t_pool{};

// Gives a thread's pooled blocks back when the thread ends (registered on the first push).
struct Release {
  Release() = default;
  Release(const Release&) = delete;
  Release& operator=(const Release&) = delete;
  ~Release() {
    for (std::size_t c = 0; c < kClasses; ++c)
      for (FreeBlock* b = t_pool.head[c]; b;) {
        FreeBlock* next = b->next;
        g_next_free(b, (c + 1) * kLimbBytes);
        b = next;
      }
    t_pool.head = {};
    t_pool.count = {};
    t_pool.gone = true;
  }
};

void register_release() {
  thread_local Release release;
  (void)release;
  t_pool.release_registered = true;
}

// The size class of an n-byte block, or kClasses when it is not pooled.
std::size_t size_class(std::size_t n) {
  if (n == 0 || n % kLimbBytes != 0) return kClasses;
  const std::size_t c = n / kLimbBytes - 1;
  return c < kClasses ? c : kClasses;
}

void* pool_allocate(std::size_t n) {
  const std::size_t c = size_class(n);
  Pool& pool = t_pool;
  if (c < kClasses && pool.head[c]) {
    FreeBlock* b = pool.head[c];
    pool.head[c] = b->next;
    --pool.count[c];
    return b;
  }
  return g_next_allocate(n);  // GMP's contract: it does not return on failure
}

void pool_free(void* p, std::size_t n) {
  const std::size_t c = size_class(n);
  Pool& pool = t_pool;
  if (c < kClasses && pool.count[c] < kMaxFree && !pool.gone) {
    if (!pool.release_registered) register_release();
    auto* b = static_cast<FreeBlock*>(p);
    b->next = pool.head[c];
    pool.head[c] = b;
    ++pool.count[c];
    return;
  }
  g_next_free(p, n);
}

void* pool_reallocate(void* p, std::size_t old_n, std::size_t new_n) {
  if (size_class(old_n) == kClasses && size_class(new_n) == kClasses)
    return g_next_reallocate(p, old_n, new_n);
  void* q = pool_allocate(new_n);
  std::memcpy(q, p, old_n < new_n ? old_n : new_n);
  pool_free(p, old_n);
  return q;
}

}  // namespace

void install_gmp_pool() {
  static const bool installed = [] {
    mp_get_memory_functions(&g_next_allocate, &g_next_reallocate, &g_next_free);
    mp_set_memory_functions(pool_allocate, pool_reallocate, pool_free);
    return true;
  }();
  (void)installed;
}

}  // namespace mmca::analysis::detail
