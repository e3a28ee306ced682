// affine_form(): coefficients checked by evaluation; culprits of non-affine expressions.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>

#include "mmca/ir/expr.hpp"
#include "random_expr.hpp"

using namespace mmca::ir;

namespace {

using test::c;
using test::op;
using test::x;
Expr u(int i) {
  return make_input(i, {});
}

// Random affine trees: sums, differences, negations, products with constant subtrees (which may
// themselves be nonlinear functions of constants), divisions by constants, x^1, x^0.
Expr random_affine(test::ExprGen& g, int depth) {
  const int k = g.pick(0, 9);
  if (depth > 4 || k < 2) return g.pick(0, 1) ? x(g.pick(0, 2)) : u(g.pick(0, 1));
  if (k == 2) return c(g.real(-3, 3));
  Expr constant = g.pick(0, 1) ? c(g.real(-2, 2)) : op(Op::Sin, {c(g.real(-2, 2))});
  switch (k) {
    case 3:
      return op(Op::Add, {random_affine(g, depth + 1), random_affine(g, depth + 1)});
    case 4:
      return op(Op::Sub, {random_affine(g, depth + 1), random_affine(g, depth + 1)});
    case 5:
      return op(Op::Neg, {random_affine(g, depth + 1)});
    case 6:
      return op(Op::Mul, {constant, random_affine(g, depth + 1)});
    case 7:
      return op(Op::Mul, {random_affine(g, depth + 1), op(Op::Pow, {c(2), c(g.pick(-2, 2))})});
    case 8:
      return op(Op::Div, {random_affine(g, depth + 1), c(g.pick(0, 1) ? 4.0 : -0.5)});
    default:
      return op(Op::Pow, {random_affine(g, depth + 1), c(1)});
  }
}

double eval_form(const AffineForm& f, const std::vector<double>& xs,
                 const std::vector<double>& us) {
  double v = f.constant;
  for (std::size_t i = 0; i < xs.size(); ++i) v += f.var_coeffs[i] * xs[i];
  for (std::size_t j = 0; j < us.size(); ++j) v += f.input_coeffs[j] * us[j];
  return v;
}

bool contains_node(const Expr& root, const Expr* p) {
  if (&root == p) return true;
  for (const auto& a : root.args)
    if (contains_node(a, p)) return true;
  return false;
}

}  // namespace

TEST_CASE("affine forms of random affine expressions evaluate like the expression", "[affine]") {
  test::ExprGen g(5150, {});
  for (int i = 0; i < 2000; ++i) {
    const Expr e = random_affine(g, 0);
    const AffineResult r = affine_form(e, 3, 2);
    INFO(to_string(e, {}));
    REQUIRE(r.form);
    REQUIRE(r.culprit == nullptr);
    REQUIRE(r.form->var_coeffs.size() == 3);
    REQUIRE(r.form->input_coeffs.size() == 2);
    const CompiledExpr ce(e);
    for (int k = 0; k < 5; ++k) {
      std::vector<double> xs{g.real(-5, 5), g.real(-5, 5), g.real(-5, 5)};
      std::vector<double> us{g.real(-5, 5), g.real(-5, 5)};
      const double want = ce.eval({xs, us});
      const double got = eval_form(*r.form, xs, us);
      double mag = 1;  // rounding scales with the size of the terms
      for (double a : r.form->var_coeffs) mag += 5 * std::fabs(a);
      for (double b : r.form->input_coeffs) mag += 5 * std::fabs(b);
      REQUIRE(std::fabs(want - got) <= 1e-12 * (mag + std::fabs(r.form->constant)));
    }
  }
}

