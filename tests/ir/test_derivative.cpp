// derivative() against central finite differences; simplify() against evaluation.
#include <catch2/catch.hpp>

#include <cmath>

#include "mmca/ir/expr.hpp"
#include "random_expr.hpp"

using namespace mmca::ir;

namespace {

double eval_at(const CompiledExpr& c, std::vector<double> x, std::vector<double> u) {
  return c.eval({x, u});
}

// Central difference of e with respect to leaf (kind, index) at (x, u) with step h.
double central(const CompiledExpr& c, const std::vector<double>& x, const std::vector<double>& u,
               LeafKind kind, int index, double h) {
  auto xp = x, xm = x, up = u, um = u;
  auto& p = kind == LeafKind::Var ? xp : up;
  auto& m = kind == LeafKind::Var ? xm : um;
  p[static_cast<std::size_t>(index)] += h;
  m[static_cast<std::size_t>(index)] -= h;
  return (eval_at(c, xp, up) - eval_at(c, xm, um)) / (2 * h);
}

}  // namespace

TEST_CASE("derivatives of random expressions match central finite differences", "[derivative]") {
  test::GenOptions opt;
  opt.predicates = false;
  opt.max_depth = 4;
  test::ExprGen gen(2026, opt);
  int accepted = 0;
  int tried = 0;
  for (int i = 0; i < 800; ++i) {
    const Expr e = gen.arith(0);
    const CompiledExpr f(e);
    for (int leaf = 0; leaf < opt.num_vars + opt.num_inputs; ++leaf) {
      const LeafKind kind = leaf < opt.num_vars ? LeafKind::Var : LeafKind::Input;
      const int index = leaf < opt.num_vars ? leaf : leaf - opt.num_vars;
      const Expr d = derivative(e, kind, index);
      const CompiledExpr df(d);
      for (int k = 0; k < 3; ++k) {
        std::vector<double> x{gen.real(-2, 2), gen.real(-2, 2), gen.real(-2, 2)};
        std::vector<double> u{gen.real(-1, 1), gen.real(-1, 1)};
        ++tried;
        const double fx = eval_at(f, x, u);
        const double sym = df.eval({x, u});
        const double at = (kind == LeafKind::Var ? x : u)[static_cast<std::size_t>(index)];
        const double h = 1e-5 * std::max(1.0, std::fabs(at));
        const double d1 = central(f, x, u, kind, index, h);
        const double d2 = central(f, x, u, kind, index, h / 2);
        // the domain of the rules: every subexpression defined and finite (min/max ignore a NaN
        // operand pointwise, but their derivative multiplies the other branch's by 0)
        if (!test::all_finite(e, x, u) || test::at_singularity(e, x, u) || !std::isfinite(d1) ||
            !std::isfinite(d2))
          continue;
        const double scale = 1.0 + std::fabs(d2) + std::fabs(fx);
        // only where the function is smooth at this scale (no kink, pole or branch in reach):
        // two step sizes must agree before the difference is an oracle
        if (std::fabs(d1 - d2) > 1e-6 * scale) continue;
        ++accepted;
        const bool ok = std::isfinite(sym) && std::fabs(sym - d2) <= 1e-5 * scale;
        if (!ok) {
          INFO(to_string(e, {}) << "\n  d/d" << (kind == LeafKind::Var ? "x" : "u") << index
                                << " = " << to_string(d, {}) << "\n  symbolic " << sym
                                << ", finite difference " << d2);
          REQUIRE(ok);
        }
      }
    }
  }
  // the oracle must have judged most cases
  CHECK(accepted > tried / 2);
}

