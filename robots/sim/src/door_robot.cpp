#include "door_robot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mmca::sim::door_detail {

DoorRobot::DoorRobot(SimInterface& sim, const BindContext& b)
    : sim_(sim),
      model_(default_platform_model()),
      data_(model_.arm()),
      pdata_(model_),
      keeper_(model_) {
  try {
    compensation_ = compensation_kind(b.option("compensation", "ik"));
  } catch (const std::invalid_argument& e) {
    throw runtime::BindError(std::string("the door primitives: ") + e.what());
  }
  s_arm_ = runtime::find_channel(b.sensor_channels, "arm");
  s_platform_ = runtime::find_channel(b.sensor_channels, "platform");
  s_cmd_ = runtime::find_channel(b.sensor_channels, "base_cmd");
  c_arm_ = runtime::find_channel(b.command_channels, "arm");
  c_platform_ = runtime::find_channel(b.command_channels, "platform");
  if (s_arm_ < 0 || s_platform_ < 0 || s_cmd_ < 0 || c_arm_ < 0 || c_platform_ < 0)
    throw runtime::BindError(
        "the door primitives need the sim's arm, platform and base_cmd "
        "sensor channels and the arm and platform command channels");
  if (sim.door_world() == nullptr)
    throw runtime::BindError("the door primitives need a world (mmca run --world FILE)");
  EstimatorConfig e;
  e.kind = EstimatorKind::Predict;
  e.latency_s = sim.config().odometry_delay_s;
  e.max_acceleration = model_.base().params().max_acceleration;
  estimator_ = BaseEstimator(e);
  // The comfortable grasp offset: the start configuration's grasp point in the base frame.
  const Matrix4 t = model_.base().mount() * robots::fk(model_.arm(), data_, sim.config().q0);
  offset_ = t.topRightCorner<3, 1>();
  // The joint servo's Kp = M_ii(q0) wn^2: the setpoint's acceleration limit a_i = kTorqueShare
  // tau_max,i / M_ii, so that following it takes a share of the joint's torque limit.
  const double wn2 = sim.config().servo_bandwidth_radps * sim.config().servo_bandwidth_radps;
  for (int i = 0; i < 6; ++i)
    max_accel_[i] = kTorqueShare * sim.config().torque_limit_Nm[i] * wn2 / sim.kp()[i];
}

void DoorRobot::update(const Context& ctx) {
  const State& m = *ctx.measured;
  for (int i = 0; i < 6; ++i) q_[i] = m.at(s_arm_, i);
  const robots::Vector3 odom(m.at(s_platform_, 0), m.at(s_platform_, 1), m.at(s_platform_, 2));
  if (!started_) {
    estimator_.reset(ctx.t, odom);
    started_ = true;
  }
  if (ctx.cycle != last_cycle_ || ctx.t != last_t_) {
    const robots::Vector3 cmd(m.at(s_cmd_, 0), m.at(s_cmd_, 1), m.at(s_cmd_, 2));
    dt_ = ctx.dt;
    estimator_.update(ctx.t, cmd, m.stamp(s_cmd_), m.updated(s_platform_), odom,
                      m.stamp(s_platform_));
    last_cycle_ = ctx.cycle;
    last_t_ = ctx.t;
    world_arm_ = robots::Xr4000Model::base_transform(estimator_.pose()) * model_.base().mount();
    tool_ = world_arm_ * robots::fk(model_.arm(), data_, q_);
    history_[head_ % history_.size()] = {ctx.t, tool_};
    ++head_;
  }
}

const Matrix4& DoorRobot::tool_at(double t) const {
  const std::size_t n = std::min(head_, history_.size());
  for (std::size_t k = 1; k <= n; ++k) {
    const auto& e = history_[(head_ - k) % history_.size()];
    if (e.t <= t + 1e-9 || k == n) return e.tool;
  }
  return tool_;
}

bool DoorRobot::handle(double t, robots::Vector3& p, Vector2& leaf, robots::Vector3* error,
                       double* sample_t) {
  const CameraSample& s = sim_.door_world()->camera(t);
  if (!s.visible || s.t_deliver < 0.0) return false;  // none delivered yet
  const Matrix4& tool = tool_at(s.t_meas);
  const robots::Vector3 e = tool.topLeftCorner<3, 3>() * s.handle_tool;
  p = tool.topRightCorner<3, 1>() + e;
  const robots::Vector3 l = tool.topLeftCorner<3, 3>() * s.leaf_tool;
  leaf = l.head<2>().normalized();
  if (error != nullptr) *error = e;
  if (sample_t != nullptr) *sample_t = s.t_meas;
  return true;
}

Vector2 DoorRobot::normal_towards_robot(const Vector2& leaf, const robots::Vector3& handle) const {
  Vector2 n(-leaf.y(), leaf.x());
  const Vector2 to_robot = tool_.topRightCorner<2, 1>() - handle.head<2>();
  const Vector2 base = estimator_.pose().head<2>() - handle.head<2>();
  if (n.dot(to_robot + base) < 0.0) n = -n;
  return n;
}

