// CompiledExpr::eval must not allocate: count every global allocation made during evaluation.
// The counting operator new (tests/common/alloc_counter.hpp) counts this thread's allocations.
#include <catch2/catch.hpp>

#include "alloc_counter.hpp"
#include "mmca/ir/expr.hpp"
#include "random_expr.hpp"

using namespace mmca::ir;

TEST_CASE("CompiledExpr::eval does not allocate", "[expr][alloc]") {
  test::ExprGen gen(7, {});
  std::vector<CompiledExpr> programs;
  programs.reserve(301);
  for (int i = 0; i < 300; ++i) programs.emplace_back(gen.any());
  Expr deep = make_var(0, {});
  for (int i = 0; i < 150; ++i) deep = make_op(Op::Add, {make_var(1, {}), deep});
  programs.emplace_back(deep);  // uses the preallocated heap stack
  REQUIRE(programs.back().stack_depth() > CompiledExpr::kLocalStack);

  const std::vector<double> x{0.3, -0.7, 1.1};
  const std::vector<double> u{0.01, -0.02};
  // the counter itself must work: an allocation while armed is seen
  long before = mmca::test::thread_allocation_count();
  auto* probe = new int(3);
  const long probed = mmca::test::thread_allocation_count() - before;
  delete probe;
  REQUIRE(probed == 1);

  double sum = 0;
  before = mmca::test::thread_allocation_count();
  for (int rep = 0; rep < 10; ++rep)
    for (const auto& p : programs) sum += p.eval({x, u});
  CHECK(mmca::test::thread_allocation_count() - before == 0);
  volatile double sink = sum;  // keep the loop
  (void)sink;
}
