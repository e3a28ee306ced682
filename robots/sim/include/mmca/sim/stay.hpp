// Stay, the primitive of the seed paper's experiment (section 5): keep the end-effector
// stationary in the world while the base is moved by something else (the joystick, another
// behavior).
//
//   enter:  T0 = T1 T2 T3, with T1 the base pose (world <- base), T2 the constant, purely
//           translational mount (base <- arm frame 0, the height of the XR4000) and T3 the arm's
//           forward kinematics at the measured joints (arm frame 0 <- tool).
//   cycle:  T3 = (T1 T2)^-1 T0 with T1 from the latest odometry (through the chosen estimator,
//           base_estimator.hpp), then the closed-form inverse kinematics, taking the branch
//           nearest the current joints, gives the desired joint angles.
// With compensation = null_space (the seed paper's eq. (1), null_space.hpp) the cycle instead
// resolves the nine coordinates' rates xi' = Jbar (K e) + (I - Jbar J) [v_base; 0] (e the pose
// error of T0 against T1(est) T2 T3(q_cmd), v_base the commanded base twist in the world) and
// integrates the arm's part into the command: the arm moves only in the motions that keep the
// end-effector where it is, weighted by the platform's inertia, and the error feedback K e
// (20/s) takes up what the base did differently from the projection.
// Contract (declared in examples/stay/stay_lib.mmca): no parameters; one event, Unreachable
// (sensor-driven: T3 has no inverse-kinematics solution within the joint limits; null_space:
// J M^-1 J^T singular or a joint limit). Primitive options
// (AutomatonOptions::primitive_options): compensation = ik|null_space, estimator =
// none|predict|kalman, estimator_latency (s, the known odometry latency), kalman_process_xy,
// kalman_process_th, kalman_odometry_xy, kalman_odometry_th.
#pragma once

#include <memory>

#include "mmca/robots/ik.hpp"
#include "mmca/robots/platform.hpp"
#include "mmca/runtime/primitive.hpp"
#include "mmca/sim/base_estimator.hpp"
#include "mmca/sim/null_space.hpp"

namespace mmca::sim {

/// How a primitive keeps the end-effector's world pose while the base moves: closed-form IK at
/// the estimated base pose (ik), or the null-space resolution of eq. (1) (null_space).
enum class Compensation { Ik, NullSpace };
/// "ik" or "null_space"; throws std::invalid_argument otherwise.
Compensation compensation_kind(const std::string& name);
const char* compensation_name(Compensation c);

class Stay final : public runtime::Primitive {
 public:
  /// Channel indices: arm and platform in both layouts, base_cmd among the sensors (-1: none,
  /// then only the `none` estimator is possible).
  Stay(const robots::PlatformModel& model, const EstimatorConfig& estimator, int sensor_arm,
       int sensor_platform, int sensor_base_cmd, int command_arm,
       Compensation compensation = Compensation::Ik);

  void enter(const runtime::Context& ctx) override;
  void desired_state(const runtime::Context& ctx, runtime::State& desired) override;
  int jump(const runtime::Context& ctx) override;

  const robots::Matrix4& target() const { return t0_; }
  const BaseEstimator& estimator() const { return estimator_; }
  robots::IkStatus last_status() const { return last_status_; }

 private:
  void estimate(const runtime::Context& ctx);
  bool null_space_cycle(const runtime::Context& ctx, runtime::State& desired);

  const robots::PlatformModel& model_;
  BaseEstimator estimator_;
  int s_arm_, s_platform_, s_cmd_, c_arm_;
  robots::ArmData data_;
  robots::IkSolutions work_;
  robots::IkResult result_;
  robots::Matrix4 t0_ = robots::Matrix4::Identity();
  robots::Matrix4 arm_from_world_ = robots::Matrix4::Identity();
  robots::IkStatus last_status_ = robots::IkStatus::kOk;
  bool unreachable_ = false;
  Compensation compensation_;
  NullSpaceKeeper keeper_;
};

/// The registry entry: type "Stay", no parameters, events {Unreachable}.
runtime::PrimitiveSpec stay_spec();

/// The Puma 560 on the XR4000 with default parameters, shared by Stay instances.
const robots::PlatformModel& default_platform_model();

}  // namespace mmca::sim
