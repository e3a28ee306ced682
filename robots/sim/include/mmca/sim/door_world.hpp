// The door world's physics and sensors, stepped by the simulator at its servo rate.
//
// Door: one rotational degree of freedom, the angle theta about the hinge,
//   I theta'' = tau_handle - b theta',   0 <= theta <= max_angle (inelastic stops),
// held at 0 by the latch until the handle's pull produces a torque above latch_force * r (the
// latch then stays open; a locked latch never opens). tau_handle = F_h . dp_h/dtheta is the
// generalized force of the force F_h on the handle.
//
// Grasp: while the gripper holds the handle, handle and grasp point are tied by a stiff
// spring-damper, F_g = K (p_h - p_g) + D (v_h - v_g) on the gripper and -F_g on the handle, so
// that a pull along a wrong arc gives a radial force (taken by the hinge) instead of motion.
// The simulator puts F_g on the arm as joint torques J_v^T F_g. A grasp is a point contact (the
// handle may turn in the fingers about the vertical).
//
// Gripper: the closure c in [0, 1] follows the command at `close_rate`; when it reaches
// `firm_closure` with the handle within `capture_radius` of the grasp point, the fingers hold
// it; the grip detector (closure and force) reports a firm grip while they hold. A force above
// `pull_out_force` pulls the handle out of the fingers (the grip is lost; they close on
// nothing).
//
// Camera (on the wrist): at `rate_hz` it samples the handle's position relative to the grasp
// point and the leaf's direction (hinge -> handle side), both in the tool frame, delivered
// `latency_s` later with white noise (position, m; direction, rad about the vertical); the
// handle is visible within `max_range_m`. Wrist force: the force on the gripper in the tool
// frame through a first-order low-pass (`force_cutoff_hz`) with white noise.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "mmca/robots/types.hpp"
#include "mmca/sim/world.hpp"

namespace mmca::sim {

struct DoorWorldOptions {
  double grasp_stiffness = 3000.0;  // N/m
  double grasp_damping = 60.0;      // N s/m
  double capture_radius = 0.015;    // m
  double pull_out_force = 120.0;    // N
  double gripper_close_rate = 2.0;  // 1/s (the device; faster than the primitive's ramp)
  double firm_closure = 0.95;
  double camera_rate_hz = 25.0;
  double camera_latency_s = 0.04;
  double camera_noise_m = 0.0;
  double camera_noise_rad = 0.0;
  double camera_max_range_m = 3.0;
  double force_cutoff_hz = 30.0;
  double force_noise_n = 0.0;
  std::uint64_t seed = 7;
};

struct CameraSample {
  double t_meas = -1.0;     // s
  double t_deliver = -1.0;  // s
  bool visible = false;
  robots::Vector3 handle_tool = robots::Vector3::Zero();  // handle - grasp point, tool frame
  robots::Vector3 leaf_tool = robots::Vector3::Zero();    // unit leaf direction, tool frame
};

class DoorWorld {
 public:
  DoorWorld(World world, DoorWorldOptions options);

  /// One servo step of length h (s) ending at t_s: the grasp point's world position, velocity
  /// and the tool's orientation (world <- tool) at the step's start. Returns the force on the
  /// gripper (world, N), held over the step. Does not allocate.
  const robots::Vector3& step(double t_s, double h, const robots::Vector3& grasp_p,
                              const robots::Vector3& grasp_v, const robots::Matrix3& world_tool);

  /// The camera streams before the run starts: the sample it took `latency` before t_s, with
  /// the robot at rest at the given grasp pose, delivered at t_s (so a primitive entered at the
  /// first cycle sees the handle, as on the robot).
  void prime_camera(double t_s, const robots::Vector3& grasp_p, const robots::Matrix3& world_tool) {
    camera_sample(t_s - options_.camera_latency_s, grasp_p, world_tool);
  }

  // ---- device and sensor access (the primitives' view) ------------------------------------
  /// Gripper command: target closure in [0, 1].
  void command_gripper(double closure) { gripper_cmd_ = std::clamp(closure, 0.0, 1.0); }
  double gripper_command() const { return gripper_cmd_; }
  double gripper_closure() const { return closure_; }
  /// The grip detector: the fingers closed firmly on the handle.
  bool grip() const { return held_ && closure_ >= options_.firm_closure; }
  /// The latest camera sample delivered by t_s.
  const CameraSample& camera(double t_s);
  /// The wrist force estimate (tool frame, N): the force the handle exerts on the gripper.
  const robots::Vector3& wrist_force() const { return force_meas_; }

  // ---- ground truth --------------------------------------------------------------------------
  const World& world() const { return world_; }
  const DoorWorldOptions& options() const { return options_; }
  double angle() const { return angle_; }
  double rate() const { return rate_; }
  bool latched() const { return latched_; }
  bool held() const { return held_; }
  robots::Vector3 handle() const { return handle_position(world_.door, angle_); }
  const robots::Vector3& force() const { return force_; }  // on the gripper, world, N
  double max_force() const { return max_force_; }
  /// Radial / tangential components of the last handle force about the true hinge (N).
  double radial_force() const { return radial_; }
  double tangential_force() const { return tangential_; }
  int grip_losses() const { return grip_losses_; }

 private:
  void camera_sample(double t_s, const robots::Vector3& grasp_p, const robots::Matrix3& world_tool);

  World world_;
  DoorWorldOptions options_;
  double angle_ = 0.0, rate_ = 0.0;
  bool latched_ = true;
  bool held_ = false;
  double gripper_cmd_ = 0.0, closure_ = 0.0;
  robots::Vector3 force_ = robots::Vector3::Zero();
  robots::Vector3 force_meas_ = robots::Vector3::Zero();
  double max_force_ = 0.0, radial_ = 0.0, tangential_ = 0.0;
  int grip_losses_ = 0;
  std::int64_t camera_k_ = 0;
  std::vector<CameraSample> ring_;
  std::size_t head_ = 0, tail_ = 0;
  CameraSample delivered_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

}  // namespace mmca::sim
