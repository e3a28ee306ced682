// CompiledExpr::eval must not allocate: count every global allocation made during evaluation.
// The replaced operator new applies to the whole test executable; it only counts while armed.
#include <catch2/catch.hpp>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#include "mmca/ir/expr.hpp"
#include "random_expr.hpp"

// gcc sees the replaced delete's free() next to a new-expression and warns; the pairing is right.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
}  // namespace

// Every replaceable form is replaced, so that each allocation is paired with the matching free
// (AddressSanitizer checks the pairing).
namespace {
void* counted_alloc(std::size_t size, std::size_t align) {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (size == 0) size = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(size);
  return std::aligned_alloc(align, (size + align - 1) / align * align);
}
}  // namespace

void* operator new(std::size_t size) {
  if (void* p = counted_alloc(size, 0)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counted_alloc(size, 0);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted_alloc(size, 0);
}
void* operator new(std::size_t size, std::align_val_t align) {
  if (void* p = counted_alloc(size, static_cast<std::size_t>(align))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return operator new(size, align);
}
void* operator new(std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  return counted_alloc(size, static_cast<std::size_t>(align));
}
void* operator new[](std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  return counted_alloc(size, static_cast<std::size_t>(align));
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}

using namespace mmca::ir;

TEST_CASE("CompiledExpr::eval does not allocate", "[expr][alloc]") {
  test::ExprGen gen(7, {});
  std::vector<CompiledExpr> programs;
  for (int i = 0; i < 300; ++i) programs.emplace_back(gen.any());
  Expr deep = make_var(0, {});
  for (int i = 0; i < 150; ++i) deep = make_op(Op::Add, {make_var(1, {}), deep});
  programs.emplace_back(deep);  // uses the preallocated heap stack
  REQUIRE(programs.back().stack_depth() > CompiledExpr::kLocalStack);

  const std::vector<double> x{0.3, -0.7, 1.1};
  const std::vector<double> u{0.01, -0.02};
  // the counter itself must work: an allocation while armed is seen
  g_allocations = 0;
  g_armed = true;
  auto* probe = new int(3);
  g_armed = false;
  delete probe;
  REQUIRE(g_allocations == 1);

  double sum = 0;
  g_allocations = 0;
  g_armed = true;
  for (int rep = 0; rep < 10; ++rep)
    for (const auto& p : programs) sum += p.eval({x, u});
  g_armed = false;
  CHECK(g_allocations == 0);
  volatile double sink = sum;  // keep the loop
  (void)sink;
}
