// A floating-point filter in front of the exact LP (internal to linear.cpp).
//
// A small dense simplex in double solves   max t  s.t.  a_i.w + t <= b_i (every constraint and
// every finite bound), t <= 1   and returns either a point (t* > 0) or the multipliers y of an
// infeasibility certificate (t* < 0). Nothing it says is trusted: linear.cpp verifies the point
// exactly in rationals, and the certificate exactly too (Neumaier–Shcherbina: with r = sum y_i a_i
// computed exactly, min over the box of r.w + sum y_i c_i > 0 proves emptiness). When it is unsure
// (t* ~ 0: touching sets) or verification fails, the question goes to CGAL.
#pragma once

#include <span>
#include <vector>

namespace mmca::analysis::detail {

struct FloatBound {
  bool has_lo = false, has_hi = false;
  double lo = 0, hi = 0;
};

struct FloatRow {
  std::vector<double> a;  // over w (size n)
  double b = 0;           // a.w <= b
};

struct FilterResult {
  enum class Kind { Unsure, Point, Certificate } kind = Kind::Unsure;
  std::vector<double> w;  // Point
  std::vector<double> y;  // Certificate: one multiplier per row (>= 0)
};

FilterResult float_slack_lp(int n, const std::vector<FloatBound>& box,
                            std::span<const FloatRow> rows);

}  // namespace mmca::analysis::detail
