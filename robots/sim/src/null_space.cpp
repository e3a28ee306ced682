#include "mmca/sim/null_space.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <stdexcept>

namespace mmca::sim {

const Vector9& null_space_rates(const robots::PlatformModel& model, robots::PlatformData& data,
                                const Vector3& base_pose, const Vector6& q, const Vector6& task,
                                const Vector9& preferred, Vector9& out) {
  robots::dynamically_consistent_inverse(model, data, base_pose, q);
  out.noalias() = data.jbar * task;
  out.noalias() += data.null_projector * preferred;
  return out;
}

const Vector9& weighted_rates(const robots::PlatformModel& model, robots::PlatformData& data,
                              const Vector3& base_pose, const Vector6& q, const Vector6& task,
                              const Vector9& mobility, double damping, const Vector9& preferred,
                              Vector9& out) {
  const robots::Matrix69& j = robots::jacobian(model, data, base_pose, q);
  const robots::Matrix96 wjt = mobility.asDiagonal() * j.transpose();
  robots::Matrix6 a = j * wjt;
  a.diagonal().array() += damping * damping;
  const Eigen::LDLT<robots::Matrix6> ldlt(a);
  const robots::Matrix96 jsharp = wjt * ldlt.solve(robots::Matrix6::Identity());
  out.noalias() = jsharp * task;
  const Vector9 jp = preferred - jsharp * (j * preferred);
  out += jp;
  return out;
}

Vector6 pose_error(const Matrix4& target, const Matrix4& current) {
  Vector6 e;
  e.head<3>() = target.topRightCorner<3, 1>() - current.topRightCorner<3, 1>();
  const robots::Matrix3 r =
      target.topLeftCorner<3, 3>() * current.topLeftCorner<3, 3>().transpose();
  const Eigen::AngleAxisd aa(r);
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

NullSpaceKeeper::NullSpaceKeeper(const robots::PlatformModel& model, double gain_per_s)
    : model_(model), data_(model), gain_(gain_per_s) {}

void NullSpaceKeeper::reset(const Vector3& base_pose, const Vector6& q) {
  xi_ = robots::platform_coordinates(base_pose, q);
  t0_ = robots::fk(model_, data_, base_pose, q);
  rates_.setZero();
}

const Vector9& NullSpaceKeeper::step(const Vector3& base_twist_world, double dt) {
  // Midpoint rule: rates at the start, then again at the half step, applied over dt.
  Vector9 preferred = Vector9::Zero();
  preferred.head<3>() = base_twist_world;
  auto rates_at = [&](const Vector9& xi, Vector9& out) {
    const Vector3 b = xi.head<3>();
    const Vector6 q = xi.tail<6>();
    const Vector6 e = pose_error(t0_, robots::fk(model_, data_, b, q));
    null_space_rates(model_, data_, b, q, gain_ * e, preferred, out);
  };
  Vector9 k1, k2;
  rates_at(xi_, k1);
  const Vector9 mid = xi_ + 0.5 * dt * k1;
  rates_at(mid, k2);
  rates_ = k2;
  xi_ += dt * k2;
  return xi_;
}

bool NullSpaceKeeper::try_step(const Vector3& base_twist_world, double dt) {
  const Vector9 before = xi_;
  try {
    step(base_twist_world, dt);
  } catch (const std::runtime_error&) {  // a singular J M^-1 J^T: nothing was changed
    return false;
  }
  const Vector6 q = xi_.tail<6>();
  if (xi_.allFinite() && model_.arm().within_limits(q)) return true;
  xi_ = before;
  return false;
}

}  // namespace mmca::sim
