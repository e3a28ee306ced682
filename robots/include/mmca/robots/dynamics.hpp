// Arm dynamics as free functions on (ArmModel, ArmData):
//
//   tau = M(q) qdd + C(q, qd) qd + g(q) [+ friction(qd)]
//
// computed by the recursive Newton-Euler algorithm in link frames (Luh, Walker & Paul 1980, in the
// standard-DH form of Corke's rne). The motor inertia is part of the model as the toolbox has it:
// each joint adds G^2 Jm qdd to tau, so M carries G^2 Jm on its diagonal. Friction (on request) is
// the toolbox's: viscous G^2 B qd plus Coulomb |G| Tc+ (qd > 0) or |G| Tc- (qd < 0), referred to
// the link. Gravity is model.gravity() in the world frame, rotated into the robot base frame.
// Torques in N m; q, qd, qdd in rad, rad/s, rad/s^2. None of these allocates; each throws
// std::invalid_argument on non-finite input.
#pragma once

#include "mmca/robots/arm_model.hpp"

namespace mmca::robots {

struct DynamicsOptions {
  bool gravity = true;        ///< include g(q)
  bool friction = false;      ///< include viscous and Coulomb friction
  bool motor_inertia = true;  ///< include G^2 Jm qdd
};

/// Inverse dynamics: the joint torques that produce qdd at (q, qd). Returns data.tau.
const Vector6& rne(const ArmModel& model, ArmData& data, const Vector6& q, const Vector6& qd,
                   const Vector6& qdd, const DynamicsOptions& options = {});

/// Joint-space inertia matrix M(q), symmetric positive definite, G^2 Jm on the diagonal.
/// Columns by unit-acceleration RNE (Walker & Orin 1982, method 1). Returns data.inertia.
const Matrix6& inertia(const ArmModel& model, ArmData& data, const Vector6& q);

/// Gravity load g(q) = rne(q, 0, 0): the torque that holds the arm still. Returns data.gravity.
const Vector6& gravity_torque(const ArmModel& model, ArmData& data, const Vector6& q);

/// Coriolis and centrifugal torque C(q, qd) qd = rne(q, qd, 0) without gravity. Returns
/// data.coriolis.
const Vector6& coriolis(const ArmModel& model, ArmData& data, const Vector6& q, const Vector6& qd);

/// The torque the drives spend on friction at qd (link side, N m): G^2 B qd + |G| Tc(sign qd).
Vector6 friction_torque(const ArmModel& model, const Vector6& qd);

/// Forward dynamics: qdd = M(q)^-1 (tau - C(q, qd) qd - g(q) [- friction]), by a Cholesky
/// factorisation of M. Returns data.qdd.
const Vector6& forward_dynamics(const ArmModel& model, ArmData& data, const Vector6& q,
                                const Vector6& qd, const Vector6& tau,
                                const DynamicsOptions& options = {});

}  // namespace mmca::robots
