// Behavior-based control of a mobile base (the seed paper's section 2 and Figures 3-4): a set of
// behaviors, each mapping its sensor data to a suggested base twist at the base rate, and an
// arbiter that combines the suggestions into the one command the base executes.
//
// A behavior reads whatever sensors it was built with (the framework does not know them) and
// returns a Suggestion: a twist (vx, vy, wz; m/s, m/s, rad/s, in the frame the arbiter's user
// agreed on: the base frame for the XR4000) and whether it is active this tick (an inactive
// behavior is left out: a goal reached, no obstacle in range, no joystick input, an automaton
// that suggests nothing). Two arbiters:
//   - sum (motor schemas, Arkin): v = sum over active behaviors of gain_i * s_i;
//   - priority (subsumption, Brooks): the active behavior with the highest priority wins, and
//     its suggestion, times its gain, is the command.
// The command is then scaled down uniformly (direction kept) into the per-axis limit.
// Configuration: ArbiterConfig, from a JSON object (parse_arbiter_config) such as
//   {"arbiter": "sum", "behaviors": {"avoid_obstacles": {"gain": 1.5}, "teleop": {"gain": 0}}}
// Every tick's suggestions and the command are kept for the trace (last_outputs()).
// Nothing in tick() allocates.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace mmca::runtime {

struct Suggestion {
  Eigen::Vector3d twist = Eigen::Vector3d::Zero();
  bool active = false;
};

class Behavior {
 public:
  virtual ~Behavior() = default;
  virtual std::string_view name() const = 0;
  /// The suggestion at time t_s (s). Called once per base tick; must not allocate.
  virtual Suggestion suggest(double t_s) = 0;
};

enum class ArbiterKind { Sum, Priority };
const char* arbiter_kind_name(ArbiterKind kind);

struct BehaviorWeight {
  double gain = 1.0;
  int priority = 0;  // higher wins (priority arbiter)
  bool enabled = true;
};

struct ArbiterConfig {
  ArbiterKind kind = ArbiterKind::Sum;
  std::map<std::string, BehaviorWeight> weights;  // by behavior name; absent: gain 1, priority 0
};

/// Parses {"arbiter": "sum"|"priority", "behaviors": {NAME: {"gain": G, "priority": P,
/// "enabled": B}}}; throws std::invalid_argument naming the key ("where: key: reason").
ArbiterConfig parse_arbiter_config(const std::string& json_text, const std::string& where);

class Arbiter {
 public:
  /// limit: the per-axis magnitude limit of the command (vx, vy, wz).
  Arbiter(ArbiterConfig config, Eigen::Vector3d limit);

  /// Adds a behavior (its weight from the config by name). Not during ticks.
  void add(std::unique_ptr<Behavior> behavior);
  /// Asks every enabled behavior and arbitrates: the command.
  const Eigen::Vector3d& tick(double t_s);

  int size() const { return static_cast<int>(behaviors_.size()); }
  const Behavior& behavior(int i) const { return *behaviors_[static_cast<std::size_t>(i)]; }
  /// The suggestion of behavior i at the last tick (inactive: zero twist).
  const Suggestion& output(int i) const { return outputs_[static_cast<std::size_t>(i)]; }
  const Eigen::Vector3d& command() const { return command_; }
  /// Index of the behavior that won the last tick (priority), or -1 (sum, or none active).
  int winner() const { return winner_; }
  const ArbiterConfig& config() const { return config_; }
  const BehaviorWeight& weight(int i) const { return weights_[static_cast<std::size_t>(i)]; }

 private:
  ArbiterConfig config_;
  Eigen::Vector3d limit_;
  std::vector<std::unique_ptr<Behavior>> behaviors_;
  std::vector<BehaviorWeight> weights_;
  std::vector<Suggestion> outputs_;
  Eigen::Vector3d command_ = Eigen::Vector3d::Zero();
  int winner_ = -1;
};

/// Scales v down uniformly until |v_i| <= limit_i for every axis (unchanged when it already is).
Eigen::Vector3d saturate_uniform(const Eigen::Vector3d& v, const Eigen::Vector3d& limit);

}  // namespace mmca::runtime
