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
  const std::string path = std::string(dir) + "/door.mmca";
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
  REQUIRE(r.result.fault);
  CHECK(r.result.fault->message.find("does not open") != std::string::npos);
  CHECK(r.path.back() == "Pull");
  CHECK(r.door_angle_deg == 0.0);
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
