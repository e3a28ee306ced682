// Arbitration (sums and priorities) by hand, the avoid_obstacles schema by hand, the base
// avoiding a polygon on the simulator, and null-space motion in the kinematic limit.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "door_fixture.hpp"
#include "mmca/robots/kinematics.hpp"
#include "mmca/runtime/behavior.hpp"
#include "mmca/sim/base_behaviors.hpp"
#include "mmca/sim/null_space.hpp"
#include "mmca/sim/sim_interface.hpp"
#include "mmca/sim/stay.hpp"

using namespace mmca;
using namespace mmca::sim;
using Eigen::Vector3d;

namespace {
class Fixed final : public runtime::Behavior {
 public:
  Fixed(const char* name, const Vector3d& v, const bool* active)
      : name_(name), v_(v), active_(active) {}
  std::string_view name() const override { return name_; }
  runtime::Suggestion suggest(double) override { return {v_, *active_}; }

 private:
  const char* name_;
  Vector3d v_;
  const bool* active_;
};
}  // namespace

TEST_CASE("arbiter: gain-weighted sum, saturation and priorities", "[behavior]") {
  bool on = true, off = false;
  auto make = [&](runtime::ArbiterKind kind, const Vector3d& limit) {
    runtime::ArbiterConfig c;
    c.kind = kind;
    c.weights["a"] = {2.0, 1, true};
    c.weights["b"] = {1.0, 5, true};
    auto arb = std::make_unique<runtime::Arbiter>(c, limit);
    arb->add(std::make_unique<Fixed>("a", Vector3d(0.1, 0.0, 0.0), &on));
    arb->add(std::make_unique<Fixed>("b", Vector3d(0.0, 0.2, 0.1), &on));
    arb->add(std::make_unique<Fixed>("c", Vector3d(5.0, 5.0, 5.0), &off));  // inactive
    return arb;
  };
  auto sum = make(runtime::ArbiterKind::Sum, Vector3d(1, 1, 1));
  CHECK((sum->tick(0.0) - Vector3d(0.2, 0.2, 0.1)).norm() < 1e-15);
  CHECK(sum->output(2).twist.isZero());
  auto limited = make(runtime::ArbiterKind::Sum, Vector3d(0.1, 1, 1));
  CHECK((limited->tick(0.0) - Vector3d(0.1, 0.1, 0.05)).norm() < 1e-15);  // scaled by 1/2
  auto prio = make(runtime::ArbiterKind::Priority, Vector3d(1, 1, 1));
  CHECK((prio->tick(0.0) - Vector3d(0.0, 0.2, 0.1)).norm() < 1e-15);
  CHECK(prio->winner() == 1);
  // b (priority 5) silent: a (priority 1) takes over, times its gain.
  bool b_on = false;
  runtime::ArbiterConfig c;
  c.kind = runtime::ArbiterKind::Priority;
  c.weights["a"] = {2.0, 1, true};
  c.weights["b"] = {1.0, 5, true};
  runtime::Arbiter p2(c, Vector3d(1, 1, 1));
  p2.add(std::make_unique<Fixed>("a", Vector3d(0.1, 0.0, 0.0), &on));
  p2.add(std::make_unique<Fixed>("b", Vector3d(0.0, 0.2, 0.1), &b_on));
  CHECK((p2.tick(0.0) - Vector3d(0.2, 0.0, 0.0)).norm() < 1e-15);
  CHECK(p2.winner() == 0);
}

TEST_CASE("arbiter: configuration from JSON, errors name the key", "[behavior]") {
  const auto c = runtime::parse_arbiter_config(
      R"({"arbiter": "priority", "behaviors": {"teleop": {"gain": 0.5, "priority": 3}}})", "x");
  CHECK(c.kind == runtime::ArbiterKind::Priority);
  CHECK(c.weights.at("teleop").gain == 0.5);
  CHECK(c.weights.at("teleop").priority == 3);
  CHECK_THROWS_WITH(runtime::parse_arbiter_config(R"({"arbiter": "vote"})", "x"),
                    R"(x: arbiter: expected "sum" or "priority")");
  CHECK_THROWS_WITH(runtime::parse_arbiter_config(R"({"behaviors": {"a": {"gain": -1}}})", "x"),
                    "x: behaviors.a.gain: expected a finite number >= 0");
}

