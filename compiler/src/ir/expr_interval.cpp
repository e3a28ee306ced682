// Interval evaluation with outward rounding, and three-valued truth of predicates over boxes.
//
// Rounding: the FPU stays in round-to-nearest (the default; nothing here changes the global
// rounding mode, so the code is thread-safe and immune to the compiler's constant folding).
// + - * / and sqrt are rounded outward EXACTLY by error-free transformations: the rounding error
// of a+b (TwoSum), a*b (fma), a/b (fma residual) and sqrt(a) (fma residual) is computed exactly,
// and its sign says whether the nearest result must be moved one ulp outward. For the libm
// functions (sin cos tan asin acos atan atan2 exp log pow), whose results glibc documents within
// 1-2 ulp on x86-64, the result is widened by kLibmUlps ulps in each direction.
//
// Undefined values: the pointwise evaluator (CompiledExpr) follows IEEE arithmetic, so sqrt(-1),
// log(-1), 0/0, asin(2), (-8)^0.5 are NaN there. Internally every interval carries a flag "NaN
// is possible at some point of the box"; the value interval is an enclosure of the values at the
// points where the expression is defined (an interval partly outside a domain is clipped to it,
// one entirely outside gives an empty interval). Comparisons turn the flag into Unknown
// (NaN < x is false, NaN != x is true), so eval_truth stays sound against CompiledExpr.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "mmca/ir/expr.hpp"

