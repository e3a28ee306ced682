// The paper's door opening on the simulated robot (issue 12, item 6): Approach -> Grasp ->
// Pull -> End from door.mmca as shipped, with the C++ primitives and the behavior-based base.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "door_fixture.hpp"

using namespace mmca;
using namespace mmca::sim;
using namespace mmca::sim::test;

namespace {
void print(const char* what, const DoorRun& r) {
  std::string path;
  for (const auto& n : r.path) path += (path.empty() ? "" : " -> ") + n;
  std::printf(
      "%s: %s; stop %s at %.2f s; door %.2f deg; max handle force %.1f N (radial %.1f N); "
      "min clearance %.3f m; torque ratio %.2f; joint margin %.3f rad; base travel %.2f m\n",
      what, path.c_str(), runtime::stop_reason_name(r.result.reason), r.result.t_end_s,
      r.door_angle_deg, r.stats.max_handle_force_n, r.max_radial_force, r.stats.min_clearance_m,
      r.stats.max_torque_ratio, r.stats.min_joint_margin_rad, r.base_travel_m);
  std::printf("  max torque ratio at %.3f s (joint %d), max force at %.3f s\n",
              r.stats.max_torque_t_s, r.stats.max_torque_joint + 1, r.stats.max_handle_force_t_s);
  for (std::size_t i = 0; i < r.times.size(); ++i)
    std::printf("  %s at %.2f s\n", r.path[i + 1].c_str(), r.times[i]);
  if (r.result.fault) std::printf("  fault: %s\n", r.result.fault->message.c_str());
}
}  // namespace

TEST_CASE("door: the shipped spec opens the door to 90 degrees", "[door]") {
  const DoorRun r = run_door(default_world());
  print("door", r);
  REQUIRE_FALSE(r.result.fault);
  CHECK(r.path == std::vector<std::string>{"Approach", "Grasp", "Pull", "End"});
  CHECK(r.result.reason == runtime::StopReason::AllEnded);
  CHECK(std::abs(r.door_angle_deg - 90.0) <= 2.0);
  CHECK(r.stats.min_clearance_m > 0.0);
  CHECK_FALSE(r.stats.collided);
  CHECK(r.stats.max_torque_ratio < 1.0);
  CHECK(r.stats.min_joint_margin_rad > 0.0);
  CHECK(r.stats.max_handle_force_n < 60.0);
  CHECK(r.base_travel_m > 0.5);  // the base moved
}

namespace {
// door.mmca with another radius estimate, in a directory of its own.
std::string spec_with_radius(const std::string& radius) {
  char tmpl[] = "/tmp/mmca_door_XXXXXX";
  const char* dir = mkdtemp(tmpl);
  REQUIRE(dir != nullptr);
  std::ifstream in(source_dir() + "/examples/door_opening/door.mmca");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const auto at = s.find("Radius = 0.8;");
  REQUIRE(at != std::string::npos);
  s.replace(at, 13, "Radius = " + radius + ";");
  std::string path = std::string(dir) + "/door.mmca";
  std::ofstream(path) << s;
  return path;
}
}  // namespace

TEST_CASE("door: a radius estimate 10 % off still opens the door with bounded force", "[door]") {
  for (const char* radius : {"0.88", "0.72"}) {
    const DoorRun r = run_door(default_world(), {}, 40.0, spec_with_radius(radius));
    print(radius, r);
    REQUIRE_FALSE(r.result.fault);
    CHECK(r.path.back() == "End");
    CHECK(std::abs(r.door_angle_deg - 90.0) <= 2.0);
    CHECK(r.stats.max_handle_force_n < 60.0);
    CHECK_FALSE(r.stats.collided);
    CHECK(r.grip_losses == 0);
  }
}

TEST_CASE("door: with camera noise the door still opens", "[door]") {
  const DoorRun r =
      run_door(default_world(), {{"camera_noise", "0.002"}, {"camera_noise_rad", "0.005"}});
  print("camera noise 2 mm / 5 mrad", r);
  REQUIRE_FALSE(r.result.fault);
  CHECK(r.path == std::vector<std::string>{"Approach", "Grasp", "Pull", "End"});
  CHECK(std::abs(r.door_angle_deg - 90.0) <= 2.0);
  CHECK(r.stats.max_handle_force_n < 60.0);
  CHECK_FALSE(r.stats.collided);
}

TEST_CASE("door: a locked door is a fault, never a success", "[door]") {
  World w = default_world();
  w.door.locked = true;
  const DoorRun r = run_door(w);
  print("locked", r);
  // The paper's door.mmca maps no Stalled: the fault event is the runtime's safe stop.
  REQUIRE(r.result.fault);
  CHECK(r.result.fault->kind == runtime::FaultKind::FaultEvent);
  CHECK(r.result.fault->message ==
        "node 'Pull' (type Follow_Arc): fault event 'Stalled' has no TRANSITION: safe stop");
  CHECK(r.path.back() == "Pull");
  CHECK(r.door_angle_deg == 0.0);
  // Raised at the first cycle with phi < Min_Speed (t_node - Grace), phi = 0: t_node ~ Grace.
  REQUIRE(r.times.size() == 2);
  CHECK(r.result.fault->t_s - r.times[1] == Approx(r.pull_grace).margin(0.05));
}

