// Estimators of the base pose for Stay: what the seed paper's conclusion asks for ("the problem
// concerning state estimation needs to be addressed"). The odometry arrives late (a known
// latency) and seldom (its own rate); the commanded base twist is known at once.
//
//   none     the latest odometry as it is (the paper's experiment);
//   predict  the latest odometry, measured at t_m = arrival - latency, carried forward to now by
//            integrating the base's modelled velocity: the commanded twist passed through the
//            base's acceleration limits (the velocity controller of the XR4000);
//   kalman   an extended Kalman filter on (x, y, theta): the same motion model with process
//            noise, corrected by each odometry sample at its measurement time t_m (the filter
//            rolls back to t_m in its history, updates, and re-propagates to now).
// A history ring of fixed capacity holds per-cycle states: update() does not allocate.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mmca/robots/types.hpp"

namespace mmca::sim {

using robots::Matrix3;
using robots::Vector3;

enum class EstimatorKind { None, Predict, Kalman };
/// "none", "predict", "kalman"; throws std::invalid_argument otherwise.
EstimatorKind estimator_kind(const std::string& name);
const char* estimator_name(EstimatorKind kind);

struct EstimatorConfig {
  EstimatorKind kind = EstimatorKind::None;
  double latency_s = 0.0;                             // odometry latency (arrival - measurement), s
  Vector3 max_acceleration = Vector3(1.0, 1.0, 2.0);  // base frame, m/s^2, rad/s^2
  // Kalman: process noise of the modelled velocity (white, per sqrt(s)) and odometry noise.
  double process_xy_mps = 0.004;
  double process_th_radps = 0.004;
  double odometry_xy_m = 0.001;
  double odometry_th_rad = 0.001;
};

class BaseEstimator {
 public:
  static constexpr std::size_t kHistory = 4096;  // cycles of history (4 s at 1 kHz)

  explicit BaseEstimator(const EstimatorConfig& config = {});

  /// Starts at time t with the base at rest at `pose`.
  void reset(double t_s, const Vector3& pose);
  /// One control cycle at time t: `command` is the commanded base twist now (base frame), in
  /// effect since `command_since_s` (when that lies within the last cycle, the cycle is split
  /// there: the old command before, the new one after); when `new_odometry`, `odometry` is a
  /// sample that arrived at `arrival_s`.
  void update(double t_s, const Vector3& command, double command_since_s, bool new_odometry,
              const Vector3& odometry, double arrival_s);
  /// The estimated base pose at the time of the last update (world, m, m, rad).
  const Vector3& pose() const { return pose_; }
  /// The modelled base velocity (base frame).
  const Vector3& velocity() const { return vel_; }
  const Matrix3& covariance() const { return p_; }
  const EstimatorConfig& config() const { return config_; }

 private:
  struct Entry {
    double t = 0.0;
    Vector3 pose = Vector3::Zero();
    Vector3 vel = Vector3::Zero();  // modelled velocity at t
    Vector3 cmd = Vector3::Zero();  // command held over [t, next t)
    Matrix3 p = Matrix3::Zero();
  };
  /// Propagates (pose, vel, p) over dt under a command held constant.
  void propagate(Vector3& pose, Vector3& vel, Matrix3& p, const Vector3& cmd, double dt) const;
  void correct(const Vector3& z, double t_m);

  EstimatorConfig config_;
  std::vector<Entry> ring_;
  std::size_t count_ = 0;  // entries written in total; the last is (count_ - 1) % kHistory
  Vector3 pose_ = Vector3::Zero();
  Vector3 vel_ = Vector3::Zero();
  Vector3 cmd_ = Vector3::Zero();
  Matrix3 p_ = Matrix3::Zero();
  double t_ = 0.0;
  Vector3 odom_ = Vector3::Zero();
};

}  // namespace mmca::sim