TEST_CASE("avoid_obstacles: Arkin's ramp by hand", "[behavior]") {
  World w;
  w.door.hinge = Vector2(50.0, 50.0);  // far away
  w.obstacles.push_back({"box", {{1, -1}, {2, -1}, {2, 1}, {1, 1}}});
  BehaviorParams p;
  Vector2 v;
  // Clearance 1 - 0.5 - 0.31 = 0.19 m inside the 0.30 m influence: speed (0.30 - 0.19) / 0.25.
  REQUIRE(avoid_repulsion(w, 0.0, {0.5, 0.0}, 0.31, p, v));
  CHECK_THAT(v.x(), Catch::Matchers::WithinAbs(-p.avoid_speed * (0.30 - 0.19) / 0.25, 1e-12));
  CHECK_THAT(v.y(), Catch::Matchers::WithinAbs(0.0, 1e-15));
  // Out of the sphere of influence: nothing.
  CHECK_FALSE(avoid_repulsion(w, 0.0, {0.0, 0.0}, 0.31, p, v));
  // Closer than the safety clearance: full speed.
  REQUIRE(avoid_repulsion(w, 0.0, {0.66, 0.0}, 0.31, p, v));
  CHECK_THAT(v.norm(), Catch::Matchers::WithinRel(p.avoid_speed, 1e-12));
}

TEST_CASE("base: move_to_goal with avoid_obstacles goes around a polygon", "[behavior]") {
  World w;
  w.door.hinge = Vector2(50.0, 50.0);
  w.robot_start = Vector3(0.0, 0.0, 0.0);
  w.goal = Vector3(3.0, 0.0, 0.0);
  w.obstacles.push_back({"box", {{1.3, 0.05}, {1.8, 0.05}, {1.8, 0.8}, {1.3, 0.8}}});
  SimConfig c;
  c.base_pose0 = w.robot_start;
  c.world = std::make_shared<const World>(w);
  c.arbiter.weights["automaton"] = {1.0, 0, false};
  SimInterface sim(c);
  double worst = 1e9;
  for (int k = 1; k <= 200; ++k) {
    sim.advance_to(0.1 * k);
    worst = std::min(worst, base_clearance(w, 0.0, sim.base_pose().head<2>(), 0.31));
  }
  std::printf("avoid: end at (%.3f, %.3f), min clearance %.3f m\n", sim.base_pose().x(),
              sim.base_pose().y(), worst);
  CHECK(worst > 0.0);
  CHECK(sim.world_stats().min_clearance_m > 0.0);
  CHECK((sim.base_pose().head<2>() - Vector2(3.0, 0.0)).norm() < 0.05);
  // Without avoidance the straight line to the goal runs into the box.
  c.arbiter.weights["avoid_obstacles"] = {1.0, 0, false};
  SimInterface blind(c);
  for (int k = 1; k <= 200; ++k) blind.advance_to(0.1 * k);
  CHECK(blind.world_stats().collided);
}

