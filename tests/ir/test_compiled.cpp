// CompiledExpr (postfix machine) against the recursive reference evaluator of random_expr.hpp.
#include <catch2/catch.hpp>

#include <sstream>

#include "mmca/ir/expr.hpp"
#include "random_expr.hpp"

using namespace mmca::ir;

namespace {
// On a mismatch, the smallest subtree that already disagrees (for the failure message).
std::string smallest_mismatch(const Expr& e, const std::vector<double>& x,
                              const std::vector<double>& u) {
  for (const auto& a : e.args) {
    std::string inner = smallest_mismatch(a, x, u);
    if (!inner.empty()) return inner;
  }
  const double want = test::tree_eval(e, x, u);
  const double got = CompiledExpr(e).eval({x, u});
  if (test::same_value(got, want) && std::signbit(got) == std::signbit(want)) return "";
  std::ostringstream out;
  out << to_string(e, {}) << ": compiled " << got << ", tree " << want;
  return out.str();
}
}  // namespace

TEST_CASE("op table: names are unique and map back, arities are right", "[expr]") {
  for (int i = 0; i <= static_cast<int>(Op::Max); ++i) {
    const Op o = static_cast<Op>(i);
    INFO(op_name(o));
    REQUIRE(op_from_name(op_name(o)) == o);
  }
  CHECK_FALSE(op_from_name("foo"));
  CHECK(op_arity(Op::Const) == 0);
  CHECK(op_arity(Op::InNode) == 0);
  CHECK(op_arity(Op::Neg) == 1);
  CHECK(op_arity(Op::Not) == 1);
  CHECK(op_arity(Op::Pow) == 2);
  CHECK(op_arity(Op::Atan2) == 2);
  CHECK(op_arity(Op::Max) == 2);
  CHECK(op_arity(Op::Sqrt) == 1);
  CHECK(std::string(op_name(Op::Le)) == "<=");
  CHECK(std::string(op_name(Op::And)) == "AND");
}

TEST_CASE("make_op checks arity and derives dimensions", "[expr]") {
  CHECK_THROWS_AS(make_op(Op::Add, {make_const(1)}), std::invalid_argument);
  const Expr v = make_op(Op::Div, {make_var(0, Dim::length()), make_var(1, Dim::time())});
  CHECK(to_string(v.dim) == "m/s");
  const Expr sq = make_op(Op::Pow, {make_var(0, Dim::length()), make_const(2)});
  CHECK(to_string(sq.dim) == "m^2");
  CHECK(make_op(Op::Sqrt, {sq}).dim == Dim::length());
  CHECK(make_op(Op::Le, {v, v}).boolean);
  CHECK(make_bool(true).boolean);
  CHECK(make_bool(true).value == 1.0);
}

TEST_CASE("CompiledExpr agrees with a recursive tree evaluator on 5000 random trees", "[expr]") {
  test::GenOptions opt;
  opt.max_depth = 6;
  test::ExprGen gen(42, opt);
  int finite = 0;
  int evaluations = 0;
  for (int i = 0; i < 5000; ++i) {
    const Expr e = gen.any();
    const CompiledExpr ce(e);
    for (int k = 0; k < 8; ++k) {
      std::vector<double> x{gen.real(-3, 3), gen.real(-3, 3), gen.real(-3, 3)};
      std::vector<double> u{gen.real(-1, 1), gen.real(-1, 1)};
      if (k == 0) x = {0, 0, 0};  // exercise 0/0, log(0), pow(0, -1)
      const double want = test::tree_eval(e, x, u);
      const double got = ce.eval({x, u});
      ++evaluations;
      if (std::isfinite(want)) ++finite;
      // the failure message is built only on failure (this loop runs 40000 times, also under ASan)
      const bool ok = test::same_value(got, want) && ce.holds({x, u}) == (want != 0.0);
      if (!ok) {
        INFO(to_string(e, {}) << "\n  compiled " << got << " tree " << want << "\n  "
                              << smallest_mismatch(e, x, u));
        REQUIRE(ok);
      }
    }
  }
  // the generator must produce mostly meaningful values for the test to mean something
  CHECK(finite > evaluations / 2);
}

TEST_CASE("CompiledExpr: InNode, deep trees, size checks", "[expr]") {
  Expr in;
  in.op = Op::InNode;
  in.index = 2;
  in.boolean = true;
  const CompiledExpr ce(in);
  CHECK(ce.eval({{}, {}, 2}) == 1.0);
  CHECK(ce.eval({{}, {}, 1}) == 0.0);

  // a chain deeper than the local stack uses the preallocated heap stack
  Expr deep = make_var(0, {});
  for (int i = 0; i < 200; ++i) deep = make_op(Op::Add, {make_var(0, {}), deep});
  const CompiledExpr cd(deep);
  CHECK(cd.stack_depth() > CompiledExpr::kLocalStack);
  const double x0 = 0.5;
  CHECK(cd.eval({{&x0, 1}, {}}) == 100.5);  // 201 * 0.5, exact

  const CompiledExpr needs(make_op(Op::Add, {make_var(2, {}), make_input(1, {})}));
  CHECK(needs.num_vars() == 3);
  CHECK(needs.num_inputs() == 2);
  const std::vector<double> short_x{1, 2};
  const std::vector<double> ok_x{1, 2, 3};
  const std::vector<double> u{5, 6};
  CHECK_THROWS_AS(needs.eval({short_x, u}), std::invalid_argument);
  CHECK(needs.eval({ok_x, u}) == 9.0);
  CHECK_THROWS_AS(CompiledExpr().eval({}), std::logic_error);

  Expr bad = make_op(Op::Add, {make_const(1), make_const(2)});
  bad.args.pop_back();
  CHECK_THROWS_AS(CompiledExpr(bad), std::invalid_argument);
}
