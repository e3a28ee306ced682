// Test helpers: seeded random expression trees and an independent recursive evaluator.
#pragma once

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "mmca/ir/expr.hpp"

namespace mmca::ir::test {

// Short builders for hand-written trees: op(Op::Add, {x(0), c(2)}) is x0 + 2 (dimensionless).
inline Expr op(Op o, std::vector<Expr> a) {
  return make_op(o, std::move(a));
}
inline Expr c(double v) {
  return make_const(v);
}
inline Expr x(int i) {
  return make_var(i, {});
}

// Reference evaluator: a direct recursion over the tree, written independently of the postfix
// machine in CompiledExpr (same IEEE/libm semantics for each operator).
inline double tree_eval(const Expr& e, const std::vector<double>& x, const std::vector<double>& u,
                        int node = -1) {
  auto a = [&](std::size_t i) { return tree_eval(e.args[i], x, u, node); };
  switch (e.op) {
    case Op::Const:
      return e.value;
    case Op::Var:
      return x.at(static_cast<std::size_t>(e.index));
    case Op::Input:
      return u.at(static_cast<std::size_t>(e.index));
    case Op::InNode:
      return node == e.index ? 1.0 : 0.0;
    case Op::Neg:
      return -a(0);
    case Op::Not:
      return a(0) == 0.0 ? 1.0 : 0.0;
    case Op::Sub:
      return a(0) - a(1);
    case Op::Div:
      return a(0) / a(1);
    case Op::Pow:
      return std::pow(a(0), a(1));
    case Op::Lt:
      return a(0) < a(1) ? 1.0 : 0.0;
    case Op::Le:
      return a(0) <= a(1) ? 1.0 : 0.0;
    case Op::Gt:
      return a(0) > a(1) ? 1.0 : 0.0;
    case Op::Ge:
      return a(0) >= a(1) ? 1.0 : 0.0;
    case Op::Eq:
      return a(0) == a(1) ? 1.0 : 0.0;
    case Op::Ne:
      return a(0) != a(1) ? 1.0 : 0.0;
    // n-ary: the left fold over every argument, written out step by step
    case Op::Add: {
      double v = a(0);
      for (std::size_t i = 1; i < e.args.size(); ++i) v = v + a(i);
      return v;
    }
    case Op::Mul: {
      double v = a(0);
      for (std::size_t i = 1; i < e.args.size(); ++i) v = v * a(i);
      return v;
    }
    case Op::And: {
      bool all = true;
      for (std::size_t i = 0; i < e.args.size(); ++i) all = (a(i) != 0.0) && all;
      return all ? 1.0 : 0.0;
    }
    case Op::Or: {
      bool any = false;
      for (std::size_t i = 0; i < e.args.size(); ++i) any = (a(i) != 0.0) || any;
      return any ? 1.0 : 0.0;
    }
    case Op::Sin:
      return std::sin(a(0));
    case Op::Cos:
      return std::cos(a(0));
    case Op::Tan:
      return std::tan(a(0));
    case Op::Asin:
      return std::asin(a(0));
    case Op::Acos:
      return std::acos(a(0));
    case Op::Atan:
      return std::atan(a(0));
    case Op::Atan2:
      return std::atan2(a(0), a(1));
    case Op::Exp:
      return std::exp(a(0));
    case Op::Log:
      return std::log(a(0));
    case Op::Sqrt:
      return std::sqrt(a(0));
    case Op::Abs:
      return std::fabs(a(0));
    case Op::Min:
    case Op::Max: {
      double l = a(0);
      for (std::size_t i = 1; i < e.args.size(); ++i) {
        const double r = a(i);
        // a NaN so far gives way to anything; a NaN operand is ignored; ties: the first operand
        if (std::isnan(l) || (!std::isnan(r) && (e.op == Op::Min ? r < l : r > l))) l = r;
      }
      return l;
    }
  }
  return NAN;
}

struct GenOptions {
  int num_vars = 3;
  int num_inputs = 2;
  int max_depth = 5;
  bool predicates = true;  // comparisons and logic may appear (at the top)
  bool nonsmooth = true;   // abs, min, max
  bool domain_ops = true;  // log, sqrt, asin, acos, tan, pow with real exponents, division
};

// Random trees over every operator. Arithmetic subtrees are numbers; when `predicates` is set,
// the root may be a comparison or a logical combination of comparisons.
class ExprGen {
 public:
  ExprGen(std::uint64_t seed, GenOptions opt) : rng_(seed), opt_(opt) {}

