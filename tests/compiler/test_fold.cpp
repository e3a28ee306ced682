// Constant folding (compiler/src/compiler/fold.cpp) against an independent oracle: the recursive
// reference evaluator of tests/ir/random_expr.hpp (written apart from CompiledExpr). For random
// trees whose leaves include NaN, +-inf, -0 and extreme magnitudes, the folded tree has the value
// of the unfolded one, bit for bit, and so does the runtime's evaluation (CompiledExpr).
#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "internal.hpp"
#include "random_expr.hpp"

namespace {

using mmca::ir::CompiledExpr;
using mmca::ir::Expr;
using mmca::ir::Op;
using mmca::ir::test::ExprGen;
using mmca::ir::test::tree_eval;

// Equal bit patterns; any NaN equals any NaN (IEEE 754 leaves a NaN result's payload and sign
// to the implementation, so only "is NaN" is a property of the value).
bool same_bits(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Replaces about a third of the constant leaves by a special value.
void sprinkle_specials(Expr& e, ExprGen& gen) {
  static const double kSpecial[] = {std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    -0.0,
                                    0.0,
                                    1e308,
                                    -1e308,
                                    5e-324};
  if (e.op == Op::Const && gen.pick(0, 2) == 0)
    e.value = kSpecial[gen.pick(0, static_cast<int>(std::size(kSpecial)) - 1)];
  for (auto& a : e.args) sprinkle_specials(a, gen);
}

// After folding, no node is left whose arguments are all constants and whose value is finite.
bool fully_folded(const Expr& e) {
  bool all_const = !e.args.empty();
  for (const auto& a : e.args) {
    if (!fully_folded(a)) return false;
    all_const = all_const && mmca::compiler::detail::is_plain_const(a);
  }
  return !all_const || !std::isfinite(tree_eval(e, {}, {}));
}

}  // namespace

TEST_CASE("fold: a folded constant expression has its unfolded value bit for bit", "[fold]") {
  int folded_to_one = 0;
  int kept = 0;
  for (std::uint64_t seed = 0; seed < 4000; ++seed) {
    ExprGen gen(seed, {0, 0, 5, true, true, true});  // no variables: every leaf a constant
    Expr e = gen.any();
    if (seed % 2 == 0) sprinkle_specials(e, gen);
    const double want = tree_eval(e, {}, {});
    const double runtime = CompiledExpr(e).eval({});
    Expr f = e;
    mmca::compiler::detail::fold_constants(f);
    INFO("seed " << seed);
    CHECK(same_bits(runtime, want));
    CHECK(same_bits(tree_eval(f, {}, {}), want));
    CHECK(fully_folded(f));
    (f.op == Op::Const ? folded_to_one : kept) += 1;
  }
  // Both outcomes occur: the test sees folds and non-finite subtrees kept as written.
  CHECK(folded_to_one > 1000);
  CHECK(kept > 100);
}

TEST_CASE("fold: partly constant trees keep their value at every point", "[fold]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::vector<double>> points{
      {0.5, -1.25}, {-0.0, 3.0}, {nan, 1.0}, {inf, -inf}, {1e300, 2.0}};
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    ExprGen gen(seed, {2, 0, 5, true, true, true});
    Expr e = gen.any();
    if (seed % 2 == 0) sprinkle_specials(e, gen);
    Expr f = e;
    mmca::compiler::detail::fold_constants(f);
    for (const auto& x : points) {
      INFO("seed " << seed << " at x = (" << x[0] << ", " << x[1] << ")");
      CHECK(same_bits(tree_eval(f, x, {}), tree_eval(e, x, {})));
    }
  }
}

TEST_CASE("fold: min and max ignore a NaN operand as the runtime does", "[fold]") {
  using mmca::ir::make_const;
  using mmca::ir::make_op;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto folded = [](Op op, const std::vector<double>& values) {
    std::vector<Expr> args;
    args.reserve(values.size());
    for (double v : values) args.push_back(make_const(v));
    Expr e = make_op(op, std::move(args));
    mmca::compiler::detail::fold_constants(e);
    return e;
  };
  // The language reference (5.3): min(NaN, 1) = 1, max(2, NaN) = 2, ties give the first operand.
  CHECK(folded(Op::Min, {nan, 1.0}).op == Op::Const);
  CHECK(folded(Op::Min, {nan, 1.0}).value == 1.0);
  CHECK(folded(Op::Max, {2.0, nan}).value == 2.0);
  CHECK(folded(Op::Max, {nan, 3.0, nan, -4.0}).value == 3.0);
  CHECK(std::signbit(folded(Op::Min, {-0.0, 0.0}).value));
  CHECK_FALSE(std::signbit(folded(Op::Min, {0.0, -0.0}).value));
  CHECK_FALSE(std::signbit(folded(Op::Max, {0.0, -0.0}).value));
  // Every operand NaN: NaN, which is not folded (the analyses report it where it is written).
  CHECK(folded(Op::Min, {nan, nan}).op == Op::Min);
}