TEST_CASE("derivative: exact values for every operator", "[derivative]") {
  const Expr x = make_var(0, Dim::length());
  const Expr y = make_var(1, Dim::none());
  auto D = [](const Expr& e, std::vector<double> at, int leaf = 0) {
    return CompiledExpr(derivative(e, LeafKind::Var, leaf)).eval({at, {}});
  };
  auto op = [](Op o, std::vector<Expr> a) { return make_op(o, std::move(a)); };
  const double a = 0.7, b = 1.3;
  CHECK_THAT(D(op(Op::Sin, {x}), {a}), Catch::Matchers::WithinRel(std::cos(a), 1e-12));
  CHECK_THAT(D(op(Op::Cos, {x}), {a}), Catch::Matchers::WithinRel(-std::sin(a), 1e-12));
  CHECK_THAT(D(op(Op::Tan, {x}), {a}),
             Catch::Matchers::WithinRel(1 / (std::cos(a) * std::cos(a)), 1e-12));
  CHECK_THAT(D(op(Op::Asin, {x}), {a}),
             Catch::Matchers::WithinRel(1 / std::sqrt(1 - a * a), 1e-12));
  CHECK_THAT(D(op(Op::Acos, {x}), {a}),
             Catch::Matchers::WithinRel(-1 / std::sqrt(1 - a * a), 1e-12));
  CHECK_THAT(D(op(Op::Atan, {x}), {a}), Catch::Matchers::WithinRel(1 / (1 + a * a), 1e-12));
  CHECK_THAT(D(op(Op::Exp, {x}), {a}), Catch::Matchers::WithinRel(std::exp(a), 1e-12));
  CHECK_THAT(D(op(Op::Log, {x}), {a}), Catch::Matchers::WithinRel(1 / a, 1e-12));
  CHECK_THAT(D(op(Op::Sqrt, {x}), {a}), Catch::Matchers::WithinRel(0.5 / std::sqrt(a), 1e-12));
  // atan2(y, x): d/dx = -y/(x^2+y^2), d/dy = x/(x^2+y^2)
  CHECK_THAT(D(op(Op::Atan2, {y, x}), {a, b}),
             Catch::Matchers::WithinRel(-b / (a * a + b * b), 1e-12));
  CHECK_THAT(D(op(Op::Atan2, {y, x}), {a, b}, 1),
             Catch::Matchers::WithinRel(a / (a * a + b * b), 1e-12));
  // x^y with a non-constant exponent: d/dx = y x^(y-1), d/dy = x^y log x
  CHECK_THAT(D(op(Op::Pow, {x, y}), {a, b}),
             Catch::Matchers::WithinRel(b * std::pow(a, b - 1), 1e-12));
  CHECK_THAT(D(op(Op::Pow, {x, y}), {a, b}, 1),
             Catch::Matchers::WithinRel(std::pow(a, b) * std::log(a), 1e-12));
  // integer power of a negative base stays defined: d(x^3)/dx = 3x^2
  CHECK_THAT(D(op(Op::Pow, {x, make_const(3)}), {-2.0}), Catch::Matchers::WithinRel(12.0, 1e-12));
  // piecewise: abs, min, max (at a tie, the branch of the first operand / a >= 0)
  CHECK(D(op(Op::Abs, {x}), {-0.5}) == -1.0);
  CHECK(D(op(Op::Abs, {x}), {0.5}) == 1.0);
  CHECK(D(op(Op::Abs, {x}), {0.0}) == 1.0);
  CHECK(D(op(Op::Min, {x, y}), {1.0, 2.0}) == 1.0);
  CHECK(D(op(Op::Min, {x, y}), {3.0, 2.0}) == 0.0);
  CHECK(D(op(Op::Min, {x, y}), {2.0, 2.0}) == 1.0);
  CHECK(D(op(Op::Max, {x, y}), {2.0, 2.0}) == 1.0);
  CHECK(D(op(Op::Max, {x, y}), {1.0, 2.0}, 1) == 1.0);
  // second derivative through a piecewise first derivative: d2|x|/dx2 = 0 away from 0
  CHECK(CompiledExpr(derivative(derivative(op(Op::Abs, {x}), LeafKind::Var, 0), LeafKind::Var, 0))
            .eval({std::vector<double>{0.3}, {}}) == 0.0);
}

TEST_CASE("derivative: inputs, absent leaves, dimensions, predicates", "[derivative]") {
  const Expr ex = make_var(0, Dim::length());
  const Expr w = make_input(0, Dim::length() / Dim::time());
  const Expr gain = make_const(-2.0, Dim::none() / Dim::time());
  const Expr flow = make_op(Op::Add, {make_op(Op::Mul, {gain, ex}), w});  // -2 ex + w
  const Expr dx = derivative(flow, LeafKind::Var, 0);
  CHECK(dx.op == Op::Const);
  CHECK(dx.value == -2.0);
  CHECK(to_string(dx.dim) == "1/s");
  const Expr du = derivative(flow, LeafKind::Input, 0);
  CHECK(du.op == Op::Const);
  CHECK(du.value == 1.0);
  CHECK(du.dim.dimensionless());
  const Expr absent = derivative(flow, LeafKind::Var, 3);
  CHECK(absent.op == Op::Const);
  CHECK(absent.value == 0.0);
  const Expr sq = make_op(Op::Pow, {ex, make_const(2)});
  CHECK(to_string(derivative(sq, LeafKind::Var, 0).dim) == "m");
  CHECK_THROWS_AS(derivative(make_op(Op::Le, {ex, ex}), LeafKind::Var, 0), std::invalid_argument);
  CHECK_THROWS_AS(derivative(make_bool(true), LeafKind::Var, 0), std::invalid_argument);
}

