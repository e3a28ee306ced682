// Null-space motion of the 9-DOF platform (the seed paper's eq. (1), in velocity form):
//
//   xi' = Jbar v + (I - Jbar J) xi0'
//
// with J the 6x9 world-frame Jacobian of the tool point, Jbar = M^-1 J^T (J M^-1 J^T)^-1 the
// dynamically consistent inverse (M the coupled 9x9 inertia, robots/platform.hpp), v the task
// twist of the end-effector and xi0' a preferred motion of the nine coordinates (e.g. the base
// twist the behaviors ask for, with the arm at rest). Since J Jbar = I and J (I - Jbar J) = 0,
// the end-effector moves with exactly v whatever xi0' is: the preferred motion is projected onto
// the motions that leave the end-effector where it is. The torque form of eq. (1),
// tau = J^T F + (I - J^T Jbar^T) tau0, is its dual (PlatformData::torque_null_projector).
//
// NullSpaceKeeper is the closed-loop kinematic use of it (the null-space Stay): it keeps the
// end-effector at T0 while the base follows a given twist, integrating
//   xi' = Jbar (K e) + N [v_base; 0],   e = the pose error of T0 against T1 T2 T3(q),
// over the nine coordinates, and hands out the arm's part.
#pragma once

#include "mmca/robots/platform.hpp"

namespace mmca::sim {

using robots::Matrix4;
using robots::Vector3;
using robots::Vector6;
using robots::Vector9;

/// xi' = Jbar v + (I - Jbar J) preferred at (base_pose, q); returns `out`. Throws
/// std::runtime_error at a singular J M^-1 J^T. Does not allocate.
const Vector9& null_space_rates(const robots::PlatformModel& model, robots::PlatformData& data,
                                const Vector3& base_pose, const Vector6& q, const Vector6& task,
                                const Vector9& preferred, Vector9& out);

/// Weighted redundancy resolution of the nine coordinates (Visual_Servo's base help):
///   xi' = J# task + (I - J# J) preferred,  J# = W^-1 J^T (J W^-1 J^T + damping^2 I)^-1,
/// with W^-1 = diag(mobility) (large: that coordinate moves readily; the base's entries raised
/// when the target is out of the arm's reach) and damped least squares near singularities. With
/// damping 0 and J of full rank, J xi' = task whatever `preferred` is. Does not allocate.
const Vector9& weighted_rates(const robots::PlatformModel& model, robots::PlatformData& data,
                              const Vector3& base_pose, const Vector6& q, const Vector6& task,
                              const Vector9& mobility, double damping, const Vector9& preferred,
                              Vector9& out);

/// The twist (v, w) that takes `current` to `target` in unit time: position difference and the
/// rotation vector of R_target R_current^T (world frame).
Vector6 pose_error(const Matrix4& target, const Matrix4& current);

class NullSpaceKeeper {
 public:
  explicit NullSpaceKeeper(const robots::PlatformModel& model, double gain_per_s = 20.0);
  /// Keeps the end-effector pose at (base_pose, q) from now on.
  void reset(const Vector3& base_pose, const Vector6& q);
  /// One step of length dt: the base moves with `base_twist_world` (x', y', theta'); returns
  /// the coordinates after the step (the arm's part is the command). Does not allocate.
  const Vector9& step(const Vector3& base_twist_world, double dt);
  /// Sets the base part of the state (a measured or estimated pose replaces the integrated one).
  void set_base(const Vector3& base_pose) { xi_.head<3>() = base_pose; }
  /// Moves the end-effector task: the pose to keep (or to servo onto, at the keeper's gain).
  void set_target(const Matrix4& target) { t0_ = target; }
  /// step(), kept only when the arm's part stays within the joint limits and J M^-1 J^T is
  /// regular; otherwise the coordinates are left as they were and the result is false.
  bool try_step(const Vector3& base_twist_world, double dt);
  const Vector9& coordinates() const { return xi_; }
  const Matrix4& target() const { return t0_; }
  const Vector9& rates() const { return rates_; }

 private:
  const robots::PlatformModel& model_;
  robots::PlatformData data_;
  double gain_;
  Matrix4 t0_ = Matrix4::Identity();
  Vector9 xi_ = Vector9::Zero();
  Vector9 rates_ = Vector9::Zero();
};

}  // namespace mmca::sim
