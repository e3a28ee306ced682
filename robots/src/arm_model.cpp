#include "mmca/robots/arm_model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "internal.hpp"

namespace mmca::robots {

namespace {

[[noreturn]] void fail(const std::string& model, const std::string& what) {
  throw std::invalid_argument("robot model '" + model + "': " + what);
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

}  // namespace

ArmModel::ArmModel(std::string name, const std::array<ArmLink, kArmDof>& links,
                   const Vector3& gravity_mps2, const Matrix4& base, const Matrix4& tool)
    : name_(std::move(name)), links_(links), gravity_(gravity_mps2), base_(base), tool_(tool) {
  validate_and_precompute();
}

void ArmModel::validate_and_precompute() {
  for (int i = 0; i < kArmDof; ++i) {
    const ArmLink& l = links_[static_cast<std::size_t>(i)];
    const std::string which = "link " + std::to_string(i + 1) + ": ";
    const double scalars[] = {l.dh.a_m,
                              l.dh.alpha_rad,
                              l.dh.d_m,
                              l.dh.offset_rad,
                              l.inertia.mass_kg,
                              l.drive.motor_inertia_kgm2,
                              l.drive.gear_ratio,
                              l.drive.viscous_Nms_per_rad,
                              l.drive.coulomb_pos_Nm,
                              l.drive.coulomb_neg_Nm,
                              l.limit.lower_rad,
                              l.limit.upper_rad};
    for (double v : scalars) {
      if (!std::isfinite(v)) fail(name_, which + "a parameter is not finite (" + num(v) + ")");
    }
    if (!l.inertia.com_m.allFinite() || !l.inertia.inertia_kgm2.allFinite()) {
      fail(name_, which + "centre of mass or inertia is not finite");
    }
    if (l.inertia.mass_kg < 0) fail(name_, which + "mass " + num(l.inertia.mass_kg) + " kg < 0");
    if (l.drive.motor_inertia_kgm2 < 0) {
      fail(name_, which + "motor inertia " + num(l.drive.motor_inertia_kgm2) + " < 0");
    }
    if (l.drive.viscous_Nms_per_rad < 0) {
      fail(name_, which + "viscous friction " + num(l.drive.viscous_Nms_per_rad) + " < 0");
    }
    const Matrix3& in = l.inertia.inertia_kgm2;
    if ((in - in.transpose()).cwiseAbs().maxCoeff() > 1e-12) {
      fail(name_, which + "inertia tensor is not symmetric");
    }
    const Eigen::SelfAdjointEigenSolver<Matrix3> eig(in, Eigen::EigenvaluesOnly);
    if (eig.eigenvalues().minCoeff() < -1e-12) {
      fail(name_, which + "inertia tensor is not positive semidefinite (eigenvalue " +
                      num(eig.eigenvalues().minCoeff()) + ")");
    }
    if (!(l.limit.lower_rad < l.limit.upper_rad)) {
      fail(name_, which + "joint limits [" + num(l.limit.lower_rad) + ", " +
                      num(l.limit.upper_rad) + "] rad are empty");
    }
    cos_alpha_[static_cast<std::size_t>(i)] = std::cos(l.dh.alpha_rad);
    sin_alpha_[static_cast<std::size_t>(i)] = std::sin(l.dh.alpha_rad);
    // Snap the twists that are exact multiples of pi/2 so that cos(pi/2) is 0, not 6e-17.
    for (double* v :
         {&cos_alpha_[static_cast<std::size_t>(i)], &sin_alpha_[static_cast<std::size_t>(i)]}) {
      if (std::abs(*v) < 1e-15) *v = 0.0;
    }
    {
      const double ca = cos_alpha_[static_cast<std::size_t>(i)];
      const double sa = sin_alpha_[static_cast<std::size_t>(i)];
      TwistKind& kind = twist_kind_[static_cast<std::size_t>(i)];
      kind = TwistKind::kGeneral;
      if (ca == 1.0 && sa == 0.0) kind = TwistKind::kZero;
      if (ca == 0.0 && sa == 1.0) kind = TwistKind::kPlusHalfPi;
      if (ca == 0.0 && sa == -1.0) kind = TwistKind::kMinusHalfPi;
    }
    motor_inertia_[static_cast<std::size_t>(i)] =
        l.drive.gear_ratio * l.drive.gear_ratio * l.drive.motor_inertia_kgm2;
  }
  if (!gravity_.allFinite()) fail(name_, "gravity is not finite");
  if (!(detail::rigid_error(base_) <= 1e-9)) fail(name_, "base transform is not a rigid transform");
  if (!(detail::rigid_error(tool_) <= 1e-9)) fail(name_, "tool transform is not a rigid transform");
  tool_is_identity_ = tool_.isIdentity(0);
  base_is_identity_ = base_.isIdentity(0);
}

Vector6 ArmModel::lower_limits() const {
  Vector6 v;
  for (int i = 0; i < kArmDof; ++i) v(i) = link(i).limit.lower_rad;
  return v;
}

Vector6 ArmModel::upper_limits() const {
  Vector6 v;
  for (int i = 0; i < kArmDof; ++i) v(i) = link(i).limit.upper_rad;
  return v;
}

bool ArmModel::within_limits(const Vector6& q, double tol_rad) const {
  for (int i = 0; i < kArmDof; ++i) {
    if (!(q(i) >= link(i).limit.lower_rad - tol_rad && q(i) <= link(i).limit.upper_rad + tol_rad)) {
      return false;
    }
  }
  return true;
}

ArmModel ArmModel::with_base(const Matrix4& base) const {
  return ArmModel(name_, links_, gravity_, base, tool_);
}
ArmModel ArmModel::with_tool(const Matrix4& tool) const {
  return ArmModel(name_, links_, gravity_, base_, tool);
}
ArmModel ArmModel::with_gravity(const Vector3& gravity_mps2) const {
  return ArmModel(name_, links_, gravity_mps2, base_, tool_);
}

ArmData::ArmData(const ArmModel& model) {
  for (auto& f : frame) f = model.base();
  ee = model.base() * model.tool();
  jacobian.setZero();
  tau.setZero();
  inertia.setIdentity();
  gravity.setZero();
  coriolis.setZero();
  qdd.setZero();
  bias.setZero();
  inertia_llt.compute(inertia);
  for (auto* arr : {&omega, &omega_dot, &accel, &force, &torque}) {
    for (auto& v : *arr) v.setZero();
  }
}

}  // namespace mmca::robots
