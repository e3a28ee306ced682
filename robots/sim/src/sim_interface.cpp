#include "mmca/sim/sim_interface.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mmca/ir/bounds.hpp"
#include "mmca/ir/limits.hpp"
#include "mmca/robots/dynamics.hpp"
#include "mmca/robots/kinematics.hpp"

namespace mmca::sim {

namespace {
constexpr int kArm = 0;  // command and sensor channel indices
constexpr int kPlatform = 1;
constexpr int kBaseCmd = 2;  // sensor only

double wrap_angle(double a) {
  return std::remainder(a, 2.0 * M_PI);
}

bool parse_bool(const std::string& key, const std::string& value) {
  if (value == "1" || value == "true" || value == "on") return true;
  if (value == "0" || value == "false" || value == "off") return false;
  throw std::invalid_argument("sim option " + key + "=" + value + ": expected 0 or 1");
}

// The number options of `--sim KEY=VALUE`: each finite and inside its documented range
// (ir::Bounds), else an error naming the key, the value and the range. The ranges keep the
// simulation meaningful and bounded in cost (servo_rate 1e9 would be 1e9 plant steps per s).
struct NumberOption {
  const char* key;
  ir::Bounds bounds;
  void (*set)(SimConfig&, ScenarioParams&, double);
};

constexpr double kMaxTime = 1e6;  // s
const NumberOption kNumberOptions[] = {
    {"servo_rate",
     {1.0, ir::kMaxRateHz, "Hz"},
     [](SimConfig& c, ScenarioParams&, double v) { c.servo_rate_hz = v; }},
    {"servo_bandwidth",
     {0.0, 1e4, "rad/s", true},
     [](SimConfig& c, ScenarioParams&, double v) { c.servo_bandwidth_radps = v; }},
    {"servo_damping",
     {0.0, 100.0, "", true},
     [](SimConfig& c, ScenarioParams&, double v) { c.servo_damping = v; }},
    {"base_x",
     {-1e3, 1e3, "m"},
     [](SimConfig& c, ScenarioParams&, double v) { c.base_pose0.x() = v; }},
    {"base_y",
     {-1e3, 1e3, "m"},
     [](SimConfig& c, ScenarioParams&, double v) { c.base_pose0.y() = v; }},
    {"base_th",
     {-1e3, 1e3, "rad"},
     [](SimConfig& c, ScenarioParams&, double v) { c.base_pose0.z() = v; }},
    {"odometry_rate",
     {0.01, ir::kMaxRateHz, "Hz"},
     [](SimConfig& c, ScenarioParams&, double v) { c.odometry_rate_hz = v; }},
    {"odometry_delay",
     {0.0, 60.0, "s"},
     [](SimConfig& c, ScenarioParams&, double v) { c.odometry_delay_s = v; }},
    {"odometry_noise_xy",
     {0.0, 10.0, "m"},
     [](SimConfig& c, ScenarioParams&, double v) { c.odometry_noise_xy_m = v; }},
    {"odometry_noise_th",
     {0.0, M_PI, "rad"},
     [](SimConfig& c, ScenarioParams&, double v) { c.odometry_noise_th_rad = v; }},
    {"seed",
     {0.0, 9007199254740992.0, "", false, true},
     [](SimConfig& c, ScenarioParams&, double v) { c.seed = static_cast<std::uint64_t>(v); }},
    {"speed",
     {1e-6, 10.0, "m/s or rad/s"},
     [](SimConfig&, ScenarioParams& sp, double v) { sp.speed = v; }},
    {"leg",
     {0.0, 1e3, "m or rad", true},
     [](SimConfig&, ScenarioParams& sp, double v) { sp.leg = v; }},
    {"pause",
     {0.0, kMaxTime, "s"},
     [](SimConfig&, ScenarioParams& sp, double v) { sp.pause_s = v; }},
    {"start",
     {0.0, kMaxTime, "s"},
     [](SimConfig&, ScenarioParams& sp, double v) { sp.start_s = v; }},
    // A stall at 0 would fault before the automaton ran its first cycle.
    {"stall_at",
     {0.0, kMaxTime, "s", true},
     [](SimConfig& c, ScenarioParams&, double v) { c.stall_at_s = v; }},
    {"rtol", {1e-14, 1.0}, [](SimConfig& c, ScenarioParams&, double v) { c.plant.rtol = v; }},
    {"atol", {1e-20, 1e3}, [](SimConfig& c, ScenarioParams&, double v) { c.plant.atol = v; }},
};
// The door world's sensors and contact (world.hpp): apply_world_option.
const NumberOption kWorldNumberOptions[] = {
    {"camera_rate",
     {0.01, 1e4, "Hz"},
     [](SimConfig& c, ScenarioParams&, double v) { c.door.camera_rate_hz = v; }},
    {"camera_latency",
     {0.0, 10.0, "s"},
     [](SimConfig& c, ScenarioParams&, double v) { c.door.camera_latency_s = v; }},
    {"camera_noise",
     {0.0, 1.0, "m"},
     [](SimConfig& c, ScenarioParams&, double v) { c.door.camera_noise_m = v; }},
    {"camera_noise_rad",
     {0.0, M_PI, "rad"},
     [](SimConfig& c, ScenarioParams&, double v) { c.door.camera_noise_rad = v; }},
    {"grasp_stiffness",
     {0.0, 1e7, "N/m", true},
     [](SimConfig& c, ScenarioParams&, double v) { c.door.grasp_stiffness = v; }},
    {"pull_out_force",
     {0.0, 1e5, "N", true},
     [](SimConfig& c, ScenarioParams&, double v) { c.door.pull_out_force = v; }},
    {"force_noise",
     {0.0, 1e3, "N"},
     [](SimConfig& c, ScenarioParams&, double v) { c.door.force_noise_n = v; }},
    {"base_rate",
     {0.01, ir::kMaxRateHz, "Hz"},
     [](SimConfig& c, ScenarioParams&, double v) { c.base_rate_hz = v; }},
};

template <std::size_t N>
bool apply_number_option(const NumberOption (&table)[N], SimConfig& c, ScenarioParams& sp,
                         const std::string& k, const std::string& v) {
  for (const NumberOption& o : table) {
    if (k != o.key) continue;
    o.set(c, sp, ir::parse_bounded("sim option " + k, v, o.bounds));
    return true;
  }
  return false;
}

robots::Vector6 parse_q0(const std::string& v) {
  robots::Vector6 q;
  if (robots::puma560::named_configuration(v, q)) return q;
  std::stringstream in(v);
  std::string item;
  int i = 0;
  while (std::getline(in, item, ',')) {
    if (i >= 6) throw std::invalid_argument("sim option q0: more than six values");
    q[i++] = ir::parse_bounded("sim option q0", item, {-2.0 * M_PI, 2.0 * M_PI, "rad"});
  }
  if (i != 6)
    throw std::invalid_argument(
        "sim option q0: expected six comma-separated angles (rad) or qz/qr/qs/qn");
  return q;
}

std::string known_options() {
  std::string s =
      "world behaviors q0 scenario gravity_compensation extrapolation friction arbiter locked";
  for (const NumberOption& o : kNumberOptions) s += std::string(" ") + o.key;
  for (const NumberOption& o : kWorldNumberOptions) s += std::string(" ") + o.key;
  return s;
}
}  // namespace

void apply_world(SimConfig& c, World world) {
  c.base_pose0 = world.robot_start;
  if (world.has_q0) c.q0 = world.q0;
  if (!world.base_json.empty()) {
    c.arbiter = runtime::parse_arbiter_config(world.base_json, world.source + ": base");
    check_behavior_names(c.arbiter, world.source + ": base");
  }
  c.world = std::make_shared<const World>(std::move(world));
}

bool apply_world_option(SimConfig& c, const std::string& k, const std::string& v) {
  ScenarioParams unused;
  if (apply_number_option(kWorldNumberOptions, c, unused, k, v)) return true;
  if (k == "arbiter") {
    if (v == "sum")
      c.arbiter.kind = runtime::ArbiterKind::Sum;
    else if (v == "priority")
      c.arbiter.kind = runtime::ArbiterKind::Priority;
    else
      throw std::invalid_argument("sim option arbiter=" + v + ": expected sum or priority");
  } else if (k == "locked") {
    if (!c.world) throw std::invalid_argument("sim option locked: needs a world (world=FILE)");
    World w = *c.world;
    w.door.locked = parse_bool(k, v);
    c.world = std::make_shared<const World>(std::move(w));
  } else {
    return false;
  }
  return true;
}

SimConfig sim_config_from_options(const runtime::InterfaceOptions& options) {
  SimConfig c;
  std::string scenario = "none";
  ScenarioParams sp;
  // The world first: it sets the robot's start, which base_x/base_y/base_th/q0 then override.
  if (auto it = options.find("world"); it != options.end()) apply_world(c, load_world(it->second));
  // The arbiter's own file replaces the world's "base" object (sim option arbiter= still wins).
  if (auto it = options.find("behaviors"); it != options.end()) {
    try {
      c.arbiter = load_behaviors_file(it->second);
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(e.what());
    }
  }
  for (const auto& [k, v] : options) {
    if (k == "world" || k == "behaviors" || apply_world_option(c, k, v) ||
        apply_number_option(kNumberOptions, c, sp, k, v))
      continue;
    if (k == "gravity_compensation")
      c.gravity_compensation = parse_bool(k, v);
    else if (k == "extrapolation")
      c.setpoint_extrapolation = parse_bool(k, v);
    else if (k == "friction")
      c.friction = parse_bool(k, v);
    else if (k == "q0")
      c.q0 = parse_q0(v);
    else if (k == "scenario")
      scenario = v;
    else
      throw std::invalid_argument("unknown sim option '" + k + "' (known: " + known_options() +
                                  ")");
  }
  c.script = BaseScript::named(scenario, sp);
  return c;
}

SimInterface::SimInterface(SimConfig config)
    : config_(std::move(config)),
      model_(robots::make_puma560(), robots::Xr4000Model(config_.base)),
      pdata_(model_),
      adata_(model_.arm()),
      plant_(model_.arm(),
             [&] {
               ArmPlantOptions o = config_.plant;
               o.dynamics.friction = config_.friction;
               return o;
             }()),
      rng_(config_.seed) {
  info_.name = "Puma560_XR4000";
  info_.backend = "sim";
  info_.command = {{"arm", 6, 100.0}, {"platform", 3, 10.0}};
  info_.sensors = {{"arm", 6, config_.servo_rate_hz},
                   {"platform", 3, config_.odometry_rate_hz},
                   {"base_cmd", 3, config_.servo_rate_hz}};
  info_.probe_columns = {"base_x",  "base_y",  "base_th", "ee_x",   "ee_y",   "ee_z",
                         "base_vx", "base_vy", "base_wz", "odom_x", "odom_y", "odom_th"};
  if (!config_.q0.allFinite() || !model_.arm().within_limits(config_.q0)) {
    throw std::invalid_argument("sim: initial joints q0 are outside the Puma 560's joint limits");
  }
  h_ = 1.0 / config_.servo_rate_hz;
  // PD gains from the diagonal of M at the initial pose: each joint a critically damped
  // (servo_damping = 1) second-order loop of natural frequency wn.
  const robots::Matrix6& m = robots::inertia(model_.arm(), adata_, config_.q0);
  const double wn = config_.servo_bandwidth_radps;
  for (int i = 0; i < 6; ++i) {
    kp_[i] = m(i, i) * wn * wn;
    kd_[i] = 2.0 * config_.servo_damping * wn * m(i, i);
  }
  plant_.reset(0.0, config_.q0, Vector6::Zero());
  if (config_.world) setup_world();
  q_des_ = config_.q0;
  qd_ff_.setZero();
  pose_ = config_.base_pose0;
  // Odometry in flight: delay * rate samples, plus slack.
  ring_.resize(
      static_cast<std::size_t>(std::ceil(config_.odometry_delay_s * config_.odometry_rate_hz)) + 8);
  delivered_.pose = pose_;
  if (door_) {
    const robots::Matrix4 ee = robots::fk(model_, pdata_, pose_, config_.q0);
    door_->prime_camera(0.0, ee.topRightCorner<3, 1>(), ee.topLeftCorner<3, 3>());
  }
}

Vector3 SimInterface::base_command(double t_s) const {
  if (stopped_) return Vector3::Zero();
  if (arbiter_) return model_.base().saturate_velocity(arbiter_->command());
  Vector3 v = config_.script.command(t_s);
  if (have_target_) {
    Vector3 e = target_ - pose_;
    e.z() = wrap_angle(e.z());
    const Vector3 world = config_.base_position_gain * e;
    v += robots::Xr4000Model::world_to_base_velocity(pose_, world);
  }
  return model_.base().saturate_velocity(v);
}

void SimInterface::servo_tick(double t_s) {
  Vector6 q_set = q_des_;
  Vector6 qd_set = Vector6::Zero();
  if (have_des_ && config_.setpoint_extrapolation && !stopped_) {
    const double tau = t_s - t_des_;
    // Between setpoints, move on with their velocity; when no new one comes within 1.5
    // periods (the automaton ended, the link stalled), hold the last one commanded.
    if (tau < horizon_s_) {
      q_set += qd_ff_ * tau;
      qd_set = qd_ff_;
    }
  }
  const Vector6& q = plant_.q();
  const Vector6& qd = plant_.qd();
  Vector6 tau = kp_.cwiseProduct(q_set - q) + kd_.cwiseProduct(qd_set - qd);
  if (config_.gravity_compensation) tau += robots::gravity_torque(model_.arm(), adata_, q);
  bool saturated = false;
  for (int i = 0; i < 6; ++i) {
    const double ratio = std::abs(tau[i]) / config_.torque_limit_Nm[i];
    if (ratio > wstats_.max_torque_ratio) {
      wstats_.max_torque_ratio = ratio;
      wstats_.max_torque_t_s = t_s;
      wstats_.max_torque_joint = i;
    }
    saturated = saturated || ratio > 1.0;
    tau[i] = std::clamp(tau[i], -config_.torque_limit_Nm[i], config_.torque_limit_Nm[i]);
  }
  wstats_.torque_saturated_ticks += saturated;
  if (door_) world_tick(t_s, tau);
  plant_.set_torque(tau);

  // Base velocity controller: follow the command within the acceleration limits.
  const Vector3 cmd = base_command(t_s);
  if (cmd != vcmd_) cmd_since_ = t_s;
  vcmd_ = cmd;
  const Vector3& amax = config_.base.max_acceleration;
  for (int i = 0; i < 3; ++i) {
    vel_[i] += std::clamp(vcmd_[i] - vel_[i], -amax[i] * h_, amax[i] * h_);
  }
}

void SimInterface::integrate_base(double dt) {
  // Exact for a constant base-frame twist: the heading turns at wz, the velocity with it.
  const double th0 = pose_.z();
  const double w = vel_.z();
  double s = 0.0;
  double c = 0.0;
  if (std::abs(w * dt) < 1e-9) {
    s = std::cos(th0) * dt;
    c = std::sin(th0) * dt;
  } else {
    const double th1 = th0 + w * dt;
    s = (std::sin(th1) - std::sin(th0)) / w;  // integral of cos
    c = (std::cos(th0) - std::cos(th1)) / w;  // integral of sin
  }
  pose_.x() += vel_.x() * s - vel_.y() * c;
  pose_.y() += vel_.x() * c + vel_.y() * s;
  pose_.z() = th0 + w * dt;
}

void SimInterface::odometry_sample(double t_s) {
  OdometrySample smp;
  smp.t_meas = t_s;
  smp.t_deliver = t_s + config_.odometry_delay_s;
  smp.pose = pose_;
  if (config_.odometry_noise_xy_m > 0.0) {
    smp.pose.x() += config_.odometry_noise_xy_m * gauss_(rng_);
    smp.pose.y() += config_.odometry_noise_xy_m * gauss_(rng_);
  }
  if (config_.odometry_noise_th_rad > 0.0)
    smp.pose.z() += config_.odometry_noise_th_rad * gauss_(rng_);
  if (ring_head_ - ring_tail_ >= ring_.size()) ++ring_tail_;  // cannot happen: sized for the delay
  ring_[ring_head_++ % ring_.size()] = smp;
}

void SimInterface::advance_to(double t_s) {
  constexpr double kEps = 1e-12;
  const double odom_period = 1.0 / config_.odometry_rate_hz;
  while (t_ < t_s - kEps) {
    // The servo tick at t_ runs now, with the setpoint the engine wrote at t_ (ticks are taken
    // lazily so that a command written at a tick instant is used from that tick on).
    if (arbiter_ && t_ >= static_cast<double>(base_k_) / config_.base_rate_hz - kEps) {
      base_tick(t_);
      ++base_k_;
    }
    if (t_ >= static_cast<double>(servo_k_) * h_ - kEps) {
      servo_tick(t_);
      ++servo_k_;
    }
    if (t_ >= static_cast<double>(odom_k_) * odom_period - kEps) {
      odometry_sample(t_);
      ++odom_k_;
    }
    const double t_base = arbiter_ ? static_cast<double>(base_k_) / config_.base_rate_hz : t_s;
    const double t_next = std::min({static_cast<double>(servo_k_) * h_,
                                    static_cast<double>(odom_k_) * odom_period, t_base, t_s});
    plant_.advance_to(t_next);
    integrate_base(t_next - t_);
    t_ = t_next;
  }
  t_ = std::max(t_, t_s);
  if (t_ >= static_cast<double>(odom_k_) * odom_period - kEps) {
    odometry_sample(t_);
    ++odom_k_;
  }
}

bool SimInterface::read(double t_s, runtime::State& measured) {
  if (t_s >= config_.stall_at_s) return false;
  for (int i = 0; i < 6; ++i) measured.at(kArm, i) = plant_.q()[i];
  measured.set_updated(kArm);
  measured.set_stamp(kArm, t_s);
  // Deliver the odometry samples whose delay has passed; the latest one is the sensor value.
  while (ring_tail_ != ring_head_ && ring_[ring_tail_ % ring_.size()].t_deliver <= t_s + 1e-12) {
    delivered_ = ring_[ring_tail_ % ring_.size()];
    ++ring_tail_;
  }
  for (int i = 0; i < 3; ++i) measured.at(kPlatform, i) = delivered_.pose[i];
  measured.set_updated(kPlatform, delivered_.t_deliver != last_stamp_read_);
  measured.set_stamp(kPlatform, delivered_.t_deliver);
  last_stamp_read_ = delivered_.t_deliver;
  // The command in effect from now on, stamped with the time it took effect (a command
  // message carries its time): an estimator can then split a cycle at the switch.
  const Vector3 cmd = base_command(t_s);
  for (int i = 0; i < 3; ++i) measured.at(kBaseCmd, i) = cmd[i];
  measured.set_updated(kBaseCmd);
  measured.set_stamp(kBaseCmd, cmd == vcmd_ ? cmd_since_ : t_s);
  return true;
}

void SimInterface::write(double t_s, const runtime::State& desired) {
  if (stopped_) return;
  if (desired.updated(kArm)) {
    Vector6 q;
    for (int i = 0; i < 6; ++i) q[i] = desired.at(kArm, i);
    const double dt = t_s - t_des_;
    if (have_des_ && dt > 1e-9 && dt < 0.5) {
      qd_ff_ = (q - q_des_) / dt;
      horizon_s_ = 1.5 * dt;
    } else {
      qd_ff_.setZero();
      horizon_s_ = 0.0;
    }
    q_des_ = q;
    t_des_ = t_s;
    have_des_ = true;
  }
  if (desired.updated(kPlatform)) {
    for (int i = 0; i < 3; ++i) target_[i] = desired.at(kPlatform, i);
    have_target_ = true;
  }
}

void SimInterface::safe_stop(double /*t_s*/, std::string_view reason) noexcept {
  if (stopped_) return;
  stopped_ = true;
  // Hold the arm where it is, zero velocity; the base decelerates to rest at its limits.
  q_des_ = plant_.q();
  qd_ff_.setZero();
  horizon_s_ = 0.0;
  have_target_ = false;
  try {
    stop_reason_ = std::string(reason);
  } catch (...) {
  }
}

Vector3 SimInterface::end_effector() const {
  return robots::fk(model_, pdata_, pose_, plant_.q()).topRightCorner<3, 1>();
}

void SimInterface::probe(std::span<double> out) const {
  const Vector3 ee = end_effector();
  const double v[12] = {pose_.x(),
                        pose_.y(),
                        pose_.z(),
                        ee.x(),
                        ee.y(),
                        ee.z(),
                        vel_.x(),
                        vel_.y(),
                        vel_.z(),
                        delivered_.pose.x(),
                        delivered_.pose.y(),
                        delivered_.pose.z()};
  for (std::size_t i = 0; i < out.size() && i < 12; ++i) out[i] = v[i];
  if (door_) probe_world(out.subspan(std::min<std::size_t>(out.size(), 12)));
}

}  // namespace mmca::sim
