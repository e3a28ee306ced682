// Sound floating-point bounds for the reachability sets, without changing the rounding mode.
//
// Every set operation is computed in round-to-nearest and then enlarged by an a-priori bound of
// its rounding error (Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., §3.1):
// a dot product of length n computed in floating point differs from the exact one by at most
// gamma(n) * sum |a_i b_i|, gamma(n) = n u / (1 - n u), u = 2^-53, plus n * 2^-1022 for
// underflow. Bounds that are themselves computed in floating point are sums of nonnegative
// terms; inflate() multiplies them by (1 + gamma(m)) for m operations and steps one ulp up, which
// makes them upper bounds of the exact values.
#pragma once

#include <Eigen/Dense>

#include <cfloat>
#include <cmath>
#include <limits>

namespace mmca::analysis::reach {

inline constexpr double kUnitRoundoff = 0x1p-53;

/// One ulp towards +infinity.
inline double round_up(double x) {
  return std::nextafter(x, std::numeric_limits<double>::infinity());
}
inline double round_down(double x) {
  return std::nextafter(x, -std::numeric_limits<double>::infinity());
}

/// gamma(n) = n u / (1 - n u), rounded up (n u < 1/2 for every n used here).
inline double gamma(int n) {
  const double nu = static_cast<double>(n) * kUnitRoundoff;  // exact: n < 2^53
  return round_up(round_up(nu / (1.0 - nu)) * (1.0 + 4.0 * kUnitRoundoff));
}

/// Upper bound of a nonnegative quantity x computed in floating point with at most m operations
/// (each rounding to nearest), plus the underflow allowance of m operations.
inline double inflate(double x, int m) {
  return round_up(x * (1.0 + gamma(m + 2)) + static_cast<double>(m + 1) * DBL_MIN);
}
inline Eigen::VectorXd inflate(const Eigen::VectorXd& x, int m) {
  Eigen::VectorXd r(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) r[i] = inflate(x[i], m);
  return r;
}

/// A matrix of intervals in midpoint-radius form: every entry lies in [mid - rad, mid + rad]
/// (rad >= 0 elementwise).
struct IntervalMatrix {
  Eigen::MatrixXd mid;
  Eigen::MatrixXd rad;

  static IntervalMatrix point(const Eigen::MatrixXd& m) {
    return {m, Eigen::MatrixXd::Zero(m.rows(), m.cols())};
  }
  Eigen::Index rows() const { return mid.rows(); }
  Eigen::Index cols() const { return mid.cols(); }
  /// Elementwise upper bound of |entries|.
  Eigen::MatrixXd magnitude() const;
};

/// Sound enclosure of {X Y : X in a, Y in b}.
IntervalMatrix operator*(const IntervalMatrix& a, const IntervalMatrix& b);
/// Sound enclosure of {X + Y}.
IntervalMatrix operator+(const IntervalMatrix& a, const IntervalMatrix& b);
/// Sound enclosure of {s X}, s a double.
IntervalMatrix scale(const IntervalMatrix& a, double s);
/// Sound enclosure of {X / k} for a positive integer k (1/k need not be a double).
IntervalMatrix divide(const IntervalMatrix& a, int k);

/// Upper bound of the induced infinity norm of every matrix in `a` (max row sum of |entries|).
double norm_inf_upper(const IntervalMatrix& a);

}  // namespace mmca::analysis::reach
