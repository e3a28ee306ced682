// The one small interface every set representation of the reachability analysis offers (in the
// manner of HyPro and LazySets): its dimension, a sound upper bound of its support function
// h_S(d) = sup { d . x : x in S }, and its interval hull. Box, Zonotope and Polyhedron model it;
// the algorithms are written against the concept, the representations stay separate types.
#pragma once

#include <Eigen/Dense>

#include <concepts>

namespace mmca::analysis::reach {

class Box;

template <class S>
concept ConvexSet = requires(const S& s, const Eigen::VectorXd& d) {
  { s.dim() } -> std::convertible_to<Eigen::Index>;
  { s.support(d) } -> std::convertible_to<double>;
  { s.interval_hull() } -> std::convertible_to<Box>;
};

}  // namespace mmca::analysis::reach
