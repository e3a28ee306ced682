// The simulated Puma560_XR4000 (interface backend `sim`, the default of `mmca run`).
//
// Arm: the Puma 560's rigid-body dynamics (robots::make_puma560, Corke's parameters) integrated
// with CVODE (arm_plant.hpp) under one PD servo per joint, updated at `servo_rate_hz` (default
// 1 kHz, the Puma controller's joint-servo rate) and held in between:
//   tau = sat( Kp (q_set - q) + Kd (qd_set - qd) + g(q) ),   |tau_i| <= torque_limit_i,
// with Kp = M_ii(q0) wn^2, Kd = 2 zeta wn M_ii(q0) (wn = servo_bandwidth_radps), gravity
// compensation, and the engine's setpoints (arriving at the control rate) extrapolated with
// the velocity between the last two of them for at most 1.5 control periods (after that, when
// no new setpoint came, the last one is held), as a joint servo that receives position and
// velocity setpoints does.
//
// Base: the XR4000, velocity controlled. Its velocity (base frame) follows the command within
// the acceleration limits of robots::Xr4000Params; the command is the scripted disturbance (the
// joystick, base_script.hpp) plus, once the engine has commanded a platform pose, a saturated
// proportional pose controller. The base's inertial forces on the arm are not modelled.
//
// Odometry: the true base pose sampled at `odometry_rate_hz` (+ optional white noise), delivered
// `odometry_delay_s` later. The `platform` sensor channel holds the latest delivered sample,
// stamped with its arrival time.
//
// Channels. Command: arm[6] (rad), platform[3] (m, m, rad; world). Sensors: arm[6] (encoder
// joints, rad), platform[3] (odometry, world), base_cmd[3] (the commanded base twist vx, vy,
// wz in the base frame: known to the host that sends it; stamped with the time it took effect).
// Probe columns (trace): true base pose base_x, base_y, base_th; the true end-effector position
// ee_x, ee_y, ee_z (world, m); the true base twist base_vx, base_vy, base_wz; the latest odometry
// odom_x, odom_y, odom_th.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "mmca/robots/platform.hpp"
#include "mmca/runtime/behavior.hpp"
#include "mmca/runtime/interface.hpp"
#include "mmca/sim/arm_plant.hpp"
#include "mmca/sim/base_behaviors.hpp"
#include "mmca/sim/base_script.hpp"
#include "mmca/sim/door_world.hpp"

namespace mmca::sim {

using robots::Vector3;

struct SimConfig {
  double servo_rate_hz = 1000.0;
  double servo_bandwidth_radps = 40.0;
  double servo_damping = 1.0;
  bool gravity_compensation = true;
  bool setpoint_extrapolation = true;
  /// ASSUMED: the commonly quoted peak joint torques of the Puma 560 (N m).
  Vector6 torque_limit_Nm = (Vector6() << 97.6, 186.4, 89.4, 24.2, 20.1, 21.3).finished();
  bool friction = false;  // the toolbox's viscous + Coulomb friction in the plant
  /// Initial joints (rad): right arm, elbow up, the tool 0.70 m in front of the shoulder and
  /// 0.1 m below it, pointing down. Chosen so that the default scenarios stay reachable with
  /// margin: every joint >= 0.25 rad inside its limits and |sin theta5| >= 0.25 along the
  /// translate and rotate scripts.
  Vector6 q0 = (Vector6() << 0.0, 0.47, -2.75, 0.0, -0.86, 0.0).finished();
  robots::Xr4000Params base;
  Vector3 base_pose0 = Vector3::Zero();
  double base_position_gain = 1.0;  // 1/s, for platform pose commands
  double odometry_rate_hz = 10.0;
  double odometry_delay_s = 0.1;
  double odometry_noise_xy_m = 0.0;
  double odometry_noise_th_rad = 0.0;
  std::uint64_t seed = 1;
  BaseScript script;
  double stall_at_s = std::numeric_limits<double>::infinity();  // stop answering from then on
  ArmPlantOptions plant;
  // ---- the world (sim_world.cpp): with one, the base is behavior-based -------------------
  /// The door world; null: an empty world, the base follows the script and the pose controller.
  std::shared_ptr<const World> world;
  DoorWorldOptions door;
  double base_rate_hz = 10.0;  // the behaviors' and the arbiter's rate
  runtime::ArbiterConfig arbiter;
  BehaviorParams behaviors;
};

/// What the world run measured (ground truth, over the whole run).
struct WorldStats {
  double min_clearance_m = std::numeric_limits<double>::infinity();
  double min_clearance_t_s = 0.0;
  std::string min_clearance_what;
  double max_handle_force_n = 0.0;
  double max_torque_ratio = 0.0;  // max over joints and ticks of |servo torque| / limit
  double max_torque_t_s = 0.0;
  int max_torque_joint = -1;
  double max_handle_force_t_s = 0.0;
  long torque_saturated_ticks = 0;
  double min_joint_margin_rad = std::numeric_limits<double>::infinity();  // to the nearest limit
  bool collided = false;
};

/// Builds a configuration from `key=value` interface options; throws std::invalid_argument
/// naming the key for an unknown key or a bad value. Keys: servo_rate, servo_bandwidth,
/// servo_damping, gravity_compensation (0/1), extrapolation (0/1), friction (0/1),
/// q0 (six comma-separated rad, or qz/qr/qs/qn), base_x, base_y, base_th, odometry_rate (Hz),
/// odometry_delay (s), odometry_noise_xy (m), odometry_noise_th (rad), seed, scenario
/// (none/translate/rotate), speed, leg, pause, start, stall_at (s), rtol, atol.
/// World keys: world (a JSON world file: the door world, the behavior-based base), camera_rate
/// (Hz), camera_latency (s), camera_noise (m), camera_noise_rad (rad), grasp_stiffness (N/m),
/// pull_out_force (N), force_noise (N), base_rate (Hz), arbiter (sum/priority), locked (0/1),
/// behaviors (the arbiter's own JSON file, base_behaviors.hpp: replaces the world's "base").
SimConfig sim_config_from_options(const runtime::InterfaceOptions& options);
/// Puts `world` into c: its robot start, arm start and arbiter configuration.
void apply_world(SimConfig& c, World world);
/// Applies one of the world keys above; false when `key` is not one of them.
bool apply_world_option(SimConfig& c, const std::string& key, const std::string& value);

class SimInterface final : public runtime::Interface, public BaseSensing {
 public:
  explicit SimInterface(SimConfig config = {});

