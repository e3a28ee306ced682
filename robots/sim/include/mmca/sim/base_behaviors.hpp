// The XR4000's behaviors (runtime/behavior.hpp), each a suggested base-frame twist at the base
// rate, from what the base knows on board: its pose (the base's own odometry, no link delay),
// the obstacle map of the world and the door leaf's angle (a range sensor would see the same),
// the joystick, and the running automaton's platform command.
//   automaton        the running automaton as a behavior (the paper's Figure 4): a proportional
//                    controller towards the platform pose the automaton commanded, saturated at
//                    `max_speed`; inactive until the automaton commands a pose;
//   avoid_obstacles  Arkin's motor schema: for every polygon and the door leaf whose clearance d
//                    from the base's footprint is inside the sphere of influence, a repulsion
//                    away from the nearest point with magnitude
//                    speed * clamp((influence - d) / (influence - safety), 0, 1);
//   move_to_goal     a proportional controller towards the world's goal pose, saturated;
//                    inactive within 1 cm and 1 degree of it;
//   teleop           the joystick script (base_script.hpp); inactive while it commands zero.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "mmca/runtime/behavior.hpp"
#include "mmca/sim/base_script.hpp"
#include "mmca/sim/world.hpp"

namespace mmca::sim {

/// What the behaviors read from the base (the simulator implements it).
class BaseSensing {
 public:
  virtual ~BaseSensing() = default;
  virtual const Vector3& base_pose() const = 0;  // world (x, y, theta)
  virtual double door_angle() const = 0;         // the leaf the range sensor sees (rad)
  /// The automaton's platform pose command, if it has commanded one.
  virtual bool platform_target(Vector3& target) const = 0;
};

struct BehaviorParams {
  double automaton_gain = 1.5;       // 1/s
  double automaton_max_speed = 0.6;  // m/s (and rad/s)
  double influence_m = 0.30;         // clearance at which the repulsion starts
  double safety_m = 0.05;            // clearance of full repulsion
  double avoid_speed = 0.4;          // m/s at full repulsion
  double goal_gain = 0.8;            // 1/s
  double goal_max_speed = 0.3;       // m/s
};

std::unique_ptr<runtime::Behavior> make_automaton_behavior(const BaseSensing& s,
                                                           const BehaviorParams& p);
std::unique_ptr<runtime::Behavior> make_avoid_obstacles(const BaseSensing& s, const World& w,
                                                        double base_radius_m,
                                                        const BehaviorParams& p);
std::unique_ptr<runtime::Behavior> make_move_to_goal(const BaseSensing& s, const Vector3& goal,
                                                     const BehaviorParams& p);
std::unique_ptr<runtime::Behavior> make_teleop(const BaseScript& script);

/// The XR4000's behaviors by name, in the order the simulator adds them (and of their probe
/// columns): automaton, avoid_obstacles, move_to_goal, teleop.
std::span<const char* const> behavior_names();
/// Throws std::invalid_argument "where: behaviors.NAME: unknown behavior (known: ...)" for a
/// configured behavior the XR4000 does not have.
void check_behavior_names(const runtime::ArbiterConfig& config, const std::string& where);
/// The arbiter's own configuration file (mmca run --behaviors FILE, sim option behaviors=FILE):
/// the JSON object of runtime::parse_arbiter_config, behavior names checked. A file that cannot
/// be read throws std::runtime_error; bad content std::invalid_argument "FILE: key: reason"
/// (JSON syntax errors with their line and column).
runtime::ArbiterConfig load_behaviors_file(const std::string& path);

/// The avoid_obstacles repulsion at base centre c (world-frame velocity, m/s) and whether any
/// obstacle is in range: exposed for tests.
bool avoid_repulsion(const World& w, double door_angle, const Vector2& c, double radius,
                     const BehaviorParams& p, Vector2& velocity);

}  // namespace mmca::sim
