// The arm model: a six-joint revolute arm in standard Denavit-Hartenberg form with rigid-body and
// drive-train dynamics, split after Pinocchio into an immutable ArmModel and an ArmData that holds
// every buffer the algorithms (kinematics.hpp, ik.hpp, dynamics.hpp) write into.
//
// make_puma560() builds the Unimation Puma 560 exactly as Peter Corke's Robotics Toolbox `p560`
// (mdl_puma560.m) with no pedestal (d1 = 0); see puma560.cpp for the source of every number.
//
// Conventions (as the toolbox): link i's transform is A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
// with theta_i = q_i + offset_i; joint i turns about z_{i-1}; the inertial parameters of link i are
// given in frame i. World <- tool point is  base * A_1 ... A_6 * tool.
#pragma once

#include <Eigen/Cholesky>
#include <array>
#include <string>

#include "mmca/robots/types.hpp"

namespace mmca::robots {

/// Standard DH parameters of one link (metres, radians).
struct DhLink {
  double a_m = 0;         ///< link length, along x_i
  double alpha_rad = 0;   ///< link twist, about x_i
  double d_m = 0;         ///< link offset, along z_{i-1}
  double offset_rad = 0;  ///< joint angle offset: theta = q + offset
};

/// Rigid-body parameters of one link, all in link frame i.
struct LinkInertia {
  double mass_kg = 0;
  Vector3 com_m = Vector3::Zero();         ///< centre of mass, from the origin of frame i
  Matrix3 inertia_kgm2 = Matrix3::Zero();  ///< inertia tensor about the centre of mass
};

/// Drive train of one joint, referred to the motor side as the toolbox does.
struct Drive {
  double motor_inertia_kgm2 = 0;   ///< Jm (armature inertia at the motor)
  double gear_ratio = 1;           ///< G; only |G| and G^2 enter the dynamics
  double viscous_Nms_per_rad = 0;  ///< B at the motor; at the link it is G^2 B
  double coulomb_pos_Nm = 0;       ///< Tc+ at the motor, used when qd > 0 (link side: |G| Tc+)
  double coulomb_neg_Nm = 0;       ///< Tc- at the motor (negative), used when qd < 0
};

/// Joint range (radians), lower < upper.
struct JointLimit {
  double lower_rad = 0;
  double upper_rad = 0;
};

struct ArmLink {
  DhLink dh;
  LinkInertia inertia;
  Drive drive;
  JointLimit limit;
};

/// Twists the hot loops special-case (every Puma link has one of the first three).
enum class TwistKind { kZero, kPlusHalfPi, kMinusHalfPi, kGeneral };

/// Immutable description of a 6R arm. Construct once, share by const reference.
class ArmModel {
 public:
  /// Validates every number (finite, mass >= 0, symmetric positive semidefinite inertia,
  /// lower < upper limits, rigid base/tool transforms); throws std::invalid_argument naming the
  /// offending link and value.
  ArmModel(std::string name, const std::array<ArmLink, kArmDof>& links,
           const Vector3& gravity_mps2 = Vector3(0, 0, -9.81),
           const Matrix4& base = Matrix4::Identity(), const Matrix4& tool = Matrix4::Identity());

  const std::string& name() const { return name_; }
  const std::array<ArmLink, kArmDof>& links() const { return links_; }
  const ArmLink& link(int i) const { return links_[static_cast<std::size_t>(i)]; }
  /// Gravity acceleration in the world frame (m/s^2); the toolbox's g = 9.81 along -z by default.
  const Vector3& gravity() const { return gravity_; }
  /// World <- frame 0 (the robot's base frame).
  const Matrix4& base() const { return base_; }
  /// Flange (frame 6) <- tool point.
  const Matrix4& tool() const { return tool_; }

  Vector6 lower_limits() const;
  Vector6 upper_limits() const;
  /// True when every joint is within its range, widened by tol_rad.
  bool within_limits(const Vector6& q, double tol_rad = 0) const;

  /// Copies with one part changed (the model itself never changes).
  ArmModel with_base(const Matrix4& base) const;
  ArmModel with_tool(const Matrix4& tool) const;
  ArmModel with_gravity(const Vector3& gravity_mps2) const;

