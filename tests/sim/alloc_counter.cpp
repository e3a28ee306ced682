// Counting global allocator for the no-allocation tests: every operator new in the sim_tests
// executable goes through here. In its own translation unit so that no call site sees the
// malloc/free behind it.
#include <atomic>
#include <cstdlib>
#include <new>

namespace mmca::runtime::test {
std::atomic<long> g_allocations{0};
long allocation_count() {
  return g_allocations.load(std::memory_order_relaxed);
}
}  // namespace mmca::runtime::test

void* operator new(std::size_t n) {
  mmca::runtime::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  mmca::runtime::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