  Expr arith(int depth) {
    if (depth >= opt_.max_depth || pick(0, 9) < 3) return leaf();
    std::vector<Op> un{Op::Neg, Op::Sin, Op::Cos, Op::Atan, Op::Exp};
    std::vector<Op> bin{Op::Add, Op::Sub, Op::Mul};
    if (opt_.domain_ops) {
      un.insert(un.end(), {Op::Tan, Op::Asin, Op::Acos, Op::Log, Op::Sqrt});
      bin.insert(bin.end(), {Op::Div, Op::Pow, Op::Atan2});
    }
    if (opt_.nonsmooth) {
      un.push_back(Op::Abs);
      bin.insert(bin.end(), {Op::Min, Op::Max});
    }
    if (pick(0, 2) == 0) {
      Op o = un[static_cast<std::size_t>(pick(0, static_cast<int>(un.size()) - 1))];
      return make_op(o, {arith(depth + 1)});
    }
    Op o = bin[static_cast<std::size_t>(pick(0, static_cast<int>(bin.size()) - 1))];
    if (o == Op::Pow && pick(0, 1) == 0) {
      // integer exponents are the common case in specs
      return make_op(o, {arith(depth + 1), make_const(static_cast<double>(pick(-3, 4)))});
    }
    if (op_is_nary(o) && pick(0, 2) == 0) return nary(o, depth);
    return make_op(o, {arith(depth + 1), arith(depth + 1)});
  }

  // An n-ary node with 3 to 6 arguments; in a sum some are negated (as the compiler writes a - b).
  Expr nary(Op o, int depth) {
    std::vector<Expr> args;
    const int n = pick(3, 6);
    for (int i = 0; i < n; ++i) {
      Expr x = arith(depth + 1);
      if (o == Op::Add && i > 0 && pick(0, 2) == 0) x = make_op(Op::Neg, {std::move(x)});
      args.push_back(std::move(x));
    }
    Expr e;
    e.op = o;
    e.args = std::move(args);  // built directly: a first argument of the same op stays nested
    return e;
  }

  Expr predicate(int depth) {
    const int k = pick(0, 9);
    if (depth < 2 && k < 2) {
      std::vector<Expr> args;
      for (int i = pick(2, 4); i > 0; --i) args.push_back(predicate(depth + 1));
      return make_op(k == 0 ? Op::And : Op::Or, std::move(args));
    }
    if (depth < 2 && k == 2) return make_op(Op::Not, {predicate(depth + 1)});
    static const Op cmps[] = {Op::Lt, Op::Le, Op::Gt, Op::Ge, Op::Eq, Op::Ne};
    Op c = cmps[pick(0, 9) < 8 ? pick(0, 3) : pick(4, 5)];
    return make_op(c, {arith(depth + 1), arith(depth + 1)});
  }

  Expr any() { return opt_.predicates && pick(0, 2) == 0 ? predicate(0) : arith(0); }

  Expr leaf() {
    const int k = pick(0, 9);
    if (k < 4 && opt_.num_vars > 0) return make_var(pick(0, opt_.num_vars - 1), Dim::none());
    if (k < 6 && opt_.num_inputs > 0) return make_input(pick(0, opt_.num_inputs - 1), Dim::none());
    // constants: small integers, simple decimals and random reals
    if (k < 8) return make_const(static_cast<double>(pick(-3, 3)));
    return make_const(real(-2.0, 2.0));
  }

  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  double real(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  std::mt19937_64& rng() { return rng_; }

 private:
  std::mt19937_64 rng_;
  GenOptions opt_;
};

// True if every subexpression of e is finite at the point (the domain on which the symbolic
// transformations -- simplify, derivative -- are claimed to be exact).
inline bool all_finite(const Expr& e, const std::vector<double>& x, const std::vector<double>& u) {
  if (!std::isfinite(tree_eval(e, x, u))) return false;
  for (const auto& a : e.args)
    if (!all_finite(a, x, u)) return false;
  return true;
}

// True if the sign of a zero can change the value: atan2(+-0, x <= 0) is +-pi. simplify() may
// turn -0 into +0 (0*x -> 0), which is the one difference it is allowed to make.
inline bool zero_sign_matters(const Expr& e, const std::vector<double>& x,
                              const std::vector<double>& u) {
  if (e.op == Op::Atan2 && tree_eval(e.args[0], x, u) == 0.0 && tree_eval(e.args[1], x, u) <= 0.0)
    return true;
  for (const auto& a : e.args)
    if (zero_sign_matters(a, x, u)) return true;
  return false;
}

// A point where the chain rule meets an infinite or undefined outer derivative: asin/acos at
// +-1, sqrt and log at 0, a power with base 0 (d(a^b) has a^(b-1) and log a), atan2 at the
// origin. There the symbolic derivative is inf or NaN (0 * inf) even where the function is
// locally constant (asin(max(x, 1)) for x < 1); documented in docs/ir.md.
inline bool at_singularity(const Expr& e, const std::vector<double>& x,
                           const std::vector<double>& u) {
  auto arg = [&](std::size_t i) { return tree_eval(e.args[i], x, u); };
  switch (e.op) {
    case Op::Asin:
    case Op::Acos:
      if (std::fabs(arg(0)) == 1.0) return true;
      break;
    case Op::Sqrt:
    case Op::Log:
    case Op::Pow:
      if (arg(0) == 0.0) return true;
      break;
    case Op::Atan2:
      if (arg(0) == 0.0 && arg(1) == 0.0) return true;
      break;
    default:
      break;
  }
  for (const auto& a : e.args)
    if (at_singularity(a, x, u)) return true;
  return false;
}

inline bool same_value(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b;
}

}  // namespace mmca::ir::test
