// N-ary + * AND OR min max: each node is its left fold (checked against the binary tree it
// replaces and a direct loop), long chains stay one level deep and linear in size through the
// whole library, derivatives match finite differences, the reader checks arities and depth.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "mmca/ir/ir_json.hpp"
#include "mmca/ir/limits.hpp"
#include "random_expr.hpp"

using namespace mmca::ir;

namespace {

// The binary tree an n-ary node abbreviates: ((a0 op a1) op a2) ..., built without make_op (which
// would splice it flat again).
Expr unflatten(const Expr& e) {
  Expr r = e;
  for (auto& a : r.args) a = unflatten(a);
  if (!op_is_nary(e.op) || r.args.size() <= 2) return r;
  Expr acc = r.args[0];
  for (std::size_t i = 1; i < r.args.size(); ++i) {
    Expr step = r;
    step.args = {acc, r.args[i]};
    acc = std::move(step);
  }
  return acc;
}

using test::x;

// 0.5 x0 - x1 + 0.25 x2 - x0 ... : n terms, as the compiler lowers a long sum.
Expr long_sum(int n) {
  std::vector<Expr> terms;
  for (int i = 0; i < n; ++i) {
    Expr t = make_op(Op::Mul, {make_const(0.25 * (i % 4 + 1)), x(i % 3)});
    terms.push_back(i % 2 ? make_op(Op::Neg, {std::move(t)}) : std::move(t));
  }
  return make_op(Op::Add, std::move(terms));
}

// The same sum evaluated by a plain loop: the oracle.
double long_sum_direct(int n, const std::vector<double>& v) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = 0.25 * (i % 4 + 1) * v[static_cast<std::size_t>(i % 3)];
    s = i == 0 ? t : (i % 2 ? s - t : s + t);
  }
  return s;
}

}  // namespace

TEST_CASE("random n-ary trees evaluate as the binary left folds they abbreviate", "[nary]") {
  test::GenOptions opt;
  opt.max_depth = 4;
  test::ExprGen gen(909, opt);
  int nary_nodes = 0;
  for (int i = 0; i < 1500; ++i) {
    const Expr e = i % 2 ? gen.nary(i % 4 < 2 ? Op::Add : Op::Mul, 1) : gen.any();
    const Expr binary = unflatten(e);
    nary_nodes += expr_depth(binary) > expr_depth(e);
    const CompiledExpr flat(e), nested(binary);
    for (int k = 0; k < 4; ++k) {
      const std::vector<double> xs{gen.real(-3, 3), gen.real(-3, 3), gen.real(-3, 3)};
      const std::vector<double> us{gen.real(-3, 3), gen.real(-3, 3)};
      const double v = flat.eval({xs, us});
      INFO(to_string(e, {}));
      CHECK(test::same_value(v, test::tree_eval(e, xs, us)));
      CHECK(test::same_value(v, nested.eval({xs, us})));
    }
  }
  CHECK(nary_nodes > 500);  // the generator did build long nodes
}

TEST_CASE("a 30000-term sum is one level and linear through the library", "[nary]") {
  constexpr int n = 30000;
  const Expr e = long_sum(n);
  REQUIRE(e.op == Op::Add);
  CHECK(e.args.size() == static_cast<std::size_t>(n));
  CHECK(expr_depth(e) == 4);  // + neg * x
  const CompiledExpr c(e);
  CHECK(c.stack_depth() <= 2);
  CHECK(c.size() < 4u * n);
  const std::vector<double> v{0.3, -1.7, 2.2};
  CHECK(c.eval({v, {}}) == long_sum_direct(n, v));
  // the interval of a point box contains the point value, a wider box all samples
  std::vector<Interval> box{{0.3, 0.3}, {-1.7, -1.7}, {2.2, 2.2}};
  CHECK(eval_interval(e, {box, {}}).contains(c.eval({v, {}})));
  box = {{0, 1}, {-2, -1}, {2, 3}};
  const Interval wide = eval_interval(e, {box, {}});
  test::ExprGen gen(7, {});
  for (int k = 0; k < 20; ++k) {
    const std::vector<double> p{gen.real(0, 1), gen.real(-2, -1), gen.real(2, 3)};
    CHECK(wide.contains(c.eval({p, {}})));
  }
  // d/dx0: the coefficients of x0, i = 0, 3, 6, ...: +-0.25 (i % 4 + 1), summed by a loop
  double slope = 0.0;
  for (int i = 0; i < n; i += 3) slope += (i % 2 ? -1 : 1) * 0.25 * (i % 4 + 1);
  const Expr d = derivative(e, LeafKind::Var, 0);
  CHECK(expr_depth(d) <= 4);
  CHECK(CompiledExpr(d).eval({v, {}}) == Approx(slope).epsilon(1e-12));
  const auto affine = affine_form(e, 3, 0);
  REQUIRE(affine.form);
  CHECK(affine.form->var_coeffs[0] == Approx(slope).epsilon(1e-12));
  // simplify keeps it flat and its value; JSON round-trips it, one object per node
  const Expr s = simplify(e);
  CHECK(expr_depth(s) <= 4);
  CHECK(CompiledExpr(s).eval({v, {}}) == long_sum_direct(n, v));
  const nlohmann::json j = to_json(e);
  CHECK(expr_from_json(j, "") == e);
  CHECK(j.dump().size() < 200u * n);
  CHECK(to_string(e, {}).size() < 20u * n);
}

