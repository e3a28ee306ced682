// Scripted base disturbances: the joystick of the seed paper's experiment (section 5, Figures 6
// and 7), as a list of commanded base twists held over time intervals. The base's own velocity
// controller (sim_interface.hpp) follows the command within its acceleration limits, so a step in
// the command becomes a ramp of the motion.
#pragma once

#include <string>
#include <vector>

#include "mmca/robots/types.hpp"

namespace mmca::sim {

using robots::Vector3;

/// The commanded base twist (vx, vy in m/s, wz in rad/s, in the base frame) held on [t0, t1).
struct BaseSegment {
  double t0_s = 0.0;
  double t1_s = 0.0;
  Vector3 twist = Vector3::Zero();
};

struct ScenarioParams {
  double speed = 0.0;    // m/s (translate) or rad/s (rotate); 0: the scenario's default
  double leg = 0.0;      // m (translate) or rad (rotate) per motion segment; 0: default
  double pause_s = 1.5;  // rest after each segment
  double start_s = 1.0;  // rest before the first segment (Stay captures T0 at rest)
};

class BaseScript {
 public:
  BaseScript() = default;
  /// Segments must not overlap (checked; throws std::invalid_argument).
  explicit BaseScript(std::vector<BaseSegment> segments, double end_s = 0.0);

  /// The commanded twist at time t (zero outside every segment). No allocation.
  Vector3 command(double t_s) const;
  /// When the script (including its last rest) is over.
  double end_s() const { return end_s_; }
  const std::vector<BaseSegment>& segments() const { return segments_; }

  /// Figure 6: three translations of `leg` (default 0.3 m) at `speed` (default 0.2 m/s): +x,
  /// then +y, then back to the start along the diagonal.
  static BaseScript translate(const ScenarioParams& p = {});
  /// Figure 7: rotations about the base axis by +leg, -2 leg, +leg (default 30 deg) at `speed`
  /// (default 0.4 rad/s).
  static BaseScript rotate(const ScenarioParams& p = {});
  /// "none", "translate" or "rotate"; throws std::invalid_argument otherwise.
  static BaseScript named(const std::string& name, const ScenarioParams& p = {});

 private:
  std::vector<BaseSegment> segments_;
  double end_s_ = 0.0;
};

}  // namespace mmca::sim
