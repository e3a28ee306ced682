// Boxes (box.hpp). Outward rounding by one ulp wherever a bound is computed.
#include "mmca/analysis/reach/box.hpp"

#include <limits>

#include "mmca/analysis/reach/rounding.hpp"

namespace mmca::analysis::reach {

Box::Box(Eigen::VectorXd lo, Eigen::VectorXd hi) : lo_(std::move(lo)), hi_(std::move(hi)) {}

Box Box::empty(Eigen::Index n) {
  const double inf = std::numeric_limits<double>::infinity();
  return Box(Eigen::VectorXd::Constant(n, inf), Eigen::VectorXd::Constant(n, -inf));
}

bool Box::is_empty() const {
  for (Eigen::Index i = 0; i < dim(); ++i)
    if (!(lo_[i] <= hi_[i])) return true;
  return false;
}

Eigen::VectorXd Box::center() const {
  return 0.5 * (lo_ + hi_);
}

// rad >= max(hi - mid, mid - lo): both differences are rounded up.
Eigen::VectorXd Box::radius() const {
  const Eigen::VectorXd c = center();
  Eigen::VectorXd r(dim());
  for (Eigen::Index i = 0; i < dim(); ++i)
    r[i] = round_up(std::max(round_up(hi_[i] - c[i]), round_up(c[i] - lo_[i])));
  return r;
}

// sup d.x over the box: sum of d_i hi_i (d_i >= 0) or d_i lo_i, bounded as a dot product.
double Box::support(const Eigen::VectorXd& d) const {
  double s = 0, mag = 0;
  for (Eigen::Index i = 0; i < dim(); ++i) {
    const double v = d[i] >= 0 ? d[i] * hi_[i] : d[i] * lo_[i];
    s += v;
    mag += std::fabs(v);
  }
  const int n = static_cast<int>(dim());
  return round_up(s + inflate(gamma(n + 1) * mag, 2));
}

bool Box::contains(const Eigen::VectorXd& x) const {
  for (Eigen::Index i = 0; i < dim(); ++i)
    if (!(lo_[i] <= x[i] && x[i] <= hi_[i])) return false;
  return true;
}

bool Box::contains(const Box& other) const {
  if (other.is_empty()) return true;
  for (Eigen::Index i = 0; i < dim(); ++i)
    if (!(lo_[i] <= other.lo_[i] && other.hi_[i] <= hi_[i])) return false;
  return true;
}

Box Box::hull(const Box& other) const {
  if (is_empty()) return other;
  if (other.is_empty()) return *this;
  return Box(lo_.cwiseMin(other.lo_), hi_.cwiseMax(other.hi_));
}

Box Box::operator+(const Box& other) const {
  Box r(lo_ + other.lo_, hi_ + other.hi_);
  for (Eigen::Index i = 0; i < dim(); ++i) {
    r.lo_[i] = round_down(r.lo_[i]);
    r.hi_[i] = round_up(r.hi_[i]);
  }
  return r;
}

Box Box::enlarged(const Eigen::VectorXd& margin) const {
  return *this + Box(-margin, margin);
}

}  // namespace mmca::analysis::reach