TEST_CASE("a 30000-operand AND and OR evaluate, enclose and round-trip", "[nary]") {
  constexpr int n = 30000;
  std::vector<Expr> atoms;
  atoms.reserve(n);
  for (int i = 0; i < n; ++i)
    atoms.push_back(make_op(Op::Le, {x(i % 2), make_const(1.0 + i * 1e-4)}));
  const Expr all = make_op(Op::And, atoms);
  const Expr any = make_op(Op::Or, atoms);
  CHECK(expr_depth(all) == 3);
  const CompiledExpr ca(all), co(any);
  // x0 <= 1 + 1e-4 i for every even i: true iff x0 <= 1 and x1 <= 1.0001
  CHECK(ca.eval({std::vector<double>{1.0, 1.0001}, {}}) == 1.0);
  CHECK(ca.eval({std::vector<double>{1.0, 1.0002}, {}}) == 0.0);
  CHECK(co.eval({std::vector<double>{3.9, 9.0}, {}}) == 1.0);  // i = 29000 admits x0 = 3.9
  CHECK(co.eval({std::vector<double>{4.0, 9.0}, {}}) == 0.0);
  const std::vector<Interval> box{{0, 0.5}, {0, 0.5}};
  CHECK(eval_truth(all, {box, {}}) == Truth::True);
  const std::vector<Interval> straddle{{0, 2}, {0, 0.5}};
  CHECK(eval_truth(all, {straddle, {}}) == Truth::Unknown);
  CHECK(eval_truth(any, {straddle, {}}) == Truth::True);
  CHECK(expr_from_json(to_json(all), "") == all);
  CHECK(expr_depth(simplify(all)) == 3);
}

TEST_CASE("derivatives of n-ary products and min max match finite differences", "[nary]") {
  test::GenOptions opt;
  opt.predicates = false;
  opt.domain_ops = false;
  opt.max_depth = 3;
  test::ExprGen gen(4242, opt);
  int checked = 0;
  for (int i = 0; i < 400; ++i) {
    const Op op = i % 3 == 0 ? Op::Mul : i % 3 == 1 ? Op::Min : Op::Max;
    const Expr e = gen.nary(op, 1);
    const CompiledExpr f(e);
    for (int leaf = 0; leaf < 3; ++leaf) {
      const CompiledExpr d(derivative(e, LeafKind::Var, leaf));
      std::vector<double> p{gen.real(-2, 2), gen.real(-2, 2), gen.real(-2, 2)};
      const std::vector<double> u{gen.real(-2, 2), gen.real(-2, 2)};
      auto fd = [&](double h) {
        auto a = p, b = p;
        a[static_cast<std::size_t>(leaf)] += h;
        b[static_cast<std::size_t>(leaf)] -= h;
        return (f.eval({a, u}) - f.eval({b, u})) / (2 * h);
      };
      const double f1 = fd(1e-5), f2 = fd(1e-6);
      // away from kinks and overflow: the two step sizes agree
      if (!std::isfinite(f1) || std::fabs(f1 - f2) > 1e-5 * (1 + std::fabs(f1))) continue;
      INFO(to_string(e, {}));
      CHECK(d.eval({p, u}) == Approx(f1).epsilon(1e-4).margin(1e-6));
      ++checked;
    }
  }
  CHECK(checked > 800);
}

