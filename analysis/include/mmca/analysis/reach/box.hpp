// Axis-aligned boxes (interval vectors) [lo, hi], the cheapest set representation: interval
// hulls, the entry sets after a jump, and the bounds reported per variable.
#pragma once

#include <Eigen/Dense>

#include "mmca/analysis/reach/convex_set.hpp"

namespace mmca::analysis::reach {

class Box {
 public:
  Box() = default;
  Box(Eigen::VectorXd lo, Eigen::VectorXd hi);
  /// The empty box of dimension n (lo = +inf, hi = -inf).
  static Box empty(Eigen::Index n);

  Eigen::Index dim() const { return lo_.size(); }
  const Eigen::VectorXd& lo() const { return lo_; }
  const Eigen::VectorXd& hi() const { return hi_; }
  Eigen::VectorXd& lo() { return lo_; }
  Eigen::VectorXd& hi() { return hi_; }
  bool is_empty() const;
  /// Midpoint and radius, rounded so that [mid - rad, mid + rad] contains the box.
  Eigen::VectorXd center() const;
  Eigen::VectorXd radius() const;

  double support(const Eigen::VectorXd& d) const;
  Box interval_hull() const { return *this; }
  bool contains(const Eigen::VectorXd& x) const;
  /// Whether `other` lies inside this box.
  bool contains(const Box& other) const;

  /// The smallest box containing both.
  Box hull(const Box& other) const;
  /// Minkowski sum (rounded outward).
  Box operator+(const Box& other) const;
  /// Each side widened by `margin` >= 0 (rounded outward).
  Box enlarged(const Eigen::VectorXd& margin) const;

 private:
  Eigen::VectorXd lo_, hi_;
};

static_assert(ConvexSet<Box>);

}  // namespace mmca::analysis::reach