TEST_CASE("null space: the end-effector stays fixed to 1e-6 while the base moves", "[behavior]") {
  const robots::PlatformModel& model = default_platform_model();
  robots::PlatformData data(model);
  const Vector3 base(0.3, -0.2, 0.4);
  const robots::Vector6 q = (robots::Vector6() << 0.1, 0.6, -2.6, 0.2, -0.8, 0.3).finished();
  // The projector leaves the end-effector alone: central differences of FK along N xi0.
  robots::Vector9 xi0;
  xi0 << 0.2, -0.1, 0.3, 0, 0, 0, 0, 0, 0;
  robots::Vector9 rates;
  null_space_rates(model, data, base, q, robots::Vector6::Zero(), xi0, rates);
  const double h = 1e-6;
  const Vector3 plus = robots::fk(model, data, base + h * rates.head<3>(), q + h * rates.tail<6>())
                           .topRightCorner<3, 1>();
  const Vector3 minus = robots::fk(model, data, base - h * rates.head<3>(), q - h * rates.tail<6>())
                            .topRightCorner<3, 1>();
  CHECK(((plus - minus) / (2 * h)).norm() < 1e-6);
  CHECK(rates.head<2>().norm() > 0.05);  // the base still moves
  // Integrated over 2 s of base motion (the kinematic limit: every coordinate moves as asked).
  NullSpaceKeeper keeper(model);
  keeper.reset(base, q);
  const robots::Matrix4 t0 = keeper.target();
  for (int k = 0; k < 2000; ++k) keeper.step(Vector3(0.15, 0.1, 0.2), 1e-3);
  const auto& xi = keeper.coordinates();
  const robots::Matrix4 t = robots::fk(model, data, xi.head<3>(), xi.tail<6>());
  const Vector6 e = pose_error(t0, t);
  std::printf("null space: base moved %.3f m / %.3f rad, end-effector error %.2e m, %.2e rad\n",
              (xi.head<2>() - base.head<2>()).norm(), xi.z() - base.z(), e.head<3>().norm(),
              e.tail<3>().norm());
  CHECK(e.head<3>().norm() < 1e-6);
  CHECK(e.tail<3>().norm() < 1e-6);
  CHECK((xi.head<2>() - base.head<2>()).norm() > 0.2);
}

namespace {
// A file in a directory of its own (ctest runs cases in parallel).
std::string write_temp(const char* name, const std::string& text) {
  char tmpl[] = "/tmp/mmca_behaviors_XXXXXX";
  const char* dir = mkdtemp(tmpl);
  REQUIRE(dir != nullptr);
  std::string path = std::string(dir) + "/" + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST_CASE("arbiter: sums and priorities from a behaviors file", "[behavior]") {
  const std::string path = write_temp("sum.json", R"({
    "arbiter": "sum",
    "behaviors": {"automaton": {"gain": 0.5}, "avoid_obstacles": {"gain": 3},
                  "teleop": {"enabled": false}}
  })");
  bool on = true;
  auto build = [&](const runtime::ArbiterConfig& c) {
    auto arb = std::make_unique<runtime::Arbiter>(c, Vector3d(1, 1, 1));
    arb->add(std::make_unique<Fixed>("automaton", Vector3d(0.2, 0.0, 0.1), &on));
    arb->add(std::make_unique<Fixed>("avoid_obstacles", Vector3d(0.0, 0.05, 0.0), &on));
    arb->add(std::make_unique<Fixed>("teleop", Vector3d(0.3, 0.3, 0.3), &on));     // disabled
    arb->add(std::make_unique<Fixed>("move_to_goal", Vector3d(0.01, 0, 0), &on));  // default 1
    return arb;
  };
  auto sum = build(load_behaviors_file(path));
  // 0.5 (0.2, 0, 0.1) + 3 (0, 0.05, 0) + 1 (0.01, 0, 0), teleop left out.
  CHECK((sum->tick(0.0) - Vector3d(0.11, 0.15, 0.05)).norm() < 1e-15);
  CHECK(sum->output(2).twist.isZero());
  const std::string prio_path = write_temp("priority.json", R"({
    "arbiter": "priority",
    "behaviors": {"automaton": {"priority": 1, "gain": 2}, "avoid_obstacles": {"priority": 9},
                  "teleop": {"priority": 5}, "move_to_goal": {"priority": -1}}
  })");
  auto prio = build(load_behaviors_file(prio_path));
  CHECK((prio->tick(0.0) - Vector3d(0.0, 0.05, 0.0)).norm() < 1e-15);  // avoid (9) wins
  CHECK(prio->winner() == 1);
  // Through the simulator's option: the file replaces the world's "base" object.
  const SimConfig c =
      sim_config_from_options({{"world", test::source_dir() + "/examples/door_opening/world.json"},
                               {"behaviors", prio_path}});
  CHECK(c.arbiter.kind == runtime::ArbiterKind::Priority);
  CHECK(c.arbiter.weights.at("avoid_obstacles").priority == 9);
  CHECK(c.arbiter.weights.at("automaton").gain == 2.0);
}