TEST_CASE("simplify folds constants and applies identities", "[simplify]") {
  const SourceLoc here{0, 3, 5, 3, 9};
  const Expr x = make_var(0, Dim::length(), here);
  auto c = [](double v) { return make_const(v); };
  auto op = [](Op o, std::vector<Expr> a) { return make_op(o, std::move(a)); };
  CHECK(simplify(op(Op::Mul, {x, c(1)})) == x);
  CHECK(simplify(op(Op::Mul, {c(1), x})) == x);
  CHECK(simplify(op(Op::Add, {x, make_const(0, Dim::length())})) == x);
  CHECK(simplify(op(Op::Sub, {x, make_const(0, Dim::length())})) == x);
  CHECK(simplify(op(Op::Neg, {op(Op::Neg, {x})})) == x);
  CHECK(simplify(op(Op::Pow, {x, c(1)})) == x);
  CHECK(simplify(op(Op::Div, {x, c(1)})) == x);
  const Expr zero = simplify(op(Op::Mul, {c(0), x}));
  CHECK(zero.op == Op::Const);
  CHECK(zero.value == 0.0);
  CHECK(zero.dim == Dim::length());
  const Expr seven = simplify(op(Op::Add, {op(Op::Mul, {c(2), c(3)}), c(1)}));
  CHECK(seven.op == Op::Const);
  CHECK(seven.value == 7.0);
  const Expr folded = simplify(op(Op::Le, {op(Op::Abs, {c(-0.1)}), c(0.5)}));
  CHECK(folded.op == Op::Const);
  CHECK(folded.boolean);
  CHECK(folded.value == 1.0);
  const Expr p = op(Op::Lt, {x, make_const(1, Dim::length())});
  CHECK(simplify(op(Op::Not, {op(Op::Not, {p})})) == p);
  CHECK(simplify(op(Op::And, {make_bool(true), p})) == p);
  CHECK(simplify(op(Op::Or, {make_bool(true), p})).value == 1.0);
  CHECK(simplify(op(Op::And, {make_bool(false), p})).value == 0.0);
  // x * 1 s is not x: the identity does not hold dimensionally and is not applied
  const Expr xs = make_op(Op::Mul, {x, make_const(1, Dim::time())});
  CHECK(simplify(xs) == xs);
  // locations are kept
  Expr located = op(Op::Add, {c(1), c(2)});
  located.loc = here;
  CHECK(simplify(located).loc == here);
}

TEST_CASE("simplify preserves values of random expressions", "[simplify]") {
  test::ExprGen gen(31337, {});
  int compared = 0;
  for (int i = 0; i < 3000; ++i) {
    const Expr e = gen.any();
    const Expr s = simplify(e);
    const CompiledExpr ce(e), cs(s);
    for (int k = 0; k < 5; ++k) {
      std::vector<double> x{gen.real(-2, 2), gen.real(-2, 2), gen.real(-2, 2)};
      std::vector<double> u{gen.real(-1, 1), gen.real(-1, 1)};
      // 0*x = 0 (which drops the sign of a zero) and 0/x = 0 assume finite, nonzero values
      if (!test::all_finite(e, x, u) || test::zero_sign_matters(e, x, u)) continue;
      const double a = ce.eval({x, u});
      const double b = cs.eval({x, u});
      ++compared;
      const bool ok = std::fabs(a - b) <= 1e-9 * (1 + std::fabs(a));
      if (!ok) {
        INFO(to_string(e, {}) << "\n  simplified " << to_string(s, {}) << "\n  " << a << " vs "
                              << b);
        REQUIRE(ok);
      }
    }
  }
  CHECK(compared > 5000);
}
