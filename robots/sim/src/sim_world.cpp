// The world side of SimInterface: the door's physics and sensors at the servo rate, the base's
// behaviors and arbiter at the base rate, the ground-truth statistics, the extra probe columns.
#include <algorithm>
#include <cmath>

#include "mmca/robots/kinematics.hpp"
#include "mmca/sim/sim_interface.hpp"

namespace mmca::sim {

void SimInterface::setup_world() {
  const World& w = *config_.world;
  door_ = std::make_unique<DoorWorld>(w, config_.door);
  const Vector3 limit = config_.base.max_velocity;
  arbiter_ = std::make_unique<runtime::Arbiter>(config_.arbiter, limit);
  const double r = config_.base.radius_m;
  arbiter_->add(make_automaton_behavior(*this, config_.behaviors));
  arbiter_->add(make_avoid_obstacles(*this, w, r, config_.behaviors));
  arbiter_->add(make_move_to_goal(*this, w.goal, config_.behaviors));
  arbiter_->add(make_teleop(config_.script));
  info_.probe_columns.insert(info_.probe_columns.end(), {"door_angle", "gripper", "handle_force"});
  for (const char* b : behavior_names()) {
    for (const char* a : {".vx", ".vy", ".wz"}) info_.probe_columns.push_back(std::string(b) + a);
  }
}

void SimInterface::base_tick(double t_s) {
  arbiter_->tick(t_s);
}

void SimInterface::world_tick(double t_s, Vector6& tau) {
  // The grasp point, its velocity (9-DOF Jacobian times the coordinate rates) and the tool's
  // orientation, all in the world, at the start of this servo step.
  const robots::Matrix69& j = robots::jacobian(model_, pdata_, pose_, plant_.q());
  const Vector3 p = pdata_.ee.topRightCorner<3, 1>();
  const robots::Matrix3 r = pdata_.ee.topLeftCorner<3, 3>();
  robots::Vector9 xid;
  xid << robots::Xr4000Model::base_to_world_velocity(pose_, vel_), plant_.qd();
  const Vector3 v = (j * xid).head<3>();
  const Vector3& f = door_->step(t_s + h_, h_, p, v, r);
  // The handle's force on the arm as joint torques: tau_ext = J_v^T F (arm columns).
  tau += j.block<3, 6>(0, 3).transpose() * f;

  WorldStats& s = wstats_;
  if (door_->max_force() > s.max_handle_force_n) {
    s.max_handle_force_n = door_->max_force();
    s.max_handle_force_t_s = t_s;
  }
  std::string* what = nullptr;
  const double clear =
      base_clearance(*config_.world, door_->angle(), pose_.head<2>(), config_.base.radius_m, what);
  if (clear < s.min_clearance_m) {
    s.min_clearance_m = clear;
    s.min_clearance_t_s = t_s;
  }
  s.collided = s.collided || clear <= 0.0;
  const Vector6& q = plant_.q();
  const Vector6 lo = q - model_.arm().lower_limits();
  const Vector6 hi = model_.arm().upper_limits() - q;
  s.min_joint_margin_rad = std::min({s.min_joint_margin_rad, lo.minCoeff(), hi.minCoeff()});
}

void SimInterface::probe_world(std::span<double> out) const {
  double v[3 + 12];
  v[0] = door_->angle();
  v[1] = door_->gripper_closure();
  v[2] = door_->force().norm();
  for (int b = 0; b < 4; ++b) {
    const auto& t = arbiter_->output(b).twist;
    for (int a = 0; a < 3; ++a) v[3 + 3 * b + a] = t[a];
  }
  for (std::size_t i = 0; i < out.size() && i < 15; ++i) out[i] = v[i];
}

}  // namespace mmca::sim