TEST_CASE("arbiter: a bad behaviors file is an error that names the place", "[behavior]") {
  const auto error_of = [](const char* text) {
    const std::string p = write_temp("bad.json", text);
    try {
      (void)load_behaviors_file(p);
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      CHECK(m.rfind(p + ": ", 0) == 0);  // the file first
      return m.substr(p.size() + 2);
    }
    FAIL("no error for " << text);
    return std::string();
  };
  CHECK(error_of(R"({"behaviors": {"wander": {"gain": 1}}})") ==
        "behaviors.wander: unknown behavior (known: automaton avoid_obstacles move_to_goal "
        "teleop)");
  CHECK(error_of(R"({"behaviors": {"teleop": {"gain": -0.5}}})") ==
        "behaviors.teleop.gain: expected a finite number >= 0");
  CHECK(error_of(R"({"behaviors": {"teleop": {"priority": 1.5}}})") ==
        "behaviors.teleop.priority: expected an integer in [-1000000, 1000000]");
  // JSON has no NaN: the parser's message gives the line and column.
  const std::string nan = error_of("{\"behaviors\": {\n  \"teleop\": {\"gain\": NaN}}}");
  CHECK(nan.find("line 2, column") != std::string::npos);
  CHECK_THROWS_AS(load_behaviors_file("/nonexistent/behaviors.json"), std::runtime_error);
}

TEST_CASE("weighted resolution: the task is met and the weights share it", "[behavior]") {
  const robots::PlatformModel& model = default_platform_model();
  robots::PlatformData data(model);
  const Vector3 base(0.3, -0.2, 0.4);
  const robots::Vector6 q = (robots::Vector6() << 0.1, 0.6, -2.6, 0.2, -0.8, 0.3).finished();
  robots::Vector6 task;
  task << 0.1, -0.05, 0.02, 0.0, 0.0, 0.1;
  robots::Vector9 preferred = robots::Vector9::Zero();
  preferred[2] = 0.3;  // a heading the base would like: must not disturb the task
  auto twist_of = [&](const robots::Vector9& rates) {
    // The end-effector twist by central differences of FK (the oracle, not J).
    const double h = 1e-6;
    const robots::Matrix4 p =
        robots::fk(model, data, base + h * rates.head<3>(), q + h * rates.tail<6>());
    const robots::Matrix4 m =
        robots::fk(model, data, base - h * rates.head<3>(), q - h * rates.tail<6>());
    return robots::Vector6(pose_error(p, m) / (2 * h));
  };
  robots::Vector9 mobile = robots::Vector9::Ones(), still = robots::Vector9::Ones();
  still.head<3>().setConstant(0.02);
  robots::Vector9 a, b;
  weighted_rates(model, data, base, q, task, mobile, 0.0, preferred, a);
  weighted_rates(model, data, base, q, task, still, 0.0, preferred, b);
  CHECK((twist_of(a) - task).norm() < 1e-6);
  CHECK((twist_of(b) - task).norm() < 1e-6);
  // Less base mobility: the base's share of the task shrinks (the preferred heading aside).
  robots::Vector9 a0, b0;
  weighted_rates(model, data, base, q, task, mobile, 0.0, robots::Vector9::Zero(), a0);
  weighted_rates(model, data, base, q, task, still, 0.0, robots::Vector9::Zero(), b0);
  std::printf("weighted resolution: base share |xy'| %.4f (mobile) vs %.4f (still)\n",
              a0.head<2>().norm(), b0.head<2>().norm());
  CHECK(b0.head<2>().norm() < 0.3 * a0.head<2>().norm());
}
