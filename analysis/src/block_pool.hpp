// Per-thread free lists of small blocks of exact sizes, for the exact analyses' allocation churn
// (GMP's limbs in gmp_pool.cpp, LinExpr's term arrays in lin_expr.cpp).
//
// The guard pass creates and destroys millions of small objects of a few sizes; glibc's malloc
// serves each size from a 7-entry cache and then its bins, and that was a fifth of the profile.
// A block freed here goes on the list of its exact size (the caller passes the size back, as
// GMP's free and std::allocator's deallocate do) and is handed out again for that size only.
// Every block comes from, and finally goes back to, the Source's functions: a pool is only ever
// a cache in front of them, so blocks cross threads freely (a block freed by another thread joins
// that thread's list). A thread's lists are returned to the Source when the thread ends; frees
// after that (from later thread-exit destructors) go straight to the Source.
//
// Each thread's lists hold at most Budget bytes of free blocks (all sizes together): a block
// freed beyond that goes straight back to the Source. A long-lived process (mmca lsp) that ran
// one large guard check keeps at most Budget bytes per pool and thread, not the whole model.
#pragma once

#include <array>
#include <cstddef>

namespace mmca::analysis::detail {

/// The free bytes each pool keeps per thread (gmp_pool.cpp's limbs, lin_expr.cpp's term arrays):
/// bench_guards's 1,000-node check frees at most 6.0 MB of limbs and 7.7 MB of term arrays at a
/// time, so 8 MiB keeps its speed while bounding what a long-lived process retains.
inline constexpr std::size_t kPoolBudgetBytes = std::size_t{8} << 20;

/// Source: `static void* allocate(std::size_t)`, `static void release(void*, std::size_t)`;
/// sizes pooled: Grain, 2 Grain, ..., Classes * Grain bytes; at most Budget bytes of free blocks
/// kept per thread.
template <class Source, std::size_t Grain, std::size_t Classes, std::size_t Budget>
class BlockPool {
 public:
  static void* allocate(std::size_t n) {
    const std::size_t c = size_class(n);
    Lists& lists = t_lists;
    if (c < Classes && lists.head[c]) {
      Free* b = lists.head[c];
      lists.head[c] = b->next;
      lists.bytes -= n;
      return b;
    }
    return Source::allocate(n);
  }

  static void release(void* p, std::size_t n) {
    const std::size_t c = size_class(n);
    Lists& lists = t_lists;
    if (c < Classes && !lists.gone) {
      if (lists.bytes + n <= Budget) {
        if (!lists.release_registered) register_release();
        auto* b = static_cast<Free*>(p);
        b->next = lists.head[c];
        lists.head[c] = b;
        lists.bytes += n;
        return;
      }
      lists.returned += n;
    }
    Source::release(p, n);
  }

  /// Whether blocks of n bytes are pooled.
  static bool pooled(std::size_t n) { return size_class(n) < Classes; }
  /// The bytes of free blocks this thread's lists hold (at most Budget).
  static std::size_t free_bytes() { return t_lists.bytes; }
  /// The bytes of pooled sizes this thread gave back to the Source at once (over the budget).
  static std::size_t returned_bytes() { return t_lists.returned; }

 private:
  static_assert(Grain >= sizeof(void*) && Grain % alignof(void*) == 0);

  struct Free {
    Free* next;
  };
  // Trivially destructible, so every access is a plain thread-local load (no initialization
  // guard on the hot path); the lists are given back by Release below.
  struct Lists {
    std::array<Free*, Classes> head;
    std::size_t bytes;     // of the blocks on the lists
    std::size_t returned;  // freed over the budget, in all (a counter)
    bool release_registered;
    bool gone;
  };
  static inline thread_local Lists t_lists{};

  struct Release {
    Release() = default;
    Release(const Release&) = delete;
    Release& operator=(const Release&) = delete;
    ~Release() {
      for (std::size_t c = 0; c < Classes; ++c)
        for (Free* b = t_lists.head[c]; b;) {
          Free* next = b->next;
          Source::release(b, (c + 1) * Grain);
          b = next;
        }
      t_lists.head = {};
      t_lists.bytes = 0;
      t_lists.gone = true;
    }
  };

  static void register_release() {
    thread_local Release release;
    (void)release;
    t_lists.release_registered = true;
  }

  // The size class of an n-byte block, or Classes when it is not pooled.
  static std::size_t size_class(std::size_t n) {
    if (n == 0 || n % Grain != 0) return Classes;
    const std::size_t c = n / Grain - 1;
    return c < Classes ? c : Classes;
  }
};

}  // namespace mmca::analysis::detail
