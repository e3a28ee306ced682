// Predicates to DNF: the rewriting (abs/min/max pieces, negation, AND/OR) must describe exactly
// the set the predicate describes. Oracle: direct evaluation of the predicate (ir::CompiledExpr)
// on a dyadic grid that hits the boundaries exactly (for to_dnf and for to_dnf_pair, which builds
// a predicate's DNF and its negation from one set of operand pieces).
#include <catch2/catch.hpp>

#include "mmca/analysis/predicate.hpp"

using namespace mmca;
using namespace mmca::analysis;
using ir::Op;

namespace {

ir::Expr var(int i) {
  return ir::make_var(i, ir::Dim::length());
}
ir::Expr num(double v) {
  return ir::make_const(v, ir::Dim::length());
}
ir::Expr op(Op o, std::vector<ir::Expr> a) {
  return ir::make_op(o, std::move(a));
}

bool dnf_holds(const Dnf& d, double x, double y) {
  const std::vector<double> p{x, y};
  for (const Cell& c : d.cells) {
    bool all = true;
    for (const Atom& a : c.atoms) all = all && atom_holds(a, p, {});
    if (all) return true;
  }
  return false;
}

void check_exact(const ir::Expr& pred) {
  const Space space{2, 0};
  const Dnf d = to_dnf(pred, space);
  const Dnf n = to_dnf(pred, space, true);
  // the pair (the operands' pieces built once for both) against the same oracle
  const auto [pd, pn] = to_dnf_pair(pred, space);
  REQUIRE(d.complete);
  REQUIRE(n.complete);
  REQUIRE(pd.complete);
  REQUIRE(pn.complete);
  CHECK(pd.cells.size() == d.cells.size());
  CHECK(pn.cells.size() == n.cells.size());
  CHECK(d.linear());
  CHECK(n.linear());
  const ir::CompiledExpr c(pred);
  int inside = 0, outside = 0;
  for (double x = -3; x <= 3; x += 0.125)
    for (double y = -3; y <= 3; y += 0.125) {
      const std::vector<double> p{x, y};
      const bool truth = c.holds(ir::EvalPoint{p, {}, -1});
      INFO("x = " << x << ", y = " << y);
      CHECK(dnf_holds(d, x, y) == truth);
      CHECK(dnf_holds(n, x, y) == !truth);
      CHECK(dnf_holds(pd, x, y) == truth);
      CHECK(dnf_holds(pn, x, y) == !truth);
      (truth ? inside : outside)++;
    }
  CHECK(inside > 0);
  CHECK(outside > 0);
}

}  // namespace

TEST_CASE("abs, min and max split into exact linear pieces", "[predicate]") {
  // abs(x - 1) <= 0.5
  check_exact(op(Op::Le, {op(Op::Abs, {op(Op::Sub, {var(0), num(1)})}), num(0.5)}));
  // abs(x) + abs(y) < 1.5  (a diamond, strict)
  check_exact(op(Op::Lt, {op(Op::Add, {op(Op::Abs, {var(0)}), op(Op::Abs, {var(1)})}), num(1.5)}));
  // min(x, y) >= -1 AND max(x, 2*y) <= 2
  check_exact(
      op(Op::And, {op(Op::Ge, {op(Op::Min, {var(0), var(1)}), num(-1)}),
                   op(Op::Le, {op(Op::Max, {var(0), op(Op::Mul, {num(2), var(1)})}), num(2)})}));
  // NOT (x == y) OR x / 4 >= 0.25  (a line removed, except where x >= 1)
  check_exact(op(Op::Or, {op(Op::Not, {op(Op::Eq, {var(0), var(1)})}),
                          op(Op::Ge, {op(Op::Div, {var(0), num(4)}), num(0.25)})}));
  // abs(x - y) != 0.5
  check_exact(op(Op::Ne, {op(Op::Abs, {op(Op::Sub, {var(0), var(1)})}), num(0.5)}));
}

TEST_CASE("non-affine arithmetic stays a nonlinear atom", "[predicate]") {
  const Space space{2, 0};
  const ir::Expr p = op(Op::Le, {op(Op::Mul, {var(0), var(1)}), num(1)});
  const Dnf d = to_dnf(p, space);
  REQUIRE(d.cells.size() == 1);
  REQUIRE(d.cells[0].atoms.size() == 1);
  CHECK_FALSE(d.cells[0].atoms[0].linear());
  CHECK(atom_holds(d.cells[0].atoms[0], std::vector<double>{0.5, 1.0}, {}));
  CHECK_FALSE(atom_holds(d.cells[0].atoms[0], std::vector<double>{2.0, 1.0}, {}));
  // sin is not piecewise affine either
  CHECK_FALSE(exact_affine(op(Op::Sin, {var(0)}), space).has_value());
  // but 3*(x - 2)/2 is, exactly: 1.5 x - 3
  const auto a = exact_affine(
      op(Op::Div, {op(Op::Mul, {num(3), op(Op::Sub, {var(0), num(2)})}), num(2)}), space);
  REQUIRE(a);
  CHECK(a->at(0) == Rational(3, 2));
  CHECK(a->constant == -3);
}

TEST_CASE("boolean constants and the cell limit", "[predicate]") {
  const Space space{2, 0};
  CHECK(to_dnf(ir::make_bool(true), space).is_true());
  CHECK(to_dnf(ir::make_bool(true), space, true).is_false());
  // (abs(x) <= 1 OR abs(y) <= 1) repeated: the negation multiplies pieces; a tiny limit cuts it
  ir::Expr p = op(Op::Le, {op(Op::Abs, {var(0)}), num(1)});
  for (int i = 0; i < 6; ++i)
    p = op(Op::And, {p, op(Op::Le, {op(Op::Abs, {var(1)}), num(1.0 + i)})});
  CHECK_FALSE(to_dnf(p, space, false, 16).complete);
  CHECK(to_dnf(p, space, false, 1 << 12).complete);
  CHECK_THROWS_AS(to_dnf(var(0), space), std::invalid_argument);
}
