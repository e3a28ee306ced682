// Fixed-size Eigen types shared by the robot models.
//
// Every size in this library is known at compile time (6 arm joints, 3 base coordinates, 9 coupled
// coordinates), so every matrix is fixed-size: no algorithm touches the heap. Transforms are 4x4
// homogeneous matrices [R p; 0 0 0 1] with p in metres; twists and Jacobian rows are ordered
// (vx, vy, vz, wx, wy, wz) in m/s and rad/s.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <Eigen/LU>        // determinants

namespace mmca::robots {

inline constexpr int kArmDof = 6;       ///< Puma560 joints
inline constexpr int kBaseDof = 3;      ///< XR4000 base coordinates (x, y, theta)
inline constexpr int kPlatformDof = 9;  ///< coupled base + arm coordinates

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Matrix4 = Eigen::Matrix4d;  ///< homogeneous transform, metres
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector9 = Eigen::Matrix<double, 9, 1>;
using Matrix9 = Eigen::Matrix<double, 9, 9>;
using Matrix69 = Eigen::Matrix<double, 6, 9>;
using Matrix96 = Eigen::Matrix<double, 9, 6>;

/// A rigid transform from a rotation and a translation (metres).
inline Matrix4 make_transform(const Matrix3& rotation, const Vector3& translation_m) {
  Matrix4 t = Matrix4::Identity();
  t.topLeftCorner<3, 3>() = rotation;
  t.topRightCorner<3, 1>() = translation_m;
  return t;
}

/// A pure translation (metres).
inline Matrix4 make_translation(double x_m, double y_m, double z_m) {
  Matrix4 t = Matrix4::Identity();
  t(0, 3) = x_m;
  t(1, 3) = y_m;
  t(2, 3) = z_m;
  return t;
}

/// Inverse of a rigid transform: [R^T, -R^T p].
inline Matrix4 inverse_transform(const Matrix4& t) {
  Matrix4 inv = Matrix4::Identity();
  inv.topLeftCorner<3, 3>() = t.topLeftCorner<3, 3>().transpose();
  inv.topRightCorner<3, 1>() = -(t.topLeftCorner<3, 3>().transpose() * t.topRightCorner<3, 1>());
  return inv;
}

}  // namespace mmca::robots
