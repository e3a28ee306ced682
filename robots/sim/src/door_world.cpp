#include "mmca/sim/door_world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mmca::sim {

using robots::Matrix3;
using robots::Vector3;

DoorWorld::DoorWorld(World world, DoorWorldOptions options)
    : world_(std::move(world)), options_(options), rng_(options.seed) {
  if (!(options_.grasp_stiffness > 0.0) || options_.grasp_damping < 0.0 ||
      !(options_.camera_rate_hz > 0.0) || options_.camera_latency_s < 0.0 ||
      options_.camera_latency_s > 10.0 || options_.camera_noise_m < 0.0 ||
      options_.camera_noise_rad < 0.0 || !(options_.force_cutoff_hz > 0.0) ||
      !(options_.gripper_close_rate > 0.0)) {
    throw std::invalid_argument("door world: invalid grasp, gripper or camera options");
  }
  ring_.resize(
      static_cast<std::size_t>(std::ceil(options_.camera_latency_s * options_.camera_rate_hz)) + 4);
}

const Vector3& DoorWorld::step(double t_s, double h, const Vector3& grasp_p, const Vector3& grasp_v,
                               const Matrix3& world_tool) {
  const DoorParams& d = world_.door;
  const double t0 = t_s - h;
  if (t0 >= static_cast<double>(camera_k_) / options_.camera_rate_hz - 1e-12) {
    camera_sample(t0, grasp_p, world_tool);
    ++camera_k_;
  }
  // The handle and its velocity: p_h(theta), dp_h/dtheta = sign * e_z x (p_h - hinge).
  const Vector3 ph = handle_position(d, angle_);
  const Vector2 arm = ph.head<2>() - d.hinge;
  const Vector3 dp(-d.opening_sign * arm.y(), d.opening_sign * arm.x(), 0.0);
  const Vector3 vh = dp * rate_;

  // Gripper: the fingers follow the command; they catch the handle when they close near it.
  const double before = closure_;
  closure_ += std::clamp(gripper_cmd_ - closure_, -options_.gripper_close_rate * h,
                         options_.gripper_close_rate * h);
  if (!held_ && before < options_.firm_closure && closure_ >= options_.firm_closure &&
      (ph - grasp_p).norm() <= options_.capture_radius) {
    held_ = true;
  }
  if (held_ && gripper_cmd_ < 0.5) held_ = false;  // opened

  force_.setZero();
  if (held_)
    force_ = options_.grasp_stiffness * (ph - grasp_p) + options_.grasp_damping * (vh - grasp_v);
  const double f = force_.norm();
  if (held_ && f > options_.pull_out_force) {
    held_ = false;  // pulled out of the fingers
    ++grip_losses_;
    force_.setZero();
  }
  max_force_ = std::max(max_force_, force_.norm());
  // The generalized force on the door of the force -F_g on the handle.
  const double tau = -force_.dot(dp);
  const double r = arm.norm();
  const Vector3 radial_dir(arm.x() / r, arm.y() / r, 0.0);
  radial_ = -force_.dot(radial_dir);  // on the handle, outward from the hinge positive
  tangential_ = tau / r;
  if (latched_ && !d.locked && tangential_ > d.latch_force) latched_ = false;
  if (!latched_) {
    // Semi-implicit Euler: rate first, then the angle with the new rate.
    rate_ += h * (tau - d.damping * rate_) / d.inertia;
    angle_ += h * rate_;
    if (angle_ < 0.0) {
      angle_ = 0.0;
      rate_ = std::max(rate_, 0.0);
    } else if (angle_ > d.max_angle) {
      angle_ = d.max_angle;
      rate_ = std::min(rate_, 0.0);
    }
  }
  // Wrist force sensor (tool frame): a first-order low-pass of the true force, plus noise.
  const Vector3 f_tool = world_tool.transpose() * force_;
  const double a = 1.0 - std::exp(-2.0 * M_PI * options_.force_cutoff_hz * h);
  force_meas_ += a * (f_tool - force_meas_);
  if (options_.force_noise_n > 0.0) {
    for (int i = 0; i < 3; ++i) force_meas_[i] += a * options_.force_noise_n * gauss_(rng_);
  }
  return force_;
}

void DoorWorld::camera_sample(double t_s, const Vector3& grasp_p, const Matrix3& world_tool) {
  CameraSample s;
  s.t_meas = t_s;
  s.t_deliver = t_s + options_.camera_latency_s;
  const Vector3 ph = handle_position(world_.door, angle_);
  Vector3 rel = ph - grasp_p;
  s.visible = rel.norm() <= options_.camera_max_range_m;
  const Vector2 l2 = leaf_direction(world_.door, angle_);  // hinge -> handle side
  double yaw = std::atan2(l2.y(), l2.x());
  if (options_.camera_noise_m > 0.0) {
    for (int i = 0; i < 3; ++i) rel[i] += options_.camera_noise_m * gauss_(rng_);
  }
  if (options_.camera_noise_rad > 0.0) yaw += options_.camera_noise_rad * gauss_(rng_);
  s.handle_tool = world_tool.transpose() * rel;
  s.leaf_tool = world_tool.transpose() * Vector3(std::cos(yaw), std::sin(yaw), 0.0);
  if (head_ - tail_ >= ring_.size()) ++tail_;
  ring_[head_++ % ring_.size()] = s;
}

const CameraSample& DoorWorld::camera(double t_s) {
  while (tail_ != head_ && ring_[tail_ % ring_.size()].t_deliver <= t_s + 1e-12) {
    delivered_ = ring_[tail_ % ring_.size()];
    ++tail_;
  }
  return delivered_;
}

}  // namespace mmca::sim
