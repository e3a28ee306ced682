#include "mmca/sim/stay.hpp"

#include <algorithm>
#include <stdexcept>

#include "mmca/ir/bounds.hpp"
#include "mmca/robots/kinematics.hpp"
#include "mmca/runtime/registry.hpp"

namespace mmca::sim {

namespace {
constexpr int kUnreachable = 0;

robots::Vector6 arm_of(const runtime::State& s, int c) {
  robots::Vector6 q;
  for (int i = 0; i < 6; ++i) q[i] = s.at(c, i);
  return q;
}
robots::Vector3 vec3_of(const runtime::State& s, int c) {
  return robots::Vector3(s.at(c, 0), s.at(c, 1), s.at(c, 2));
}
}  // namespace

Compensation compensation_kind(const std::string& name) {
  if (name == "ik") return Compensation::Ik;
  if (name == "null_space") return Compensation::NullSpace;
  throw std::invalid_argument("compensation '" + name + "': expected ik or null_space");
}
const char* compensation_name(Compensation c) {
  return c == Compensation::Ik ? "ik" : "null_space";
}

const robots::PlatformModel& default_platform_model() {
  static const robots::PlatformModel model = robots::make_puma560_xr4000();
  return model;
}

Stay::Stay(const robots::PlatformModel& model, const EstimatorConfig& estimator, int sensor_arm,
           int sensor_platform, int sensor_base_cmd, int command_arm, Compensation compensation)
    : model_(model),
      estimator_(estimator),
      s_arm_(sensor_arm),
      s_platform_(sensor_platform),
      s_cmd_(sensor_base_cmd),
      c_arm_(command_arm),
      data_(model.arm()),
      compensation_(compensation),
      keeper_(model) {
  if (estimator.kind != EstimatorKind::None && sensor_base_cmd < 0) {
    throw std::invalid_argument(std::string("Stay: estimator '") + estimator_name(estimator.kind) +
                                "' needs the commanded base twist (sensor channel base_cmd)");
  }
}

void Stay::estimate(const runtime::Context& ctx) {
  const runtime::State& m = *ctx.measured;
  const robots::Vector3 cmd = s_cmd_ >= 0 ? vec3_of(m, s_cmd_) : robots::Vector3::Zero();
  const double since = s_cmd_ >= 0 ? m.stamp(s_cmd_) : ctx.t;
  estimator_.update(ctx.t, cmd, since, m.updated(s_platform_), vec3_of(m, s_platform_),
                    m.stamp(s_platform_));
}

void Stay::enter(const runtime::Context& ctx) {
  const runtime::State& m = *ctx.measured;
  estimator_.reset(ctx.t, vec3_of(m, s_platform_));
  // T0 = T1 T2 T3 at the measured joints.
  const robots::Matrix4 t1 = robots::Xr4000Model::base_transform(estimator_.pose());
  const robots::Matrix4& t3 = robots::fk(model_.arm(), data_, arm_of(m, s_arm_));
  t0_ = t1 * model_.base().mount() * t3;
  unreachable_ = false;
  keeper_.reset(estimator_.pose(), arm_of(m, s_arm_));
}

bool Stay::null_space_cycle(const runtime::Context& ctx, runtime::State& desired) {
  const runtime::State& m = *ctx.measured;
  const robots::Vector3 pose = estimator_.pose();
  // The base's twist (base frame): the estimator's modelled velocity (the command through the
  // acceleration limits), or without a model the command itself.
  const robots::Vector3 cmd = s_cmd_ >= 0 ? vec3_of(m, s_cmd_) : robots::Vector3::Zero();
  const robots::Vector3 v =
      estimator_.config().kind == EstimatorKind::None ? cmd : estimator_.velocity();
  keeper_.set_base(pose);
  if (!keeper_.try_step(robots::Xr4000Model::base_to_world_velocity(pose, v), ctx.dt)) return false;
  const auto& xi = keeper_.coordinates();
  for (int i = 0; i < 6; ++i) desired.at(c_arm_, i) = xi[3 + i];
  desired.set_updated(c_arm_);
  return true;
}

void Stay::desired_state(const runtime::Context& ctx, runtime::State& desired) {
  estimate(ctx);
  if (compensation_ == Compensation::NullSpace) {
    unreachable_ = unreachable_ || !null_space_cycle(ctx, desired);
    return;
  }
  // T3 = (T1 T2)^-1 T0
  const robots::Matrix4 t12 =
      robots::Xr4000Model::base_transform(estimator_.pose()) * model_.base().mount();
  arm_from_world_ = robots::inverse_transform(t12);
  const robots::Matrix4 t3 = arm_from_world_ * t0_;
  last_status_ =
      robots::ik_nearest(model_.arm(), t3, arm_of(*ctx.measured, s_arm_), work_, result_);
  if (last_status_ != robots::IkStatus::kOk) {
    unreachable_ = true;  // hold the last command; jump() reports it
    return;
  }
  for (int i = 0; i < 6; ++i) desired.at(c_arm_, i) = result_.q[i];
  desired.set_updated(c_arm_);
}

int Stay::jump(const runtime::Context& /*ctx*/) {
  return unreachable_ ? kUnreachable : runtime::kNoEvent;
}

runtime::PrimitiveSpec stay_spec() {
  runtime::PrimitiveSpec spec;
  spec.type = "Stay";
  spec.events = {"Unreachable"};
  spec.make = [](const runtime::BindContext& b) -> std::unique_ptr<runtime::Primitive> {
    auto number = [&](const std::string& key, double fallback) {
      const std::string v = b.option(key, "");
      if (v.empty()) return fallback;
      const auto x = ir::parse_finite(v);
      if (!x) throw runtime::BindError("Stay: option " + key + "=" + v + " is not a finite number");
      return *x;
    };
    EstimatorConfig e;
    Compensation compensation = Compensation::Ik;
    try {
      e.kind = estimator_kind(b.option("estimator", "none"));
      compensation = compensation_kind(b.option("compensation", "ik"));
    } catch (const std::invalid_argument& err) {
      throw runtime::BindError(std::string("Stay: ") + err.what());
    }
    e.latency_s = number("estimator_latency", 0.0);
    e.process_xy_mps = number("kalman_process_xy", e.process_xy_mps);
    e.process_th_radps = number("kalman_process_th", e.process_th_radps);
    // Floors keep the innovation covariance invertible for noise-free odometry.
    e.odometry_xy_m = std::max(1e-4, number("kalman_odometry_xy", e.odometry_xy_m));
    e.odometry_th_rad = std::max(1e-4, number("kalman_odometry_th", e.odometry_th_rad));
    const auto& model = default_platform_model();
    e.max_acceleration = model.base().params().max_acceleration;
    const int s_arm = runtime::find_channel(b.sensor_channels, "arm");
    const int s_platform = runtime::find_channel(b.sensor_channels, "platform");
    const int s_cmd = runtime::find_channel(b.sensor_channels, "base_cmd");
    const int c_arm = runtime::find_channel(b.command_channels, "arm");
    if (s_arm < 0 || s_platform < 0 || c_arm < 0) {
      throw runtime::BindError(
          "Stay needs the sensor channels arm[6] and platform[3] and the command channel arm[6]");
    }
    try {
      return std::make_unique<Stay>(model, e, s_arm, s_platform, s_cmd, c_arm, compensation);
    } catch (const std::invalid_argument& err) {
      throw runtime::BindError(err.what());
    }
  };
  return spec;
}

}  // namespace mmca::sim
