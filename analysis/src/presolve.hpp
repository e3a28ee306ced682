// The exact path's presolve (internal to linear.cpp; presolve.cpp): the box the one-variable
// constraints span, in rationals with outward double images, and the constraints on two or
// more variables that the box neither refutes nor implies.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "float_signs.hpp"
#include "mmca/analysis/linear.hpp"

namespace mmca::analysis::detail {

// The bounds of one variable: exact ends, with outward double images for the interval signs.
struct Bound {
  bool has_lo = false, has_hi = false;
  bool lo_strict = false, hi_strict = false;
  Rational lo = 0, hi = 0;
  double lo_d = 0, hi_d = 0;  // lo_d <= lo and hi_d >= hi (the interval filter's box)

  void tighten_lo(const Rational& v, bool strict) {
    if (!has_lo || v > lo) {
      lo = v;
      lo_d = down(v);
      lo_strict = strict;
      has_lo = true;
    } else if (v == lo) {
      lo_strict = lo_strict || strict;
    }
  }
  void tighten_hi(const Rational& v, bool strict) {
    if (!has_hi || v < hi) {
      hi = v;
      hi_d = up(v);
      hi_strict = strict;
      has_hi = true;
    } else if (v == hi) {
      hi_strict = hi_strict || strict;
    }
  }
  void reset() {
    has_lo = has_hi = lo_strict = hi_strict = false;
    lo = 0;
    hi = 0;
  }
  bool empty() const {
    if (!has_lo || !has_hi) return false;
    return lo > hi || (lo == hi && (lo_strict || hi_strict));
  }
  // (lo + hi) / 2 as a double when that is exact: both ends dyadic doubles whose sum rounds
  // exactly (Knuth's two-sum error is zero) and halves without underflow.
  std::optional<double> exact_mid() const {
    const auto l = exact_double(lo), h = exact_double(hi);
    if (!l || !h) return std::nullopt;
    const double sum = *l + *h, back = sum - *l;
    const double err = (*l - (sum - back)) + (*h - back);
    if (!std::isfinite(sum) || err != 0 ||
        !(sum == 0 || std::abs(sum) >= 2 * std::numeric_limits<double>::min()))
      return std::nullopt;
    return sum / 2;
  }
  // A point of the (nonempty) bound: the centre, or one unit inside a one-sided bound.
  Rational pick() const {
    if (has_lo && has_hi) {
      if (const auto mid = exact_mid()) return to_rational(*mid);
      return (lo + hi) / 2;
    }
    if (has_lo) return lo_strict ? Rational(lo + 1) : lo;
    if (has_hi) return hi_strict ? Rational(hi - 1) : hi;
    return 0;
  }
};

// The range [lo, hi] of e over the closed box (has_lo/has_hi false for an infinite end).
// Accumulated in place through GMP's C interface: no temporaries, and a Span reused across the
// presolve's rows keeps its limbs.
struct Span {
  bool has_lo = true, has_hi = true;
  Rational lo, hi, tmp;
};

void range_over_box(const LinExpr& e, const std::vector<Bound>& box, Span& s);

enum class Presolve : std::uint8_t { Empty, Open };

struct Row {
  const LinExpr* e;
  Rel rel;
};

struct Presolved {
  explicit Presolved(std::size_t num_vars);
  ~Presolved();
  Presolved(Presolved&&) noexcept = default;  // the moved-from box is empty
  Presolved& operator=(Presolved&&) = delete;
  Presolved(const Presolved&) = delete;
  Presolved& operator=(const Presolved&) = delete;

  Presolve status = Presolve::Open;
  std::vector<Bound> box;
  // Constraints on two or more variables that were not settled: views of the caller's atoms
  // (which outlive the decision), with the relation after relaxation.
  std::vector<Row> rest;
};

// The unsettled rows as atoms (a copy: only for the CGAL layer).
std::vector<LinAtom> atoms_of(const std::vector<Row>& rows);

using Parts = std::span<const std::span<const LinAtom>>;

// The presolve of the conjunction of `parts` (strict constraints relaxed when `relax_strict`).
Presolved presolve(int num_vars, Parts parts, bool relax_strict);

// A point of the (nonempty) box: every bound's pick().
std::vector<Rational> box_point(const std::vector<Bound>& box);
// The closed box as the CGAL layer's bounds, with `extra` unbounded variables after it.
std::vector<VarBound> closed_bounds(const std::vector<Bound>& box, std::size_t extra);

}  // namespace mmca::analysis::detail
