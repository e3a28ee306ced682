// The presolve's signs in double precision with rigorous error bounds (internal to linear.cpp
// and fast_lp.cpp, which mirror each other): a sign is +1 or -1 only when it is certain, 0 when
// too close to call (then the caller decides exactly or gives up).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "mmca/analysis/linear.hpp"

namespace mmca::analysis::detail {

// v as a double within one ulp (exact when exact_double can tell cheaply).
inline double near(const Rational& v) {
  if (const auto e = exact_double(v)) return *e;
  return v.get_d();
}

// Outward-rounded double images of a rational: down(v) <= v <= up(v). mpq_get_d truncates
// toward zero within one ulp, so one step away from zero on the truncated side contains v; a
// value too large for a double becomes an infinity (and the interval filter then abstains).
inline double down(const Rational& v) {
  if (const auto e = exact_double(v)) return *e;
  const double d = v.get_d();
  return sgn(v) < 0 ? std::nextafter(d, -std::numeric_limits<double>::infinity()) : d;
}
inline double up(const Rational& v) {
  if (const auto e = exact_double(v)) return *e;
  const double d = v.get_d();
  return sgn(v) > 0 ? std::nextafter(d, std::numeric_limits<double>::infinity()) : d;
}

// The sign of a computed sum of n + 1 terms whose magnitudes add to mag, when it is certain:
// +1 or -1 only when v is farther from 0 than 4 (n + 4) u mag + 2^-1000, else 0 (undecided).
inline int certain_sign(double v, double mag, std::size_t n) {
  if (!std::isfinite(v) || !std::isfinite(mag)) return 0;
  const double margin = 4.0 * (static_cast<double>(n) + 4.0) * 0x1p-53 * mag + 0x1p-1000;
  return v > margin ? 1 : v < -margin ? -1 : 0;
}

struct SpanSigns {
  bool has_lo = true, has_hi = true;
  int lo = 0, hi = 0;  // 0: undecided (a default SpanSigns decides nothing)
};

// The signs of the ends of e's range over the box, decided in double precision with a rigorous
// error bound, so most rows of the presolve never touch a rational. With u = 2^-53, the computed
// sum c~ + sum fl(a~_j b_j) of n terms differs from c + sum a_j b_j (b_j the outward-rounded box
// ends, themselves on the safe side) by at most about (n + 3) u S, S = |c~| + sum |a~_j b_j|
// (Higham, Accuracy and Stability, 3.1: gamma_n for the sum, u per product, 2u per converted
// coefficient); the margin used is 4 (n + 4) u S plus an absolute 2^-1000 for underflow. A sign is
// +1 or -1 only when the computed end is farther from 0 than the margin, else 0 (undecided).
template <class Box>
SpanSigns range_signs(const LinExpr& e, const Box& box) {
  SpanSigns s;
  const double c = near(e.constant);
  double lo = c, hi = c, mag_lo = std::abs(c), mag_hi = std::abs(c);
  for (const LinTerm& t : e.terms()) {
    const double a = near(t.c);
    // a coefficient below the normal range has no relative error bound: abstain
    if (!(std::abs(a) >= std::numeric_limits<double>::min())) return {};
    const auto& b = box[t.var];
    // the min of a*w takes w's low end when a > 0 and its high end otherwise; the max the
    // other way round
    const auto add = [&](bool& has, bool low_end, double& sum, double& mag) {
      if (!has) return;
      if (!(low_end ? b.has_lo : b.has_hi)) {
        has = false;
        return;
      }
      const double p = a * (low_end ? b.lo_d : b.hi_d);
      sum += p;
      mag += std::abs(p);
    };
    add(s.has_lo, a > 0, lo, mag_lo);
    add(s.has_hi, a < 0, hi, mag_hi);
  }
  s.lo = certain_sign(lo, mag_lo, e.terms().size());
  s.hi = certain_sign(hi, mag_hi, e.terms().size());
  return s;
}

// The sign of e(w) decided in double precision (w_d: the point's coordinates within one ulp),
// with the margin of certain_sign; 0 when too close to call.
inline int sign_at(const LinExpr& e, std::span<const double> w_d) {
  const double c = near(e.constant);
  double v = c, mag = std::abs(c);
  for (const LinTerm& t : e.terms()) {
    const double a = near(t.c);
    if (!(std::abs(a) >= std::numeric_limits<double>::min())) return 0;
    const double p = a * w_d[t.var];
    v += p;
    mag += std::abs(p);
  }
  return certain_sign(v, mag, e.terms().size());
}

// A row's fate over the closed box: empty (it excludes the box), implied (it holds on all of
// it), kept, or undecided by the interval filter (then the exact range decides).
enum class RowFate : std::uint8_t { Empty, Implied, Kept, Undecided };

// The fate from the signs of the range's ends (sgn of lo and hi, has_lo/has_hi false for an
// infinite end); `exact` says a zero sign is a true zero, not an undecided one.
inline RowFate row_fate(Rel rel, bool has_lo, int lo, bool has_hi, int hi, bool exact) {
  const auto known = [exact](int v) { return exact || v != 0; };
  switch (rel) {
    case Rel::Le:  // empty: lo > 0; implied: hi <= 0
      if (has_lo && known(lo) && lo > 0) return RowFate::Empty;
      if (has_lo && !known(lo)) return RowFate::Undecided;
      if (has_hi && known(hi)) return hi <= 0 ? RowFate::Implied : RowFate::Kept;
      return has_hi ? RowFate::Undecided : RowFate::Kept;
    case Rel::Lt:  // empty: lo >= 0; implied: hi < 0
      if (has_lo && known(lo) && lo >= 0) return RowFate::Empty;
      if (has_lo && !known(lo)) return RowFate::Undecided;
      if (has_hi && known(hi)) return hi < 0 ? RowFate::Implied : RowFate::Kept;
      return has_hi ? RowFate::Undecided : RowFate::Kept;
    case Rel::Eq:  // empty: lo > 0 or hi < 0; implied: lo == hi == 0
      if ((has_lo && known(lo) && lo > 0) || (has_hi && known(hi) && hi < 0)) return RowFate::Empty;
      if ((has_lo && !known(lo)) || (has_hi && !known(hi))) return RowFate::Undecided;
      return has_lo && has_hi && lo == 0 && hi == 0 ? RowFate::Implied : RowFate::Kept;
  }
  return RowFate::Undecided;
}

}  // namespace mmca::analysis::detail
