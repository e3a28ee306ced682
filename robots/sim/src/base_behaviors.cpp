#include "mmca/sim/base_behaviors.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mmca/robots/xr4000.hpp"

namespace mmca::sim {

namespace {
using runtime::Suggestion;

// World-frame proportional step towards `target`, saturated at max_speed, as a base twist.
Suggestion towards(const Vector3& pose, const Vector3& target, double gain, double max_speed) {
  Vector3 e = target - pose;
  e.z() = std::remainder(e.z(), 2.0 * M_PI);
  Vector3 v = gain * e;
  const double speed = v.head<2>().norm();
  if (speed > max_speed) v.head<2>() *= max_speed / speed;
  v.z() = std::clamp(v.z(), -max_speed, max_speed);
  Suggestion s;
  s.twist = robots::Xr4000Model::world_to_base_velocity(pose, v);
  s.active = true;
  return s;
}

class AutomatonBehavior final : public runtime::Behavior {
 public:
  AutomatonBehavior(const BaseSensing& s, const BehaviorParams& p) : s_(s), p_(p) {}
  std::string_view name() const override { return "automaton"; }
  Suggestion suggest(double /*t_s*/) override {
    Vector3 target;
    if (!s_.platform_target(target)) return {};
    return towards(s_.base_pose(), target, p_.automaton_gain, p_.automaton_max_speed);
  }

 private:
  const BaseSensing& s_;
  BehaviorParams p_;
};

class AvoidObstacles final : public runtime::Behavior {
 public:
  AvoidObstacles(const BaseSensing& s, const World& w, double r, const BehaviorParams& p)
      : s_(s), w_(w), r_(r), p_(p) {}
  std::string_view name() const override { return "avoid_obstacles"; }
  Suggestion suggest(double /*t_s*/) override {
    const Vector3& pose = s_.base_pose();
    Vector2 v;
    Suggestion s;
    s.active = avoid_repulsion(w_, s_.door_angle(), pose.head<2>(), r_, p_, v);
    if (s.active)
      s.twist = robots::Xr4000Model::world_to_base_velocity(pose, Vector3(v.x(), v.y(), 0.0));
    return s;
  }

 private:
  const BaseSensing& s_;
  const World& w_;
  double r_;
  BehaviorParams p_;
};

class MoveToGoal final : public runtime::Behavior {
 public:
  MoveToGoal(const BaseSensing& s, const Vector3& goal, const BehaviorParams& p)
      : s_(s), goal_(goal), p_(p) {}
  std::string_view name() const override { return "move_to_goal"; }
  Suggestion suggest(double /*t_s*/) override {
    const Vector3& pose = s_.base_pose();
    const Vector3 e = goal_ - pose;
    if (e.head<2>().norm() < 0.01 && std::abs(std::remainder(e.z(), 2.0 * M_PI)) < M_PI / 180.0)
      return {};
    return towards(pose, goal_, p_.goal_gain, p_.goal_max_speed);
  }

 private:
  const BaseSensing& s_;
  Vector3 goal_;
  BehaviorParams p_;
};

class Teleop final : public runtime::Behavior {
 public:
  explicit Teleop(const BaseScript& script) : script_(script) {}
  std::string_view name() const override { return "teleop"; }
  Suggestion suggest(double t_s) override {
    Suggestion s;
    s.twist = script_.command(t_s);
    s.active = !s.twist.isZero(0.0);
    return s;
  }

 private:
  const BaseScript& script_;
};

double repulsion(double d, const BehaviorParams& p) {
  return p.avoid_speed * std::clamp((p.influence_m - d) / (p.influence_m - p.safety_m), 0.0, 1.0);
}
}  // namespace

bool avoid_repulsion(const World& w, double door_angle, const Vector2& c, double radius,
                     const BehaviorParams& p, Vector2& velocity) {
  velocity.setZero();
  bool any = false;
  auto push = [&](const Vector2& nearest, double clearance, bool inside) {
    if (clearance >= p.influence_m) return;
    Vector2 away = c - nearest;
    const double n = away.norm();
    if (n < 1e-9) return;
    away /= n;
    if (inside) away = -away;  // the centre is inside the polygon: out through the nearest edge
    velocity += repulsion(clearance, p) * away;
    any = true;
  };
  Vector2 nearest;
  const double dl = leaf_distance(w.door, door_angle, c, &nearest) - radius;
  push(nearest, dl, false);
  for (const auto& o : w.obstacles) {
    const double d = signed_distance(o, c);
    push(nearest_point(o, c), d - radius, d < 0.0);
  }
  return any;
}

std::span<const char* const> behavior_names() {
  static constexpr const char* kNames[] = {"automaton", "avoid_obstacles", "move_to_goal",
                                           "teleop"};
  return kNames;
}

namespace {
[[noreturn]] void throw_unknown_behavior(const std::string& where, const std::string& name) {
  std::string list;
  for (const char* n : behavior_names()) list += (list.empty() ? "" : " ") + std::string(n);
  throw std::invalid_argument(where + ": behaviors." + name + ": unknown behavior (known: " + list +
                              ")");
}
}  // namespace

void check_behavior_names(const runtime::ArbiterConfig& config, const std::string& where) {
  const auto names = behavior_names();
  for (const auto& [name, weight] : config.weights)
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw_unknown_behavior(where, name);
}

runtime::ArbiterConfig load_behaviors_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read the behaviors file");
  std::ostringstream text;
  text << in.rdbuf();
  runtime::ArbiterConfig c = runtime::parse_arbiter_config(text.str(), path);
  check_behavior_names(c, path);
  return c;
}

std::unique_ptr<runtime::Behavior> make_automaton_behavior(const BaseSensing& s,
                                                           const BehaviorParams& p) {
  return std::make_unique<AutomatonBehavior>(s, p);
}
std::unique_ptr<runtime::Behavior> make_avoid_obstacles(const BaseSensing& s, const World& w,
                                                        double base_radius_m,
                                                        const BehaviorParams& p) {
  return std::make_unique<AvoidObstacles>(s, w, base_radius_m, p);
}
std::unique_ptr<runtime::Behavior> make_move_to_goal(const BaseSensing& s, const Vector3& goal,
                                                     const BehaviorParams& p) {
  return std::make_unique<MoveToGoal>(s, goal, p);
}
std::unique_ptr<runtime::Behavior> make_teleop(const BaseScript& script) {
  return std::make_unique<Teleop>(script);
}

}  // namespace mmca::sim
