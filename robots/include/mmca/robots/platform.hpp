// The coupled platform-arm model of the seed paper (section 2.2): the Puma 560 on the XR4000 as one
// 9-degree-of-freedom system with coordinates xi = (x, y, theta, q1 .. q6), giving
//
//   world <- tool point   T0 = T1(x, y, theta) T2 T3(q)                          (paper, sec. 5)
//   the 6x9 Jacobian      [v; w] = J(xi) xid  (world frame, rows vx vy vz wx wy wz)
//   the 9x9 inertia       M(xi)
//   the dynamically consistent inverse  Jbar = M^-1 J^T (J M^-1 J^T)^-1          (paper, eq. 1)
//   and the null-space projectors  N = I - Jbar J,  N^T = I - J^T Jbar^T.
//
// Dynamic model of the coupling (what M contains): the base is one rigid body (mass m_b, yaw
// inertia I_b about its vertical axis, centre of mass on that axis) driven directly in its three
// planar coordinates, the generalized forces being (F_x, F_y) in N in the world frame and M_z in
// N m; the arm is rigidly mounted at T2. The kinetic energy is
//   T = 1/2 m_b (xd^2 + yd^2) + 1/2 I_b thetad^2
//     + sum_i 1/2 (m_i |v_ci|^2 + w_i^T R_i I_i R_i^T w_i) + sum_j 1/2 G_j^2 Jm_j qd_j^2,
// with v_ci, w_i the velocities of arm link i due to all nine coordinates, so that
//   M = diag(m_b, m_b, I_b, 0..0) + sum_i (m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i) +
//   diag(0,0,0, G^2 Jm).
// The coupling is purely inertial: the arm's links load the base blocks and the off-diagonal
// blocks; gravity does no work on the planar base coordinates; wheel dynamics, caster friction
// and any compliance of the base (the paper's arm-induced oscillations) are not modelled.
#pragma once

#include <Eigen/Cholesky>

#include "mmca/robots/arm_model.hpp"
#include "mmca/robots/xr4000.hpp"

namespace mmca::robots {

/// Immutable: the arm (its base() transform is applied after T2) and the base.
class PlatformModel {
 public:
  PlatformModel(ArmModel arm, Xr4000Model base) : arm_(std::move(arm)), base_(std::move(base)) {}
  const ArmModel& arm() const { return arm_; }
  const Xr4000Model& base() const { return base_; }

 private:
  ArmModel arm_;
  Xr4000Model base_;
};

/// The Puma 560 (make_puma560) on the XR4000 with the default (assumed) parameters.
PlatformModel make_puma560_xr4000();

struct PlatformData {
  explicit PlatformData(const PlatformModel& model);

  ArmData arm;         ///< arm frames, in the world frame
  Matrix4 world_base;  ///< T1
  Matrix4 world_arm;   ///< T1 T2 (world <- the arm model's world)
  Matrix4 ee;          ///< world <- tool point, T1 T2 T3
  Matrix69 jacobian;   ///< 6x9, world frame
  Matrix9 inertia;     ///< 9x9 coupled inertia M(xi)
  Eigen::LLT<Matrix9> inertia_llt;
  Matrix96 minv_jt;  ///< M^-1 J^T
  Matrix6 lambda;    ///< operational-space inertia (J M^-1 J^T)^-1
  Eigen::LLT<Matrix6> lambda_llt;
  Matrix96 jbar;                   ///< dynamically consistent inverse
  Matrix9 null_projector;          ///< I - Jbar J (velocities/accelerations)
  Matrix9 torque_null_projector;   ///< I - J^T Jbar^T (generalized forces)
  Eigen::Matrix<double, 3, 9> jv;  ///< work: a link's COM Jacobian
  Eigen::Matrix<double, 3, 9> jw;  ///< work: a link's angular Jacobian
};

/// World <- tool point for base pose (x, y, theta) and joints q. Returns data.ee.
const Matrix4& fk(const PlatformModel& model, PlatformData& data, const Vector3& base_pose,
                  const Vector6& q);

/// The 6x9 Jacobian of the tool point in the world frame. Returns data.jacobian.
const Matrix69& jacobian(const PlatformModel& model, PlatformData& data, const Vector3& base_pose,
                         const Vector6& q);

/// The 9x9 coupled inertia (see the header comment). Returns data.inertia.
const Matrix9& inertia(const PlatformModel& model, PlatformData& data, const Vector3& base_pose,
                       const Vector6& q);

/// Computes J, M, Lambda, Jbar and both projectors at (base_pose, q). Returns data.jbar. Throws
/// std::runtime_error when J M^-1 J^T is singular (the end-effector Jacobian lost rank).
const Matrix96& dynamically_consistent_inverse(const PlatformModel& model, PlatformData& data,
                                               const Vector3& base_pose, const Vector6& q);

/// Splits a 9-vector of coordinates into base pose and arm joints and back.
inline Vector9 platform_coordinates(const Vector3& base_pose, const Vector6& q) {
  Vector9 xi;
  xi << base_pose, q;
  return xi;
}

}  // namespace mmca::robots