TEST_CASE("door: the run's phi lies inside Follow_Arc's model bounds", "[door][model]") {
  // The library's model of Follow_Arc: phi' = Speed + w, |w| <= 10 rad/s, and Stalled when
  // phi < Min_Speed (t_node - Grace). So in Pull, at every cycle instant, the model allows
  // exactly Min_Speed (t_node - Grace) <= phi <= (Speed + 10) t_node, with every one-cycle step
  // inside [(Speed - 10) dt, (Speed + 10) dt]. The run's exposed phi is checked against those
  // analytic bounds, sample by sample.
  const DoorRun r = run_door(default_world());
  print("door (model bounds)", r);
  REQUIRE_FALSE(r.result.fault);
  REQUIRE(r.pull_phi.size() > 100);
  const double dt = 0.01, slack = 10.0;
  double lo_margin = 1e9, hi_margin = 1e9, rate_margin = 1e9;
  for (std::size_t k = 0; k < r.pull_phi.size(); ++k) {
    const auto [t, phi] = r.pull_phi[k];
    // Checked by the next cycle's guard, at t_node = t + dt.
    lo_margin = std::min(lo_margin, phi - r.pull_min_speed * (t + dt - r.pull_grace));
    hi_margin = std::min(hi_margin, (r.pull_speed + slack) * t - phi);
    const double prev = k == 0 ? 0.0 : r.pull_phi[k - 1][1];
    rate_margin = std::min(rate_margin, slack - std::abs((phi - prev) / dt - r.pull_speed));
  }
  const double t_pull = r.pull_phi.back()[0];
  std::printf(
      "Follow_Arc: Pull took %.2f s (model: nominal pi/2 / Speed = %.2f s, bound Grace + "
      "Angle / Min_Speed = %.2f s); margins: above the progress bound %.3f rad, below the "
      "upper bound %.3f rad, rate inside Speed +- 10 by %.2f rad/s\n",
      t_pull, M_PI / 2 / r.pull_speed, r.pull_grace + M_PI / 2 / r.pull_min_speed, lo_margin,
      hi_margin, rate_margin);
  CHECK(lo_margin > 0.0);
  CHECK(hi_margin >= 0.0);  // closed bounds: at t_node = 0, phi = 0 = the bound
  CHECK(rate_margin > 0.0);
  CHECK(t_pull <= r.pull_grace + M_PI / 2 / r.pull_min_speed);
  // The measured door angle is not the nominal counter: Pull takes longer than pi/2 / Speed.
  CHECK(t_pull > M_PI / 2 / r.pull_speed);
}

TEST_CASE("door: a locked door takes the spec's Stalled path in door_verified.mmca", "[door]") {
  World w = default_world();
  w.door.locked = true;
  const DoorRun r =
      run_door(w, {}, 40.0, source_dir() + "/examples/door_opening/door_verified.mmca");
  print("locked, door_verified", r);
  REQUIRE_FALSE(r.result.fault);
  CHECK(r.path == std::vector<std::string>{"Approach", "Grasp", "Pull", "End"});
  CHECK(r.last_event == "Stalled");
  CHECK(r.door_angle_deg < 1.0);
  // Stalled at the first cycle with phi < Min_Speed (t_node - Grace), phi ~ 0: t_node ~ Grace.
  REQUIRE(r.times.size() == 3);
  CHECK(r.times[2] - r.times[1] == Approx(r.pull_grace).margin(0.05));
}

TEST_CASE("door: a handle out of the arm's reach is reached with the base's help", "[door]") {
  World w = default_world();
  w.robot_start = Vector3(-0.3, 0.2, 0.0);
  // The handle is beyond the arm's reach from the start: farther from the shoulder axis than
  // the Puma's longest stretch (a2 + the forearm, about 0.87 m, plus the tool).
  const Vector3 handle = handle_position(w.door, 0.0);
  const double reach = (handle.head<2>() - w.robot_start.head<2>()).norm();
  std::printf("handle %.2f m from the base centre at the start\n", reach);
  REQUIRE(reach > 1.5);
  const DoorRun r = run_door(w);
  print("far start", r);
  REQUIRE_FALSE(r.result.fault);
  CHECK(r.path == std::vector<std::string>{"Approach", "Grasp", "Pull", "End"});
  CHECK(std::abs(r.door_angle_deg - 90.0) <= 2.0);
  CHECK_FALSE(r.stats.collided);
  CHECK(r.base_travel_m > 1.0);
}

TEST_CASE("door: an unreachable handle is a fault, never a success", "[door]") {
  World w = default_world();
  w.door.handle_height = 2.6;  // above anything the arm on the base can reach
  const DoorRun r = run_door(w);
  print("handle at 2.6 m", r);
  REQUIRE(r.result.fault);
  CHECK(r.result.fault->message.find("out of reach") != std::string::npos);
  CHECK(r.path == std::vector<std::string>{"Approach"});
  CHECK_FALSE(r.stats.collided);  // the base approaches the wall, not into it
}

TEST_CASE("door: the door also opens in the null-space mode", "[door][null_space]") {
  runtime::AutomatonOptions o;
  o.primitive_options["compensation"] = "null_space";
  const DoorRun r = run_door(default_world(), {}, 40.0, "", o);
  print("null_space", r);
  REQUIRE_FALSE(r.result.fault);
  CHECK(r.path == std::vector<std::string>{"Approach", "Grasp", "Pull", "End"});
  CHECK(std::abs(r.door_angle_deg - 90.0) <= 2.0);
  CHECK_FALSE(r.stats.collided);
  CHECK(r.stats.max_handle_force_n < 60.0);
}