  // Precomputed per link, for the hot loops.
  double cos_alpha(int i) const { return cos_alpha_[static_cast<std::size_t>(i)]; }
  double sin_alpha(int i) const { return sin_alpha_[static_cast<std::size_t>(i)]; }
  bool tool_is_identity() const { return tool_is_identity_; }
  bool base_is_identity() const { return base_is_identity_; }
  TwistKind twist_kind(int i) const { return twist_kind_[static_cast<std::size_t>(i)]; }
  /// Reflected motor inertia G^2 Jm of joint i (kg m^2), added to M's diagonal.
  double reflected_motor_inertia(int i) const {
    return motor_inertia_[static_cast<std::size_t>(i)];
  }

 private:
  void validate_and_precompute();

  std::string name_;
  std::array<ArmLink, kArmDof> links_;
  Vector3 gravity_;
  Matrix4 base_;
  Matrix4 tool_;
  std::array<double, kArmDof> cos_alpha_{};
  std::array<double, kArmDof> sin_alpha_{};
  std::array<double, kArmDof> motor_inertia_{};
  std::array<TwistKind, kArmDof> twist_kind_{};
  bool tool_is_identity_ = true;
  bool base_is_identity_ = true;
};

/// Every buffer an arm algorithm writes. Construct once per model (and per thread); the algorithms
/// then never allocate. Results stay valid until the next call that writes the same member.
struct ArmData {
  explicit ArmData(const ArmModel& model);

  /// world <- frame i, i = 0..6 (frame[0] = base); fk writes the top three rows only, the last
  /// row (0 0 0 1) is set once here by the constructor.
  std::array<Matrix4, kArmDof + 1> frame;
  Matrix4 ee;        ///< world <- tool point = frame[6] * tool
  Matrix6 jacobian;  ///< last Jacobian (see kinematics.hpp for its frame)

  Vector6 tau;       ///< last inverse-dynamics result (N m)
  Matrix6 inertia;   ///< joint-space inertia M(q) (kg m^2), motor inertia included
  Vector6 gravity;   ///< gravity load g(q) (N m)
  Vector6 coriolis;  ///< Coriolis/centrifugal torque C(q, qd) qd (N m)
  Vector6 qdd;       ///< last forward-dynamics result (rad/s^2)
  Vector6 bias;      ///< work: h(q, qd) in forward dynamics
  Eigen::LLT<Matrix6> inertia_llt;

  // Recursive Newton-Euler work arrays, quantities of link i in frame i.
  std::array<double, kArmDof> cos_theta{};
  std::array<double, kArmDof> sin_theta{};
  std::array<Vector3, kArmDof> omega;      ///< angular velocity (rad/s)
  std::array<Vector3, kArmDof> omega_dot;  ///< angular acceleration (rad/s^2)
  std::array<Vector3, kArmDof> accel;      ///< linear acceleration of the origin of frame i (m/s^2)
  std::array<Vector3, kArmDof> force;      ///< inertial force of link i (N)
  std::array<Vector3, kArmDof> torque;     ///< inertial moment of link i about its COM (N m)
};

/// The Puma 560 of Corke's Robotics Toolbox (mdl_puma560.m), no pedestal (d1 = 0),
/// g = 9.81 m/s^2 along -z, base and tool identity.
ArmModel make_puma560();

/// The toolbox's named Puma 560 configurations (rad).
namespace puma560 {
Vector6 qz();  ///< zero angles, the L-shaped pose
Vector6 qr();  ///< ready: arm straight up (0, pi/2, -pi/2, 0, 0, 0)
Vector6 qs();  ///< stretched out along x (0, 0, -pi/2, 0, 0, 0)
Vector6 qn();  ///< nominal, non-singular (0, pi/4, pi, 0, pi/4, 0)
/// Looks up "qz", "qr", "qs" or "qn"; returns false for any other name.
bool named_configuration(const std::string& name, Vector6& q);
}  // namespace puma560

}  // namespace mmca::robots
