// Interval matrices in midpoint-radius form with a-priori rounding bounds (rounding.hpp).
#include "mmca/analysis/reach/rounding.hpp"

#include <algorithm>

namespace mmca::analysis::reach {

Eigen::MatrixXd IntervalMatrix::magnitude() const {
  Eigen::MatrixXd m = mid.cwiseAbs() + rad;
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = inflate(m.data()[i], 1);
  return m;
}

// mid = fl(Ma Mb); the exact product set lies within
//   |Ma| Rb + Ra |Mb| + Ra Rb + gamma(n) |Ma| |Mb|
// of it (the last term bounds the rounding of fl(Ma Mb)); that bound is computed in floating
// point with about 4n + 4 operations per entry and inflated accordingly.
IntervalMatrix operator*(const IntervalMatrix& a, const IntervalMatrix& b) {
  const int n = static_cast<int>(a.cols());
  IntervalMatrix r;
  r.mid = a.mid * b.mid;
  const Eigen::MatrixXd am = a.mid.cwiseAbs(), bm = b.mid.cwiseAbs();
  Eigen::MatrixXd rad = am * b.rad + a.rad * bm + a.rad * b.rad + gamma(n) * (am * bm);
  const int ops = 4 * n + 4;
  for (Eigen::Index i = 0; i < rad.size(); ++i) rad.data()[i] = inflate(rad.data()[i], ops);
  r.rad = std::move(rad);
  return r;
}

// fl(a + b) is within u |fl(a + b)| of the exact sum (one rounding).
IntervalMatrix operator+(const IntervalMatrix& a, const IntervalMatrix& b) {
  IntervalMatrix r;
  r.mid = a.mid + b.mid;
  Eigen::MatrixXd rad = a.rad + b.rad + kUnitRoundoff * r.mid.cwiseAbs();
  for (Eigen::Index i = 0; i < rad.size(); ++i) rad.data()[i] = inflate(rad.data()[i], 3);
  r.rad = std::move(rad);
  return r;
}

IntervalMatrix scale(const IntervalMatrix& a, double s) {
  IntervalMatrix r;
  r.mid = a.mid * s;
  Eigen::MatrixXd rad = std::fabs(s) * a.rad + kUnitRoundoff * r.mid.cwiseAbs();
  for (Eigen::Index i = 0; i < rad.size(); ++i) rad.data()[i] = inflate(rad.data()[i], 3);
  r.rad = std::move(rad);
  return r;
}

IntervalMatrix divide(const IntervalMatrix& a, int k) {
  IntervalMatrix r;
  const auto dk = static_cast<double>(k);
  r.mid = a.mid / dk;
  Eigen::MatrixXd rad = a.rad / dk + kUnitRoundoff * r.mid.cwiseAbs();
  for (Eigen::Index i = 0; i < rad.size(); ++i) rad.data()[i] = inflate(rad.data()[i], 3);
  r.rad = std::move(rad);
  return r;
}

double norm_inf_upper(const IntervalMatrix& a) {
  const Eigen::MatrixXd m = a.magnitude();
  double best = 0;
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    best = std::max(best, inflate(m.row(i).sum(), static_cast<int>(m.cols())));
  return best;
}

}  // namespace mmca::analysis::reach