  const runtime::InterfaceInfo& info() const override { return info_; }
  void advance_to(double t_s) override;
  bool read(double t_s, runtime::State& measured) override;
  void write(double t_s, const runtime::State& desired) override;
  void safe_stop(double t_s, std::string_view reason) noexcept override;
  void probe(std::span<double> out) const override;

  // ---- ground truth, for tests and plots --------------------------------------------------
  double t() const { return t_; }
  const Vector6& q() const { return plant_.q(); }
  const Vector6& qd() const { return plant_.qd(); }
  const Vector3& base_pose() const override { return pose_; }
  const Vector3& base_velocity() const { return vel_; }  // base frame
  Vector3 end_effector() const;                          // world, m
  const Vector6& setpoint() const { return q_des_; }
  const Vector6& torque() const { return plant_.torque(); }  // the servo torque held now (N m)
  bool stopped() const { return stopped_; }
  const std::string& stop_reason() const { return stop_reason_; }
  const SimConfig& config() const { return config_; }
  const robots::PlatformModel& model() const { return model_; }
  // ---- the world (null without one) ----------------------------------------------------------
  DoorWorld* door_world() { return door_.get(); }
  const DoorWorld* door_world() const { return door_.get(); }
  const runtime::Arbiter* arbiter() const { return arbiter_.get(); }
  const WorldStats& world_stats() const { return wstats_; }
  // BaseSensing (the behaviors' view)
  double door_angle() const override { return door_ ? door_->angle() : 0.0; }
  bool platform_target(Vector3& target) const override {
    target = target_;
    return have_target_ && !stopped_;
  }
  const Vector6& kp() const { return kp_; }
  const Vector6& kd() const { return kd_; }
  long rhs_evaluations() const { return plant_.rhs_evaluations(); }

  /// The base twist command in effect at t (script + pose controller, saturated).
  Vector3 base_command(double t_s) const;

 private:
  struct OdometrySample {
    double t_meas = 0.0;
    double t_deliver = 0.0;
    Vector3 pose = Vector3::Zero();
  };
  void servo_tick(double t_s);
  void odometry_sample(double t_s);
  void integrate_base(double dt);
  void setup_world();
  void world_tick(double t_s, Vector6& tau);
  void base_tick(double t_s);
  void probe_world(std::span<double> out) const;

  SimConfig config_;
  runtime::InterfaceInfo info_;
  robots::PlatformModel model_;
  mutable robots::PlatformData pdata_;
  robots::ArmData adata_;
  ArmPlant plant_;
  double t_ = 0.0;
  double h_ = 1e-3;
  std::int64_t servo_k_ = 0;
  std::int64_t odom_k_ = 0;
  Vector6 kp_, kd_;
  // setpoint
  Vector6 q_des_, qd_ff_;
  double t_des_ = 0.0;
  double horizon_s_ = 0.0;
  bool have_des_ = false;
  // base
  Vector3 pose_ = Vector3::Zero();
  Vector3 vel_ = Vector3::Zero();
  Vector3 vcmd_ = Vector3::Zero();
  double cmd_since_ = 0.0;  // servo tick at which vcmd_ took its value
  Vector3 target_ = Vector3::Zero();
  bool have_target_ = false;
  // odometry
  std::vector<OdometrySample> ring_;
  std::size_t ring_head_ = 0, ring_tail_ = 0;
  OdometrySample delivered_;
  double last_stamp_read_ = -1.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  bool stopped_ = false;
  std::string stop_reason_;
  // world
  std::unique_ptr<DoorWorld> door_;
  std::unique_ptr<runtime::Arbiter> arbiter_;
  std::int64_t base_k_ = 0;
  WorldStats wstats_;
};

}  // namespace mmca::sim
