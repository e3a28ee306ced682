// Zonotopes Z = { c + G b : b in [-1, 1]^p } (centre c, generator matrix G, Eigen), the set
// representation of the flowpipes. Every operation returns a superset of the exact result: the
// rounding error of a floating-point map or sum is added as a box of error generators
// (rounding.hpp), so the sets stay sound through any number of steps.
#pragma once

#include <Eigen/Dense>

#include <optional>

#include "mmca/analysis/reach/box.hpp"
#include "mmca/analysis/reach/convex_set.hpp"
#include "mmca/analysis/reach/rounding.hpp"

namespace mmca::analysis::reach {

class Zonotope {
 public:
  Zonotope() = default;
  Zonotope(Eigen::VectorXd center, Eigen::MatrixXd generators);
  /// The box as a zonotope (one generator per dimension of nonzero width).
  static Zonotope from_box(const Box& box);

  Eigen::Index dim() const { return c_.size(); }
  Eigen::Index num_generators() const { return G_.cols(); }
  /// p / n, the order of the zonotope.
  double order() const;
  const Eigen::VectorXd& center() const { return c_; }
  const Eigen::MatrixXd& generators() const { return G_; }

  /// Sound upper bound of sup { d . x : x in Z } = d . c + sum_j |d . g_j|.
  double support(const Eigen::VectorXd& d) const;
  /// Sound lower bound of inf { d . x } (= -support(-d)).
  double support_min(const Eigen::VectorXd& d) const { return -support(-d); }
  /// c +- sum_j |g_j|, rounded outward.
  Box interval_hull() const;

  /// M Z for a point matrix M (rows = new dimension), with the rounding error as a box.
  Zonotope linear_map(const Eigen::MatrixXd& m) const;
  /// { M x : M in m, x in Z } for an interval matrix: mid(m) Z plus the box rad(m) |Z|.
  Zonotope linear_map(const IntervalMatrix& m) const;
  /// Minkowski sum (generators concatenated; the centre's rounding as a box).
  Zonotope minkowski_sum(const Zonotope& other) const;
  Zonotope minkowski_sum(const Box& box) const;
  /// A zonotope containing the convex hull of Z and W (Girard 2005, for equal generator
  /// counts): ( (cz+cw)/2, [(Gz+Gw)/2, (cz-cw)/2, (Gz-Gw)/2] ). W with fewer generators is padded.
  Zonotope convex_hull(const Zonotope& w) const;
  /// Girard's order reduction (Girard 2005, §3.4): keeps the n(k-1) generators with the largest
  /// ||g||_1 - ||g||_inf and replaces the others by their interval hull (n generators), so the
  /// result has order at most k and contains Z.
  Zonotope reduce(int order) const;
  /// Z ∩ { a . x <= b }: nullopt when the intersection is empty (decided on the sound support
  /// bound: inf a.x > b); otherwise a zonotope containing it — Z itself when Z lies inside, else
  /// Z with the generator most aligned with a shrunk and the centre shifted (exact for a
  /// one-generator cut, and never larger than Z).
  std::optional<Zonotope> intersect_halfspace(const Eigen::VectorXd& a, double b) const;

  /// The vertices of a 2-D projection (dimensions i, j), in counter-clockwise order; for plots
  /// and tests.
  std::vector<Eigen::Vector2d> polygon(Eigen::Index i, Eigen::Index j) const;

 private:
  Eigen::VectorXd c_;
  Eigen::MatrixXd G_;
};

static_assert(ConvexSet<Zonotope>);

}  // namespace mmca::analysis::reach
