// The paper's door opening on the simulated robot (issue 12, item 6): Approach -> Grasp ->
// Pull -> End from door.mmca as shipped, with the C++ primitives and the behavior-based base.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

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
  for (std::size_t i = 0; i < r.times.size(); ++i) std::printf("  %s at %.2f s\n", r.path[i + 1].c_str(), r.times[i]);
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