TEST_CASE("the product rule over 2000 factors stays n log n", "[nary]") {
  std::vector<Expr> factors;
  factors.reserve(2000);
  for (int i = 0; i < 2000; ++i) factors.push_back(make_op(Op::Add, {x(0), make_const(i * 1e-3)}));
  const Expr e = make_op(Op::Mul, factors);
  const Expr d = derivative(e, LeafKind::Var, 0);
  CHECK(CompiledExpr(d).size() < 2000u * 40);  // n^2 would be 4e6
  CHECK(expr_depth(d) < 60);
  // d/dx prod (x + c_i) = prod * sum 1/(x + c_i), at x = 0.5 (factors in [0.5, 2.5])
  const std::vector<double> p{0.5};
  double prod = 1.0, recip = 0.0;
  for (int i = 0; i < 2000; ++i) {
    prod *= 0.5 + i * 1e-3;
    recip += 1.0 / (0.5 + i * 1e-3);
  }
  // Both sides round a 2000-factor product and a 2000-term sum in their own order: each is
  // within n eps = 2000 eps of the exact value, so the two agree within 2 (2000 + 2000) eps
  // (eps = 2.2e-16: 1.8e-12 relative).
  if (std::isfinite(prod))
    CHECK_THAT(CompiledExpr(d).eval({p, {}}),
               Catch::Matchers::WithinRel(prod * recip,
                                          4 * 2000 * std::numeric_limits<double>::epsilon()));
  std::vector<Expr> mins;
  mins.reserve(3000);
  for (int i = 0; i < 3000; ++i)
    mins.push_back(make_op(Op::Mul, {make_const(1.0 + i % 7), x(i % 2)}));
  const Expr m = make_op(Op::Min, mins);
  const Expr dm = derivative(m, LeafKind::Var, 1);
  CHECK(expr_depth(dm) < 80);
  // at x = (1, -1): the minimum is 7 * x1 (first at i = 5): d/dx1 = 7
  CHECK(CompiledExpr(dm).eval({std::vector<double>{1.0, -1.0}, {}}) == 7.0);
}

TEST_CASE("make_op splices a first argument of the same operator only", "[nary]") {
  const Expr ab = make_op(Op::Add, {x(0), x(1)});
  const Expr left = make_op(Op::Add, {ab, x(2)});
  CHECK(left.args.size() == 3);
  const Expr right = make_op(Op::Add, {x(2), ab});  // x2 + (x0 + x1): another rounding
  CHECK(right.args.size() == 2);
  const Expr prod = make_op(
      Op::Mul, {make_op(Op::Mul, {make_var(0, Dim::length()), x(1)}), make_var(2, Dim::time())});
  CHECK(prod.args.size() == 3);
  CHECK(prod.dim == Dim::length() * Dim::time());
  CHECK_THROWS_AS(make_op(Op::And, {make_bool(true)}), std::invalid_argument);
  CHECK(to_string(make_op(Op::Add, {x(0), make_op(Op::Neg, {x(1)}), make_const(-2.0)}), {}) ==
        "x#0 - x#1 - 2");
  CHECK(to_string(make_op(Op::Min, {x(0), x(1), x(2)}), {}) == "min(x#0, x#1, x#2)");
}

TEST_CASE("the reader rejects malformed n-ary nodes and trees deeper than the limit", "[nary]") {
  nlohmann::json one = to_json(make_op(Op::And, {make_bool(true), make_bool(false)}));
  one["args"].erase(1);
  CHECK_THROWS_WITH(expr_from_json(one, "/g"),
                    Catch::Contains("/g/args") && Catch::Contains("at least 2 arguments, found 1"));
  // kMaxExprDepth levels are read, one more is refused with the pointer of the culprit
  auto nest = [](int levels) {
    Expr e = x(0);
    for (int i = 1; i < levels; ++i) e = make_op(Op::Neg, {e});
    return to_json(e);
  };
  CHECK_NOTHROW(expr_from_json(nest(kMaxExprDepth), ""));
  CHECK_THROWS_WITH(expr_from_json(nest(kMaxExprDepth + 1), ""),
                    Catch::Contains("nested deeper than 200 levels"));
}