namespace mmca::ir {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kLibmUlps = 4;
// Below this magnitude products and quotients may have inexact (underflowing) error terms:
// fall back to a plain one-ulp outward step there.
constexpr double kTiny = 0x1p-900;

struct IV {
  double lo = kInf;
  double hi = -kInf;  // lo > hi: no defined value
  bool nan = false;   // some point of the box may give NaN
  bool empty() const { return lo > hi; }
};

IV point(double v) {
  return std::isnan(v) ? IV{kInf, -kInf, true} : IV{v, v, false};
}
IV none(bool nan = true) {
  return IV{kInf, -kInf, nan};
}
IV hull(IV a, const IV& b) {
  a.lo = std::min(a.lo, b.lo);
  a.hi = std::max(a.hi, b.hi);
  a.nan = a.nan || b.nan;
  return a;
}

double down(double x) {
  return std::nextafter(x, -kInf);
}
double up(double x) {
  return std::nextafter(x, kInf);
}

// ---- exactly directed basic operations (see the file comment) --------------------------------

double add_lo(double a, double b) {
  const double s = a + b;
  if (std::isnan(s)) return -kInf;
  if (std::isinf(s)) return (s > 0 && std::isfinite(a) && std::isfinite(b)) ? DBL_MAX : s;
  const double bb = s - a;
  const double err = (a - (s - bb)) + (b - bb);  // TwoSum: a + b = s + err exactly
  if (!std::isfinite(err)) return down(s);
  return err < 0 ? down(s) : s;
}
double add_hi(double a, double b) {
  return -add_lo(-a, -b);
}

double mul_lo(double a, double b) {
  const double p = a * b;
  if (std::isnan(p)) return -kInf;
  if (std::isinf(p)) return (p > 0 && std::isfinite(a) && std::isfinite(b)) ? DBL_MAX : p;
  if (a == 0.0 || b == 0.0) return p;
  if (std::fabs(p) < kTiny) return down(p);
  const double err = std::fma(a, b, -p);  // a*b = p + err exactly
  return err < 0 ? down(p) : p;
}
double mul_hi(double a, double b) {
  return -mul_lo(-a, b);
}

double div_lo(double a, double b) {  // b != 0
  const double q = a / b;
  if (std::isnan(q)) return -kInf;
  if (std::isinf(q)) return (q > 0 && std::isfinite(a) && std::isfinite(b)) ? DBL_MAX : q;
  if (a == 0.0 || std::isinf(b)) return q;  // exact: +-0 (a/inf is 0 in IEEE arithmetic)
  if (std::fabs(q) < kTiny || std::fabs(a) < kTiny) return down(q);
  const double r = std::fma(-q, b, a);  // a = q*b + r exactly; a/b = q + r/b
  return (r != 0.0 && ((r < 0) != (b < 0))) ? down(q) : q;
}
double div_hi(double a, double b) {
  return -div_lo(-a, b);
}

double sqrt_lo(double x) {  // x >= 0
  const double s = std::sqrt(x);
  if (s == 0.0 || std::isinf(s)) return s;
  if (x < kTiny) return down(s);
  return std::fma(-s, s, x) < 0 ? down(s) : s;
}
double sqrt_hi(double x) {
  const double s = std::sqrt(x);
  if (s == 0.0 || std::isinf(s)) return s;
  if (x < kTiny) return up(s);
  return std::fma(-s, s, x) > 0 ? up(s) : s;
}

// libm results: widened by kLibmUlps.
double libm_lo(double v) {
  if (std::isnan(v) || v == -kInf) return -kInf;
  for (int i = 0; i < kLibmUlps; ++i) v = down(v);
  return v;
}
double libm_hi(double v) {
  if (std::isnan(v) || v == kInf) return kInf;
  for (int i = 0; i < kLibmUlps; ++i) v = up(v);
  return v;
}
IV libm_range(double a, double b, bool nan) {  // hull of two libm values, widened
  return IV{libm_lo(std::min(a, b)), libm_hi(std::max(a, b)), nan};
}

// ---- arithmetic ------------------------------------------------------------------------------

IV neg(const IV& a) {
  return a.empty() ? a : IV{-a.hi, -a.lo, a.nan};
}

IV add(const IV& a, const IV& b) {
  if (a.empty() || b.empty()) return none();
  IV r{add_lo(a.lo, b.lo), add_hi(a.hi, b.hi), a.nan || b.nan};
  // inf + -inf is NaN
  if ((a.hi == kInf && b.lo == -kInf) || (a.lo == -kInf && b.hi == kInf)) r.nan = true;
  return r;
}

IV mul(const IV& a, const IV& b) {
  if (a.empty() || b.empty()) return none();
  IV r{kInf, -kInf, a.nan || b.nan};
  // 0 * inf is NaN: possible when one factor can be 0 and the other infinite (at any point, not
  // only at the corners)
  auto has_zero = [](const IV& v) { return v.lo <= 0.0 && 0.0 <= v.hi; };
  auto has_inf = [](const IV& v) { return std::isinf(v.lo) || std::isinf(v.hi); };
  if ((has_zero(a) && has_inf(b)) || (has_zero(b) && has_inf(a))) r.nan = true;
  for (double x : {a.lo, a.hi})
    for (double y : {b.lo, b.hi}) {
      if (std::isnan(x * y)) {  // 0 * inf: NaN there, but 0 * (large finite) = 0 nearby
        r.nan = true;
        r.lo = std::min(r.lo, 0.0);
        r.hi = std::max(r.hi, 0.0);
        continue;
      }
      r.lo = std::min(r.lo, mul_lo(x, y));
      r.hi = std::max(r.hi, mul_hi(x, y));
    }
  return r;
}

IV div(const IV& a, const IV& b) {
  if (a.empty() || b.empty()) return none();
  const bool nan = a.nan || b.nan;
  if (b.lo <= 0.0 && 0.0 <= b.hi) {
    // x/0 = +-inf, 0/0 = NaN; near 0 the quotient takes every large value
    const bool zero_over_zero = a.lo <= 0.0 && 0.0 <= a.hi;
    if (b.lo == 0.0 && b.hi == 0.0 && !zero_over_zero) {
      // exactly zero divisor: the signs of zero decide +-inf, so both
      return IV{-kInf, kInf, nan};
    }
    return IV{-kInf, kInf, nan || zero_over_zero};
  }
  IV r{kInf, -kInf, nan};
  for (double x : {a.lo, a.hi})
    for (double y : {b.lo, b.hi}) {
      if (std::isnan(x / y)) return IV{-kInf, kInf, true};  // inf/inf
      r.lo = std::min(r.lo, div_lo(x, y));
      r.hi = std::max(r.hi, div_hi(x, y));
    }
  return r;
}

bool is_integer(double v) {
  return std::isfinite(v) && std::nearbyint(v) == v;
}

// x^n for integer n (x^0 = 1 for every x, NaN included).
IV int_pow(const IV& a, double n) {
  if (n == 0.0) return IV{1.0, 1.0, false};
  if (a.empty()) return none();
  const bool even = std::fmod(n, 2.0) == 0.0;
  const bool contains_zero = a.lo <= 0.0 && 0.0 <= a.hi;
  auto P = [n](double x) { return std::pow(x, n); };
  IV r;
  if (n > 0) {
    if (!even) {
      r = IV{libm_lo(P(a.lo)), libm_hi(P(a.hi)), a.nan};
    } else if (contains_zero) {
      r = IV{0.0, libm_hi(P(std::max(-a.lo, a.hi))), a.nan};
    } else {
      const double m0 = std::min(std::fabs(a.lo), std::fabs(a.hi));
      const double m1 = std::max(std::fabs(a.lo), std::fabs(a.hi));
      r = IV{std::max(0.0, libm_lo(P(m0))), libm_hi(P(m1)), a.nan};
    }
  } else {
    if (contains_zero) {
      if (!even) return IV{-kInf, kInf, a.nan};
      r = IV{std::max(0.0, libm_lo(P(std::max(-a.lo, a.hi)))), kInf, a.nan};
    } else if (even) {
      const double m0 = std::min(std::fabs(a.lo), std::fabs(a.hi));
      const double m1 = std::max(std::fabs(a.lo), std::fabs(a.hi));
      r = IV{std::max(0.0, libm_lo(P(m1))), libm_hi(P(m0)), a.nan};
    } else {
      // decreasing on each side of zero
      r = IV{libm_lo(P(a.hi)), libm_hi(P(a.lo)), a.nan};
    }
  }
  return r;
}

// x^y over a box; separately monotone in x >= 0 and in y, so corners bound it.
IV corner_pow(double x0, double x1, double y0, double y1) {
  double lo = kInf, hi = -kInf;
  for (double x : {x0, x1})
    for (double y : {y0, y1}) {
      const double v = std::pow(x, y);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  return IV{std::max(0.0, libm_lo(lo)), libm_hi(hi), false};
}

IV pow_iv(const IV& a, const IV& b) {
  if (!b.empty() && b.lo == b.hi && is_integer(b.lo)) {
    IV r = int_pow(a, b.lo);
    r.nan = r.nan || b.nan;
    return r;
  }
  if (a.empty() || b.empty()) {
    // pow(NaN, 0) = 1 and pow(1, NaN) = 1
    IV r = none();
    if (a.empty() && !b.empty() && b.lo <= 0.0 && 0.0 <= b.hi) r = hull(r, IV{1.0, 1.0, true});
    if (b.empty() && !a.empty() && a.lo <= 1.0 && 1.0 <= a.hi) r = hull(r, IV{1.0, 1.0, true});
    return r;
  }
  if (!std::isfinite(b.lo) || !std::isfinite(b.hi)) return IV{-kInf, kInf, true};
  IV r = none(false);
  r.nan = a.nan || b.nan;
  if (a.nan && b.lo <= 0.0 && 0.0 <= b.hi) r = hull(r, IV{1.0, 1.0, true});
  if (b.nan && a.lo <= 1.0 && 1.0 <= a.hi) r = hull(r, IV{1.0, 1.0, true});
  if (a.hi >= 0.0) r = hull(r, corner_pow(std::max(a.lo, 0.0), a.hi, b.lo, b.hi));
  if (a.lo <= 0.0) {
    // negative bases (and -0): defined only at integer exponents, with either sign
    const double k0 = std::ceil(b.lo);
    const double k1 = std::floor(b.hi);
    if (k0 <= k1) {
      const double m0 = std::fabs(std::min(a.hi, 0.0));
      const double m1 = std::fabs(a.lo);
      const IV mag = corner_pow(m0, m1, k0, k1);
      r = hull(r, IV{-mag.hi, mag.hi, false});
    }
    if (a.lo < 0.0) r.nan = true;  // a non-integer exponent of a negative base
    if (a.lo == -kInf) {
      // IEEE pow(-inf, y) is defined for every y: +0 (y < 0), 1 (y = 0), +inf (y > 0), with a
      // sign for odd integers (covered above)
      r = hull(r, IV{std::min(std::pow(-kInf, b.lo), std::pow(-kInf, b.hi)),
                     std::max(std::pow(-kInf, b.lo), std::pow(-kInf, b.hi)), false});
      if (b.lo <= 0.0 && 0.0 <= b.hi) r = hull(r, IV{1.0, 1.0, false});
    }
  }
  if (r.empty()) r.nan = true;
  return r;
}

// ---- functions ---------------------------------------------------------------------------------

// Is c + k*period in [lo, hi] for some integer k? Conservative: says yes when in doubt. The
// margin covers the rounding of (x - c)/period and of the constants c and period themselves.
bool may_hit(double lo, double hi, double c, double period) {
  const double m = 1e-12 + 1e-15 * (std::fabs(lo) + std::fabs(hi) + 1.0);
  const double t0 = (lo - c) / period - m;
  const double t1 = (hi - c) / period + m;
  return std::floor(t1) >= t0;
}

constexpr double kPi = std::numbers::pi;
const double kPiUp = up(kPi);  // fl(pi) < pi
constexpr double kHugeArg = 1e15;

IV sin_cos(const IV& a, bool is_cos) {
  if (a.empty()) return none();
  const bool finite = std::isfinite(a.lo) && std::isfinite(a.hi);
  const bool nan = a.nan || !finite;  // sin(inf) = NaN
  if (!finite || a.hi - a.lo >= 2 * kPi || std::fabs(a.lo) > kHugeArg || std::fabs(a.hi) > kHugeArg)
    return IV{-1.0, 1.0, nan};
  auto f = [is_cos](double x) { return is_cos ? std::cos(x) : std::sin(x); };
  IV r = libm_range(f(a.lo), f(a.hi), nan);
  const double max_at = is_cos ? 0.0 : kPi / 2;
  const double min_at = is_cos ? kPi : -kPi / 2;
  if (may_hit(a.lo, a.hi, max_at, 2 * kPi)) r.hi = 1.0;
  if (may_hit(a.lo, a.hi, min_at, 2 * kPi)) r.lo = -1.0;
  r.lo = std::max(r.lo, -1.0);
  r.hi = std::min(r.hi, 1.0);
  return r;
}

IV tan_iv(const IV& a) {
  if (a.empty()) return none();
  const bool finite = std::isfinite(a.lo) && std::isfinite(a.hi);
  if (!finite || a.hi - a.lo >= kPi || std::fabs(a.lo) > kHugeArg || std::fabs(a.hi) > kHugeArg ||
      may_hit(a.lo, a.hi, kPi / 2, kPi))
    return IV{-kInf, kInf, a.nan || !finite};
  return IV{libm_lo(std::tan(a.lo)), libm_hi(std::tan(a.hi)), a.nan};
}

// f monotone on [dlo, dhi] (increasing unless `decreasing`); points outside are NaN.
template <class F>
IV monotone_on(const IV& a, double dlo, double dhi, F f, bool decreasing = false) {
  if (a.empty()) return none();
  const bool outside = a.lo < dlo || a.hi > dhi;
  const double lo = std::max(a.lo, dlo);
  const double hi = std::min(a.hi, dhi);
  if (lo > hi) return none();
  const double flo = f(lo), fhi = f(hi);
  IV r = decreasing ? IV{libm_lo(fhi), libm_hi(flo), false} : IV{libm_lo(flo), libm_hi(fhi), false};
  r.nan = a.nan || outside;
  return r;
}

IV atan2_iv(const IV& y, const IV& x) {
  if (y.empty() || x.empty()) return none();
  const bool nan = y.nan || x.nan;
  const bool y_spans_zero = y.lo <= 0.0 && 0.0 <= y.hi;
  // The origin (angle undefined: atan2(0, 0) = 0 or pi by the signs of zero) or the branch cut
  // on the negative x axis (where the angle jumps from pi to -pi): the whole range.
  if (y_spans_zero && x.lo <= 0.0) return IV{-kPiUp, kPiUp, nan};
  // Otherwise the box lies in a region where the angle is continuous and the extremes of the
  // angle over a box that does not contain the origin are at its corners.
  double lo = kInf, hi = -kInf;
  for (double yy : {y.lo, y.hi})
    for (double xx : {x.lo, x.hi}) {
      const double v = std::atan2(yy, xx);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  IV r{libm_lo(lo), libm_hi(hi), nan};
  r.lo = std::max(r.lo, -kPiUp);
  r.hi = std::min(r.hi, kPiUp);
  return r;
}

IV abs_iv(const IV& a) {
  if (a.empty()) return a;
  if (a.lo >= 0.0) return a;
  if (a.hi <= 0.0) return neg(a);
  return IV{0.0, std::max(-a.lo, a.hi), a.nan};
}

// min/max ignore a NaN operand (the result is the other one), as CompiledExpr does.
IV min_max(const IV& a, const IV& b, bool is_max) {
  IV r = none(false);
  if (!a.empty() && !b.empty())
    r = is_max ? IV{std::max(a.lo, b.lo), std::max(a.hi, b.hi), false}
               : IV{std::min(a.lo, b.lo), std::min(a.hi, b.hi), false};
  if (a.nan && !b.empty()) r = hull(r, IV{b.lo, b.hi, false});
  if (b.nan && !a.empty()) r = hull(r, IV{a.lo, a.hi, false});
  r.nan = a.nan && b.nan;
  if (r.empty()) r.nan = true;
  return r;
}

// ---- predicates ------------------------------------------------------------------------------

IV from_truth(Truth t) {
  switch (t) {
    case Truth::True:
      return IV{1.0, 1.0, false};
    case Truth::False:
      return IV{0.0, 0.0, false};
    case Truth::Unknown:
      break;
  }
  return IV{0.0, 1.0, false};
}

// Truth of "value != 0" (how CompiledExpr reads a value as a boolean; NaN != 0 is true).
Truth nonzero(const IV& v) {
  if (v.empty()) return Truth::True;  // only NaN
  const bool can_be_zero = v.lo <= 0.0 && 0.0 <= v.hi;
  const bool can_be_nonzero = v.nan || v.lo != 0.0 || v.hi != 0.0;
  if (!can_be_zero) return Truth::True;
  if (!can_be_nonzero) return Truth::False;
  return Truth::Unknown;
}

Truth negate(Truth t) {
  return t == Truth::True ? Truth::False : t == Truth::False ? Truth::True : Truth::Unknown;
}

Truth compare(Op op, const IV& a, const IV& b) {
  // every point NaN in one operand: NaN compares false, except != which is true
  if (a.empty() || b.empty()) return op == Op::Ne ? Truth::True : Truth::False;
  auto tri = [](bool always, bool never) {
    return always ? Truth::True : never ? Truth::False : Truth::Unknown;
  };
  Truth t = Truth::Unknown;
  switch (op) {
    case Op::Lt:
      t = tri(a.hi < b.lo, a.lo >= b.hi);
      break;
    case Op::Le:
      t = tri(a.hi <= b.lo, a.lo > b.hi);
      break;
    case Op::Gt:
      t = tri(a.lo > b.hi, a.hi <= b.lo);
      break;
    case Op::Ge:
      t = tri(a.lo >= b.hi, a.hi < b.lo);
      break;
    case Op::Eq:
    case Op::Ne: {
      const bool same_point = a.lo == a.hi && b.lo == b.hi && a.lo == b.lo;
      const bool disjoint = a.hi < b.lo || b.hi < a.lo;
      t = tri(same_point, disjoint);
      if (op == Op::Ne) t = negate(t);
      break;
    }
    default:
      break;
  }
  if (a.nan || b.nan) {
    // at a NaN point the comparison is false (true for !=)
    if (op == Op::Ne ? t == Truth::False : t == Truth::True) t = Truth::Unknown;
  }
  return t;
}

Truth kleene_and(Truth a, Truth b) {
  if (a == Truth::False || b == Truth::False) return Truth::False;
  if (a == Truth::True && b == Truth::True) return Truth::True;
  return Truth::Unknown;
}
Truth kleene_or(Truth a, Truth b) {
  return negate(kleene_and(negate(a), negate(b)));
}

// ---- the evaluator -----------------------------------------------------------------------------

IV eval(const Expr& e, const IntervalBox& box) {
  if (!arity_fits(e.op, e.args.size()))
    throw std::invalid_argument(std::string("eval_interval: operator '") + op_name(e.op) +
                                "' has " + std::to_string(e.args.size()) + " arguments");
  auto A = [&](std::size_t i) { return eval(e.args[i], box); };
  // An n-ary node is its left fold (each step rounds outward, so the fold is sound).
  auto fold = [&](auto step) {
    IV r = A(0);
    for (std::size_t i = 1; i < e.args.size(); ++i) r = step(r, A(i));
    return r;
  };
  auto fold_truth = [&](auto step) {
    Truth t = nonzero(A(0));
    for (std::size_t i = 1; i < e.args.size(); ++i) t = step(t, nonzero(A(i)));
    return from_truth(t);
  };
  switch (e.op) {
    case Op::Const:
      return point(e.value);
    case Op::Var:
    case Op::Input: {
      const auto& s = e.op == Op::Var ? box.x : box.u;
      if (e.index < 0 || static_cast<std::size_t>(e.index) >= s.size())
        throw std::invalid_argument(
            std::string("eval_interval: ") + (e.op == Op::Var ? "variable" : "input") + " index " +
            std::to_string(e.index) + " but the box has " + std::to_string(s.size()));
      const Interval& v = s[static_cast<std::size_t>(e.index)];
      return IV{v.lo, v.hi, false};
    }
    case Op::InNode:
      return from_truth(box.node == e.index ? Truth::True : Truth::False);
    case Op::Neg:
      return neg(A(0));
    case Op::Not:
      return from_truth(negate(nonzero(A(0))));
    case Op::Add:
      return fold([](const IV& a, const IV& b) { return add(a, b); });
    case Op::Sub:
      return add(A(0), neg(A(1)));
    case Op::Mul:
      return fold([](const IV& a, const IV& b) { return mul(a, b); });
    case Op::Div:
      return div(A(0), A(1));
    case Op::Pow:
      return pow_iv(A(0), A(1));
    case Op::Lt:
    case Op::Le:
    case Op::Gt:
    case Op::Ge:
    case Op::Eq:
    case Op::Ne:
      return from_truth(compare(e.op, A(0), A(1)));
    case Op::And:
      return fold_truth(kleene_and);
    case Op::Or:
      return fold_truth(kleene_or);
    case Op::Sin:
      return sin_cos(A(0), false);
    case Op::Cos:
      return sin_cos(A(0), true);
    case Op::Tan:
      return tan_iv(A(0));
    case Op::Asin:
      return monotone_on(A(0), -1.0, 1.0, [](double v) { return std::asin(v); });
    case Op::Acos:
      return monotone_on(
          A(0), -1.0, 1.0, [](double v) { return std::acos(v); }, true);
    case Op::Atan:
      return monotone_on(A(0), -kInf, kInf, [](double v) { return std::atan(v); });
    case Op::Atan2:
      return atan2_iv(A(0), A(1));
    case Op::Exp: {
      IV r = monotone_on(A(0), -kInf, kInf, [](double v) { return std::exp(v); });
      if (!r.empty()) r.lo = std::max(r.lo, 0.0);
      return r;
    }
    case Op::Log:
      return monotone_on(A(0), 0.0, kInf, [](double v) { return std::log(v); });
    case Op::Sqrt: {
      const IV a = A(0);
      if (a.empty()) return none();
      const double lo = std::max(a.lo, 0.0);
      if (lo > a.hi) return none();
      return IV{sqrt_lo(lo), sqrt_hi(a.hi), a.nan || a.lo < 0.0};
    }
    case Op::Abs:
      return abs_iv(A(0));
    case Op::Min:
      return fold([](const IV& a, const IV& b) { return min_max(a, b, false); });
    case Op::Max:
      return fold([](const IV& a, const IV& b) { return min_max(a, b, true); });
  }
  throw std::logic_error("eval_interval: unknown operator");
}

void check_box(const IntervalBox& box) {
  auto check = [](std::span<const Interval> s, const char* what) {
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!(s[i].lo <= s[i].hi))
        throw std::invalid_argument(std::string("interval box: ") + what + "[" + std::to_string(i) +
                                    "] = [" + std::to_string(s[i].lo) + ", " +
                                    std::to_string(s[i].hi) + "] is empty or NaN");
  };
  check(box.x, "x");
  check(box.u, "u");
}

}  // namespace

Interval eval_interval(const Expr& e, const IntervalBox& box) {
  check_box(box);
  const IV r = eval(e, box);
  return Interval{r.lo, r.hi};
}

Truth eval_truth(const Expr& predicate, const IntervalBox& box) {
  check_box(box);
  return nonzero(eval(predicate, box));
}

}  // namespace mmca::ir
