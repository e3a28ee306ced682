// The two walks of an affine expression in analysis/src/predicate.cpp — affine_of (one LinExpr)
// and pieces_of (piece lists) — on random expression trees (+, -, unary -, scalar *, / by
// constants, powers, nested, with constants, variables and inputs): both must give the same
// exact LinExpr, or both nothing. Oracle for the value: the tree evaluated in exact rationals
// by this test's own evaluator at random rational points.
#include <catch2/catch.hpp>

#include <optional>
#include <random>

#include "mmca/analysis/predicate.hpp"

using namespace mmca;
using namespace mmca::analysis;
using ir::Op;

namespace {

constexpr int kVars = 3, kInputs = 2;

ir::Expr constant(std::mt19937& rng) {
  std::uniform_int_distribution<int> kind(0, 5), small(-5, 5);
  std::uniform_real_distribution<double> real(-10, 10);
  switch (kind(rng)) {
    case 0:
    case 1:
      return ir::make_const(small(rng));
    case 2:
      return ir::make_const(0.0);
    case 3:
      return ir::make_const(std::ldexp(small(rng) + 0.5, 70));  // huge
    case 4:
      return ir::make_const(std::ldexp(small(rng) + 0.5, -80));  // tiny
    default:
      return ir::make_const(real(rng));  // a double like 3.7 (53 bits)
  }
}

ir::Expr tree(std::mt19937& rng, int depth) {
  std::uniform_int_distribution<int> leaf(0, 2), node(0, 9), index(0, 30);
  if (depth == 0) {
    switch (leaf(rng)) {
      case 0:
        return constant(rng);
      case 1:
        return ir::make_var(index(rng) % kVars, ir::Dim::length());
      default:
        return ir::make_input(index(rng) % kInputs, ir::Dim::length());
    }
  }
  const auto sub = [&] { return tree(rng, depth - 1); };
  switch (node(rng)) {
    case 0:
    case 1:
      return ir::make_op(Op::Add, {sub(), sub(), sub()});
    case 2:
      return ir::make_op(Op::Add, {sub(), sub()});
    case 3:
      return ir::make_op(Op::Sub, {sub(), sub()});
    case 4:
      return ir::make_op(Op::Neg, {sub()});
    case 5:  // scalar times tree (either side)
      return index(rng) % 2 ? ir::make_op(Op::Mul, {constant(rng), sub()})
                            : ir::make_op(Op::Mul, {sub(), constant(rng)});
    case 6:  // tree times tree: affine only when one side folds to a constant
      return ir::make_op(Op::Mul, {sub(), sub()});
    case 7:  // divided by a constant (0 included: not affine)
      return ir::make_op(Op::Div, {sub(), constant(rng)});
    case 8:
      return ir::make_op(Op::Div, {sub(), sub()});
    default:
      return ir::make_op(Op::Pow, {sub(), ir::make_const(index(rng) % 3)});
  }
}

// The tree's exact value at (x, u), or nullopt where it is undefined (a division by zero, a
// power this evaluator does not take).
std::optional<Rational> eval(const ir::Expr& e, const std::vector<Rational>& x,
                             const std::vector<Rational>& u) {
  std::vector<Rational> a;
  for (const ir::Expr& arg : e.args) {
    auto v = eval(arg, x, u);
    if (!v) return std::nullopt;
    a.push_back(*v);
  }
  switch (e.op) {
    case Op::Const:
      return to_rational(e.value);
    case Op::Var:
      return x[static_cast<std::size_t>(e.index)];
    case Op::Input:
      return u[static_cast<std::size_t>(e.index)];
    case Op::Neg:
      return Rational(-a[0]);
    case Op::Add: {
      Rational s = 0;
      for (const Rational& v : a) s += v;
      return s;
    }
    case Op::Sub:
      return Rational(a[0] - a[1]);
    case Op::Mul: {
      Rational p = 1;
      for (const Rational& v : a) p *= v;
      return p;
    }
    case Op::Div:
      if (a[1] == 0) return std::nullopt;
      return Rational(a[0] / a[1]);
    case Op::Pow: {
      const double n = e.args[1].value;
      if (n == 0) return Rational(1);
      if (n == 1) return a[0];
      if (n == 2) return Rational(a[0] * a[0]);
      return std::nullopt;
    }
    default:
      return std::nullopt;
  }
}

}  // namespace

TEST_CASE("affine_of and pieces_of give the same exact LinExpr on random affine trees",
          "[predicate][affine]") {
  std::mt19937 rng(8122026);
  std::uniform_int_distribution<int> depth(0, 4), num(-40, 40), den(1, 12);
  const Space space{kVars, kInputs};
  int affine = 0, not_affine = 0;
  for (int it = 0; it < 4000; ++it) {
    const ir::Expr e = tree(rng, depth(rng));
    const std::optional<LinExpr> one = affine_walk(e, space);
    const std::optional<LinExpr> pieces = pieces_walk(e, space);
    INFO("tree " << it);
    REQUIRE(one.has_value() == pieces.has_value());
    if (!one) {
      ++not_affine;
      continue;
    }
    ++affine;
    REQUIRE(*one == *pieces);
    // the value, against the tree evaluated exactly at three random rational points
    for (int k = 0; k < 3; ++k) {
      std::vector<Rational> x, u, w;
      for (int i = 0; i < kVars; ++i) x.emplace_back(num(rng), den(rng));
      for (int j = 0; j < kInputs; ++j) u.emplace_back(num(rng), den(rng));
      for (auto& q : x) q.canonicalize();
      for (auto& q : u) q.canonicalize();
      w = x;
      w.insert(w.end(), u.begin(), u.end());
      const std::optional<Rational> v = eval(e, x, u);
      if (!v) continue;  // e.g. 0 * (1 / 0): affine by folding, undefined by evaluation
      CHECK(one->eval(w) == *v);
    }
  }
  // both sides of the question were exercised
  CHECK(affine > 1500);
  CHECK(not_affine > 300);
}
