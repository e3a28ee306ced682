// Helpers shared by the robots library's sources (not installed): each written once here.
#pragma once

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "mmca/robots/types.hpp"

namespace mmca::robots::detail {

inline constexpr double kPi = std::numbers::pi;

// A joint vector (angles, rates, torques) from the user: 6 finite numbers, or invalid_argument
// naming `what`.
inline void check_finite(const Vector6& v, const char* what) {
  if (!v.allFinite()) throw std::invalid_argument(std::string(what) + " must be 6 finite numbers");
}

// How far t is from a rigid transform (finite, orthonormal rotation with det +1, last row
// 0 0 0 1): the largest entry error of R^T R - I and of the last row, and |det R - 1|; infinity
// when t has a non-finite entry.
inline double rigid_error(const Matrix4& t) {
  if (!t.allFinite()) return std::numeric_limits<double>::infinity();
  const Matrix3 r = t.topLeftCorner<3, 3>();
  double error = (r.transpose() * r - Matrix3::Identity()).cwiseAbs().maxCoeff();
  error = std::max(error, (t.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff());
  return std::max(error, std::abs(r.determinant() - 1));
}

}  // namespace mmca::robots::detail