TEST_CASE("affine form of the door sample's flows", "[affine]") {
  // ex' = -2*ex + w ; ez' = -(2*ez) / 1 + 0.5 - 0.5
  const Expr f1 = op(Op::Add, {op(Op::Mul, {c(-2), x(0)}), u(0)});
  const AffineResult r = affine_form(f1, 3, 1);
  REQUIRE(r.form);
  CHECK(r.form->constant == 0.0);
  CHECK(r.form->var_coeffs == std::vector<double>{-2, 0, 0});
  CHECK(r.form->input_coeffs == std::vector<double>{1});
  const Expr f2 =
      op(Op::Sub,
         {op(Op::Add, {op(Op::Div, {op(Op::Neg, {op(Op::Mul, {c(2), x(2)})}), c(1)}), c(0.5)}),
          c(0.25)});
  const AffineResult r2 = affine_form(f2, 3, 1);
  REQUIRE(r2.form);
  CHECK(r2.form->constant == 0.25);
  CHECK(r2.form->var_coeffs == std::vector<double>{0, 0, -2});
}

TEST_CASE("non-affine expressions name the culprit subexpression", "[affine]") {
  {
    const Expr e = op(Op::Add, {c(1), op(Op::Mul, {x(0), x(1)})});  // 1 + x*y
    const AffineResult r = affine_form(e, 2, 0);
    CHECK_FALSE(r.form);
    CHECK(r.culprit == &e.args[1]);
    CHECK_THAT(r.reason, Catch::Contains("product of two non-constant factors"));
  }
  {
    const Expr e = op(Op::Add, {c(2), op(Op::Mul, {c(3), op(Op::Sin, {x(0)})})});  // 2 + 3 sin(x)
    const AffineResult r = affine_form(e, 1, 0);
    CHECK(r.culprit == &e.args[1].args[1]);
    CHECK_THAT(r.reason, Catch::Contains("sin"));
  }
  {
    const Expr e = op(Op::Div, {x(0), x(1)});
    const AffineResult r = affine_form(e, 2, 0);
    CHECK(r.culprit == &e);
    CHECK_THAT(r.reason, Catch::Contains("division by a non-constant"));
  }
  {
    const Expr e = op(Op::Sub, {x(0), op(Op::Abs, {u(0)})});
    const AffineResult r = affine_form(e, 1, 1);
    CHECK(r.culprit == &e.args[1]);
    CHECK_THAT(r.reason, Catch::Contains("abs"));
  }
  {
    const Expr e = op(Op::Pow, {x(0), c(2)});
    CHECK(affine_form(e, 1, 0).culprit == &e);
    const Expr p = op(Op::Pow, {c(2), x(0)});
    CHECK_THAT(affine_form(p, 1, 0).reason, Catch::Contains("non-constant exponent"));
    const Expr z = op(Op::Div, {x(0), op(Op::Sub, {c(1), c(1)})});
    CHECK_THAT(affine_form(z, 1, 0).reason, Catch::Contains("division by zero"));
    const Expr cmp = op(Op::Le, {x(0), c(1)});
    CHECK(affine_form(cmp, 1, 0).culprit == &cmp);
  }
  CHECK_THROWS_AS(affine_form(x(3), 2, 0), std::invalid_argument);
}

TEST_CASE("culprits of random expressions are minimal non-affine subexpressions", "[affine]") {
  test::GenOptions opt;
  opt.predicates = false;
  test::ExprGen g(777, opt);
  int non_affine = 0;
  for (int i = 0; i < 3000; ++i) {
    const Expr e = g.arith(0);
    const AffineResult r = affine_form(e, 3, 2);
    INFO(to_string(e, {}));
    if (r.form) continue;
    ++non_affine;
    REQUIRE(r.culprit != nullptr);
    REQUIRE(contains_node(e, r.culprit));
    REQUIRE_FALSE(r.reason.empty());
    // minimal: the culprit is not affine, each of its arguments is
    REQUIRE_FALSE(affine_form(*r.culprit, 3, 2).form);
    for (const auto& a : r.culprit->args) REQUIRE(affine_form(a, 3, 2).form);
  }
  CHECK(non_affine > 500);
}
