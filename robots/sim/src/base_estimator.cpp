#include "mmca/sim/base_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mmca::sim {

EstimatorKind estimator_kind(const std::string& name) {
  if (name == "none") return EstimatorKind::None;
  if (name == "predict") return EstimatorKind::Predict;
  if (name == "kalman") return EstimatorKind::Kalman;
  throw std::invalid_argument("unknown estimator '" + name +
                              "' (expected none, predict or kalman)");
}

const char* estimator_name(EstimatorKind kind) {
  switch (kind) {
    case EstimatorKind::None:
      return "none";
    case EstimatorKind::Predict:
      return "predict";
    case EstimatorKind::Kalman:
      return "kalman";
  }
  return "?";
}

BaseEstimator::BaseEstimator(const EstimatorConfig& config) : config_(config), ring_(kHistory) {}

void BaseEstimator::reset(double t_s, const Vector3& pose) {
  t_ = t_s;
  pose_ = pose;
  odom_ = pose;
  vel_.setZero();
  cmd_.setZero();
  p_ = Matrix3::Zero();
  p_.diagonal() << config_.odometry_xy_m * config_.odometry_xy_m,
      config_.odometry_xy_m * config_.odometry_xy_m,
      config_.odometry_th_rad * config_.odometry_th_rad;
  count_ = 0;
  ring_[0] = {t_s, pose_, vel_, cmd_, p_};
  count_ = 1;
}

void BaseEstimator::propagate(Vector3& pose, Vector3& vel, Matrix3& p, const Vector3& cmd,
                              double dt) const {
  if (dt <= 0.0) return;
  // The base's velocity controller: each axis moves toward the command at its acceleration
  // limit. Four substeps; in each the velocity is integrated exactly per axis (a ramp that may
  // reach the command) and the heading at the substep's midpoint rotates it into the world.
  constexpr int kSub = 4;
  const double h = dt / kSub;
  const double q_xy = config_.process_xy_mps * config_.process_xy_mps;
  const double q_th = config_.process_th_radps * config_.process_th_radps;
  for (int s = 0; s < kSub; ++s) {
    Vector3 mean_v;
    for (int i = 0; i < 3; ++i) {
      const double a = config_.max_acceleration[i];
      const double gap = cmd[i] - vel[i];
      const double reach = std::abs(gap) / a;  // time to reach the command
      if (reach >= h) {
        const double v1 = vel[i] + std::copysign(a * h, gap);
        mean_v[i] = 0.5 * (vel[i] + v1);
        vel[i] = v1;
      } else {
        mean_v[i] = (0.5 * (vel[i] + cmd[i]) * reach + cmd[i] * (h - reach)) / h;
        vel[i] = cmd[i];
      }
    }
    const double th_mid = pose.z() + 0.5 * mean_v.z() * h;
    const double c = std::cos(th_mid);
    const double sn = std::sin(th_mid);
    pose.x() += (c * mean_v.x() - sn * mean_v.y()) * h;
    pose.y() += (sn * mean_v.x() + c * mean_v.y()) * h;
    pose.z() += mean_v.z() * h;
    if (config_.kind == EstimatorKind::Kalman) {
      // Linearised about the heading: d(x, y)/d theta of the rotated displacement.
      Matrix3 f = Matrix3::Identity();
      f(0, 2) = (-sn * mean_v.x() - c * mean_v.y()) * h;
      f(1, 2) = (c * mean_v.x() - sn * mean_v.y()) * h;
      p = f * p * f.transpose();
      p(0, 0) += q_xy * h;
      p(1, 1) += q_xy * h;
      p(2, 2) += q_th * h;
    }
  }
}

void BaseEstimator::correct(const Vector3& z, double t_m) {
  // The newest history entry at or before t_m (or the oldest kept).
  const std::size_t oldest = count_ > kHistory ? count_ - kHistory : 0;
  std::size_t j = count_ - 1;
  while (j > oldest && ring_[j % kHistory].t > t_m) --j;
  Entry e = ring_[j % kHistory];
  Vector3 pose = e.pose;
  Vector3 vel = e.vel;
  Matrix3 p = e.p;
  // From the entry to the measurement time, under the command held there.
  const double to_meas = std::max(0.0, t_m - e.t);
  propagate(pose, vel, p, e.cmd, to_meas);
  if (config_.kind == EstimatorKind::Predict) {
    pose = z;  // the measurement is the truth at t_m; only the velocity model carries it on
  } else {
    Matrix3 r = Matrix3::Zero();
    r.diagonal() << config_.odometry_xy_m * config_.odometry_xy_m,
        config_.odometry_xy_m * config_.odometry_xy_m,
        config_.odometry_th_rad * config_.odometry_th_rad;
    Vector3 innovation = z - pose;
    innovation.z() = std::remainder(innovation.z(), 2.0 * M_PI);
    const Matrix3 k = p * (p + r).inverse();
    pose += k * innovation;
    p = (Matrix3::Identity() - k) * p;
  }
  // Re-propagate to now through the stored commands, rewriting the history after t_m.
  double t = std::max(t_m, e.t);
  for (std::size_t i = j + 1; i < count_; ++i) {
    Entry& next = ring_[i % kHistory];
    const Vector3& cmd = (i == j + 1) ? e.cmd : ring_[(i - 1) % kHistory].cmd;
    propagate(pose, vel, p, cmd, next.t - t);
    t = next.t;
    next.pose = pose;
    next.vel = vel;
    next.p = p;
  }
  pose_ = pose;
  vel_ = vel;
  p_ = p;
}

void BaseEstimator::update(double t_s, const Vector3& command, double command_since_s,
                           bool new_odometry, const Vector3& odometry, double arrival_s) {
  if (config_.kind == EstimatorKind::None) {
    t_ = t_s;
    if (new_odometry) odom_ = odometry;
    pose_ = odom_;
    return;
  }
  // Dead-reckon from the last cycle: the old command up to the switch, if it switched within
  // the cycle (an entry marks the switch, for re-propagation after a late measurement)...
  if (command != cmd_ && command_since_s > t_ && command_since_s < t_s) {
    propagate(pose_, vel_, p_, cmd_, command_since_s - t_);
    t_ = command_since_s;
    cmd_ = command;
    ring_[count_ % kHistory] = {t_, pose_, vel_, cmd_, p_};
    ++count_;
  }
  // ...then the command in effect.
  propagate(pose_, vel_, p_, cmd_, t_s - t_);
  t_ = t_s;
  cmd_ = command;
  ring_[count_ % kHistory] = {t_s, pose_, vel_, cmd_, p_};
  ++count_;
  if (new_odometry) {
    correct(odometry, arrival_s - config_.latency_s);
    // The entry of this cycle now holds the corrected state.
    ring_[(count_ - 1) % kHistory].pose = pose_;
    ring_[(count_ - 1) % kHistory].vel = vel_;
    ring_[(count_ - 1) % kHistory].p = p_;
  }
}

}  // namespace mmca::sim
