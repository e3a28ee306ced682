// The robot state the three door primitives share (door_primitives.hpp): the base pose estimate,
// the tool's estimated world pose and its history, the arm setpoint from the IK (or the
// null-space mode) of a world-frame grasp target, and the base's suggested pose. Internal to
// mmca::sim (door_robot.cpp, door_primitives.cpp).
#pragma once

#include <array>
#include <cstdint>

#include "mmca/robots/ik.hpp"
#include "mmca/robots/kinematics.hpp"
#include "mmca/sim/base_estimator.hpp"
#include "mmca/sim/door_primitives.hpp"
#include "mmca/sim/stay.hpp"

namespace mmca::sim::door_detail {

using robots::Matrix3;
using robots::Matrix4;
using robots::Vector6;
using runtime::BindContext;
using runtime::Context;
using runtime::State;

constexpr double kServoSpeed = 0.25;   // m/s, the grasp reference's speed limit
constexpr double kMaxJointStep = 0.3;  // rad: an IK solution further away is another branch
constexpr double kMaxJointRate = 1.5;  // rad/s: the arm setpoint's speed limit (every joint)
constexpr double kTorqueShare = 0.5;   // of a joint's torque limit, for the setpoint's acceleration

inline Matrix3 rot_z(double a) {
  return Eigen::AngleAxisd(a, robots::Vector3::UnitZ()).toRotationMatrix();
}

// What the three primitives share: estimator, tool pose history, IK, the base suggestion.
class DoorRobot {
 public:
  DoorRobot(SimInterface& sim, const BindContext& b);

  // This cycle's joints and base estimate, and the tool pose (once per cycle: the nodes of a
  // program share one robot).
  void update(const Context& ctx);

  // The tool's estimated world pose at time t (the newest entry not after t).
  const Matrix4& tool_at(double t) const;

  // The handle (world) and the leaf direction (world, unit, horizontal) from the latest camera
  // sample; false when there is none or the handle is not visible.
  bool handle(double t, robots::Vector3& p, Vector2& leaf, robots::Vector3* error = nullptr,
              double* sample_t = nullptr);

  // The leaf normal towards the robot (the side the camera looks from).
  Vector2 normal_towards_robot(const Vector2& leaf, const robots::Vector3& handle) const;

  // Arm joints for a world-frame grasp target; false without a solution (the setpoint then
  // slows down to rest). The setpoint moves towards the IK solution within kMaxJointRate and
  // max_accel_: near the workspace boundary a small Cartesian step is a large joint step, and a
  // setpoint that jumped there (or stopped at once) would ask the joint servo for several times
  // its torque limits.
  bool solve_arm(const Matrix4& target, State& desired);

  // One cycle of the arm setpoint towards the velocity `want` (rad/s): its change limited to
  // max_accel_ dt (every joint, the direction of the change kept), the velocity to
  // kMaxJointRate (scaled as a whole).
  void step_setpoint(const Vector6& want);

  // The null-space mode (eq. (1), null_space.hpp): the nine coordinates' rates
  // Jbar K e + (I - Jbar J) [v_base; 0] towards the target at the estimated base pose, the arm's
  // part integrated from the last command (the keeper's state, started at the measured joints).
  bool null_space_arm(const Matrix4& target, State& desired);

  // The base pose that puts `grasp` at the comfortable offset, facing along `facing` (unit).
  void suggest_base(const Context& ctx, State& desired, const robots::Vector3& grasp,
                    const Vector2& facing, bool now = false);

  // The base's part of a weighted redundancy resolution of the nine coordinates towards the
  // world-frame `target` (weighted_rates, null_space.hpp) as a platform pose suggestion: the
  // automaton behavior's proportional controller turns (pose - estimate) into a twist, so the
  // suggestion is the estimate plus rates / gain. The base's x, y mobility rises from kStill to 1
  // (its heading's to kTurn) as the target's horizontal distance from the shoulder leaves the
  // arm's comfortable radius by up to kReachBand: within reach the arm does the work, out of it
  // the base. The task is K (target - tool), at most kServoSpeed; while the arm cannot follow
  // (`arm_follows` false: no IK solution) only its horizontal part, which the base can serve.
  void help_with_base(const Context& ctx, State& desired, const Matrix4& target, bool arm_follows);

  robots::Vector3 wrist_force_world() const {
    return tool_.topLeftCorner<3, 3>() * sim_.door_world()->wrist_force();
  }

  DoorWorld& world() { return *sim_.door_world(); }
  const Matrix4& tool() const { return tool_; }

 private:
  struct Entry {
    double t = -1.0;
    Matrix4 tool = Matrix4::Identity();
  };
  SimInterface& sim_;
  const robots::PlatformModel& model_;
  robots::ArmData data_;
  robots::PlatformData pdata_;
  robots::Vector9 rates_ = robots::Vector9::Zero();
  BaseEstimator estimator_;
  int s_arm_ = -1, s_platform_ = -1, s_cmd_ = -1, c_arm_ = -1, c_platform_ = -1;
  bool started_ = false;
  std::uint64_t last_cycle_ = ~0ull;
  double last_t_ = -1.0;
  Vector6 q_ = Vector6::Zero();
  Matrix4 world_arm_ = Matrix4::Identity();
  Matrix4 tool_ = Matrix4::Identity();
  robots::Vector3 offset_ = robots::Vector3::Zero();
  std::array<Entry, 64> history_{};
  std::size_t head_ = 0;
  robots::IkSolutions work_;
  robots::IkResult result_;
  Compensation compensation_ = Compensation::Ik;
  NullSpaceKeeper keeper_;
  bool keeper_started_ = false;
  Vector6 q_cmd_ = Vector6::Zero(), v_cmd_ = Vector6::Zero();  // the arm setpoint, rad, rad/s
  Vector6 max_accel_ = Vector6::Zero();                        // its acceleration limit, rad/s^2
  bool cmd_started_ = false;
  double dt_ = 0.01;
};

}  // namespace mmca::sim::door_detail