bool DoorRobot::solve_arm(const Matrix4& target, State& desired) {
  if (compensation_ == Compensation::NullSpace) return null_space_arm(target, desired);
  const Matrix4 t3 = robots::inverse_transform(world_arm_) * target;
  bool ok = robots::ik_nearest(model_.arm(), t3, q_, work_, result_) == robots::IkStatus::kOk;
  // A solution far from the measured joints is another branch (the target crossed the
  // workspace boundary or a singularity): not a motion for one cycle.
  ok = ok && (result_.q - q_).cwiseAbs().maxCoeff() <= kMaxJointStep;
  if (!cmd_started_) {
    q_cmd_ = q_;
    v_cmd_.setZero();
    cmd_started_ = true;
  }
  // The velocity that reaches the solution in one cycle, but no faster than a stop at the
  // acceleration limit allows (|v| <= sqrt(2 a |d|)); at rest when there is none.
  Vector6 want = Vector6::Zero();
  if (ok)
    for (int i = 0; i < 6; ++i) {
      const double d = result_.q[i] - q_cmd_[i];
      want[i] = std::copysign(
          std::min(std::abs(d) / dt_, std::sqrt(2.0 * max_accel_[i] * std::abs(d))), d);
    }
  step_setpoint(want);
  for (int i = 0; i < 6; ++i) desired.at(c_arm_, i) = q_cmd_[i];
  desired.set_updated(c_arm_);
  return ok;
}

void DoorRobot::step_setpoint(const Vector6& want) {
  Vector6 dv = want - v_cmd_;
  double scale = 1.0;
  for (int i = 0; i < 6; ++i)
    scale = std::min(scale, max_accel_[i] * dt_ / std::max(std::abs(dv[i]), 1e-12));
  v_cmd_ += scale * dv;
  const double fastest = v_cmd_.cwiseAbs().maxCoeff();
  if (fastest > kMaxJointRate) v_cmd_ *= kMaxJointRate / fastest;
  q_cmd_ += v_cmd_ * dt_;
}

bool DoorRobot::null_space_arm(const Matrix4& target, State& desired) {
  const robots::Vector3 pose = estimator_.pose();
  if (!keeper_started_) {
    keeper_.reset(pose, q_);
    keeper_started_ = true;
  }
  keeper_.set_base(pose);
  keeper_.set_target(target);
  // The modelled base velocity (the command through the acceleration limits).
  if (!keeper_.try_step(robots::Xr4000Model::base_to_world_velocity(pose, estimator_.velocity()),
                        dt_))
    return false;
  for (int i = 0; i < 6; ++i) desired.at(c_arm_, i) = keeper_.coordinates()[3 + i];
  desired.set_updated(c_arm_);
  return true;
}

void DoorRobot::suggest_base(const Context& ctx, State& desired, const robots::Vector3& grasp,
                             const Vector2& facing, bool now) {
  if (!now && !ctx.channel_due(c_platform_)) return;
  const double psi = std::atan2(facing.y(), facing.x());
  const Vector2 xy = grasp.head<2>() - rot_z(psi).topLeftCorner<2, 2>() * offset_.head<2>();
  desired.at(c_platform_, 0) = xy.x();
  desired.at(c_platform_, 1) = xy.y();
  // The heading nearest the current one (no full turns).
  const double th = estimator_.pose().z();
  desired.at(c_platform_, 2) = th + std::remainder(psi - th, 2.0 * M_PI);
  desired.set_updated(c_platform_);
}

void DoorRobot::help_with_base(const Context& ctx, State& desired, const Matrix4& target,
                               bool arm_follows) {
  if (!ctx.channel_due(c_platform_)) return;
  constexpr double kStill = 0.02, kTurn = 0.1, kReachBand = 0.15, kTaskGain = 1.5;
  const robots::Vector3 pose = estimator_.pose();
  const double rho = (target.topRightCorner<2, 1>() - world_arm_.topRightCorner<2, 1>()).norm();
  const double out = std::clamp(std::abs(rho - offset_.head<2>().norm()) / kReachBand, 0.0, 1.0);
  robots::Vector9 mobility = robots::Vector9::Ones();
  mobility.head<2>().setConstant(kStill + (1.0 - kStill) * out);
  mobility[2] = kStill + (kTurn - kStill) * out;
  Vector6 task = kTaskGain * pose_error(target, tool_);
  task.tail<3>().setZero();  // position only: the orientation is the arm's
  if (!arm_follows) task[2] = 0.0;
  const double v = task.head<3>().norm();
  if (v > kServoSpeed) task.head<3>() *= kServoSpeed / v;
  weighted_rates(model_, pdata_, pose, q_, task, mobility, 0.05, robots::Vector9::Zero(), rates_);
  const double gain = BehaviorParams{}.automaton_gain;
  for (int i = 0; i < 3; ++i) desired.at(c_platform_, i) = pose[i] + rates_[i] / gain;
  desired.set_updated(c_platform_);
}

}  // namespace mmca::sim::door_detail
