// The paper's door opening on the simulated robot (issue 12, item 6): Approach -> Grasp ->
// Pull -> End from door.mmca as shipped, with the C++ primitives and the behavior-based base.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "door_fixture.hpp"
#include "temp_dir.hpp"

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
  CHECK_THAT(r.result.fault->t_s - r.times[1], Catch::Matchers::WithinAbs(r.pull_grace, 0.05));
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
  CHECK_THAT(r.times[2] - r.times[1], Catch::Matchers::WithinAbs(r.pull_grace, 0.05));
}

TEST_CASE("door: a door stuck at 45 degrees is Stalled where the model's guard first holds",
          "[door][model]") {
  // The door stop at 45 degrees: the leaf turns to 45 deg and no further. Follow_Arc's model
  // says Stalled at the first cycle with phi < Min_Speed (t_node - Grace): with phi held at
  // pi/4, t_node = Grace + (pi/4) / Min_Speed = 2 + 5.24 = 7.24 s after Pull's entry. The
  // primitive has no other progress fault, so nothing stops the run earlier (a "no progress for
  // 3 s" fault of its own did: at t_node 7.0 s, before the model's event).
  World w = default_world();
  w.door.max_angle = 45.0 * M_PI / 180.0;
  for (const bool verified : {false, true}) {
    const DoorRun r =
        verified ? run_door(w, {}, 40.0, source_dir() + "/examples/door_opening/door_verified.mmca")
                 : run_door(w);
    print(verified ? "stuck at 45 deg, door_verified" : "stuck at 45 deg", r);
    REQUIRE(r.pull_phi.size() > 100);
    if (verified) {  // TRANSITION[Stalled] = End
      REQUIRE_FALSE(r.result.fault);
      CHECK(r.path == std::vector<std::string>{"Approach", "Grasp", "Pull", "End"});
      CHECK(r.last_event == "Stalled");
    } else {  // door.mmca maps no Stalled: the runtime's safe stop
      REQUIRE(r.result.fault);
      CHECK(r.result.fault->kind == runtime::FaultKind::FaultEvent);
      CHECK(r.result.fault->message ==
            "node 'Pull' (type Follow_Arc): fault event 'Stalled' has no TRANSITION: safe stop");
      CHECK(r.path == std::vector<std::string>{"Approach", "Grasp", "Pull"});
    }
    CHECK(std::abs(r.door_angle_deg - 45.0) < 1.0);
    // The last recorded state (decided by the next cycle's guard, at t_node = t + dt) is the
    // first below the progress bound, and every one before it is above.
    const double dt = 0.01;
    long first_below = -1;
    for (std::size_t k = 0; k < r.pull_phi.size() && first_below < 0; ++k)
      if (r.pull_phi[k][1] < r.pull_min_speed * (r.pull_phi[k][0] + dt - r.pull_grace))
        first_below = static_cast<long>(k);
    CHECK(first_below == static_cast<long>(r.pull_phi.size()) - 1);
    const auto& last = r.pull_phi.back();
    CHECK_THAT(last[1], Catch::Matchers::WithinAbs(M_PI / 4, 1.0 * M_PI / 180.0));
    // Where the analytic bound says, for the phi the door holds.
    CHECK_THAT(last[0] + dt,
               Catch::Matchers::WithinAbs(r.pull_grace + last[1] / r.pull_min_speed, dt + 1e-9));
    CHECK_THAT(last[0] + dt, Catch::Matchers::WithinAbs(2.0 + (M_PI / 4) / 0.15, 0.15));
    std::printf("stuck at 45 deg%s: Stalled at t_node %.2f s (phi %.2f deg; analytic %.2f s)\n",
                verified ? " (door_verified)" : "", last[0] + dt, last[1] * 180.0 / M_PI,
                r.pull_grace + last[1] / r.pull_min_speed);
  }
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

namespace {
// Visual_Servo's library model over a run's recorded Approach states (every entry; ex, ey, ez
// the error's magnitudes): each one-cycle rate de_i/dt = -Min_Approach + w_i with w_i in
// [-0.57, 0.93] m/s (the model's INPUT range; |de_i/dt| <= 0.75 m/s at the default); ex, ey, ez >=
// 0; e0 = ex + ey + ez at each entry (the ENTRY reset) and constant in the node; and the progress
// bound max(ex, ey, ez) <= e0 - Min_Approach (t_node - Grace) at the next cycle's guard (t_node =
// t + dt). Returns the margins (rate m/s, progress m); `first_break` is the first row that breaks
// the progress bound (-1: none).
struct ServoMargins {
  double rate = 1e9, progress = 1e9, entry = 0.0;
  long first_break = -1;
  double duration = 0.0, e0 = 0.0;  // of the first Approach
  double fastest = 1e9;   // the largest Min_Approach the run would still meet (after Grace)
  bool negative = false;  // a magnitude below 0
};
ServoMargins servo_margins(const DoorRun& r) {
  const double dt = 0.01, w_lo = -0.57, w_hi = 0.93;
  ServoMargins m;
  for (std::size_t k = 0; k < r.approach.size(); ++k) {
    const auto& row = r.approach[k];
    const double norm1 = row[1] + row[2] + row[3];
    const double largest = std::max({row[1], row[2], row[3]});
    const double e0 = row[4];
    for (int i = 1; i <= 3; ++i) m.negative = m.negative || row[i] < 0.0;
    if (row[0] == 0.0) {
      m.entry = std::max(m.entry, std::abs(e0 - norm1));
    } else {
      const auto& prev = r.approach[k - 1];
      for (int i = 1; i <= 3; ++i) {
        const double w = (row[i] - prev[i]) / dt + r.servo_min_approach;
        m.rate = std::min({m.rate, w - w_lo, w_hi - w});
      }
      m.entry = std::max(m.entry, std::abs(e0 - prev[4]));  // e0 constant
      if (m.duration == 0.0 && k + 1 < r.approach.size() && r.approach[k + 1][0] == 0.0)
        m.duration = row[0];
    }
    const double bound = e0 - r.servo_min_approach * (row[0] + dt - r.servo_grace);
    if (largest > bound && m.first_break < 0) m.first_break = static_cast<long>(k);
    if (row[0] + dt > r.servo_grace)
      m.fastest = std::min(m.fastest, (e0 - largest) / (row[0] + dt - r.servo_grace));
    m.progress = std::min(m.progress, bound - largest);
  }
  if (m.duration == 0.0 && !r.approach.empty()) m.duration = r.approach.back()[0];
  if (!r.approach.empty()) m.e0 = r.approach[0][4];
  return m;
}
}  // namespace

TEST_CASE("door: the run's servo error lies inside Visual_Servo's model bounds", "[door][model]") {
  // The library's model of Visual_Servo (on the error's magnitudes): e_i' = -Min_Approach + w_i,
  // w_i in [-0.57, 0.93] m/s per axis, ENTRY e0 = ex + ey + ez, Out_Of_Reach when one of ex, ey, ez
  // > e0 - Min_Approach (t_node - Grace). The run's exposed (ex, ey, ez, e0) are checked against
  // those analytic bounds, sample by sample, in the default world, from the far start (the base
  // carries the arm) and with camera noise.
  struct Case {
    const char* what;
    World world;
    runtime::InterfaceOptions options;
  };
  World far = default_world();
  far.robot_start = Vector3(-0.3, 0.2, 0.0);
  const Case cases[] = {{"default", default_world(), {}},
                        {"far start", far, {}},
                        {"camera noise", default_world(), {{"camera_noise", "0.002"}}}};
  for (const Case& c : cases) {
    const DoorRun r = run_door(c.world, c.options);
    print(c.what, r);
    REQUIRE_FALSE(r.result.fault);
    REQUIRE(r.approach.size() > 100);
    const ServoMargins m = servo_margins(r);
    const auto& last = r.approach.back();
    std::printf(
        "Visual_Servo (%s): Approach took %.2f s from e0 = %.3f m (model bound Grace + e0 "
        "/ Min_Approach = %.2f s); margins: below the progress bound %.3f m, rate inside the "
        "model's rate set by %.3f m/s; e0 = ex + ey + ez at entry (and constant) to %.1e m; last "
        "error (%.4f, "
        "%.4f, %.4f) m; the "
        "run meets Min_Approach up to %.3f m/s (model: %.3f)\n",
        c.what, m.duration, m.e0, r.servo_grace + m.e0 / r.servo_min_approach, m.progress, m.rate,
        m.entry, last[1], last[2], last[3], m.fastest, r.servo_min_approach);
    CHECK(m.first_break == -1);
    CHECK(m.progress > 0.0);
    CHECK(m.rate > 0.0);
    CHECK(m.entry <= 1e-12);
    CHECK_FALSE(m.negative);
    CHECK(m.duration <= r.servo_grace + m.e0 / r.servo_min_approach);
    // End_Position was taken on the last state: every axis within Tolerance.
    for (int i = 1; i <= 3; ++i) CHECK(last[i] <= r.servo_tolerance);
  }
}

TEST_CASE("door: an unreachable handle is a fault, never a success", "[door]") {
  World w = default_world();
  w.door.handle_height = 2.6;  // above anything the arm on the base can reach
  const DoorRun r = run_door(w);
  print("handle at 2.6 m", r);
  // Reaching up into the shoulder's singular stretch a small Cartesian step is a large joint
  // step. The arm's setpoint moves within 1.5 rad/s and an acceleration that takes half a
  // joint's torque limit (a_i = 0.5 tau_max,i / M_ii), so the servo error keeps inside
  // Visual_Servo's rate set (when the setpoint could jump 0.3 rad a cycle the arm swung up at
  // 0.86 m/s, outside it, and the primitive threw) and the joint servo within its torque limits
  // (it asked 6.7 times one): the run ends where the model says, in the fault event Out_Of_Reach
  // once the error stops shrinking.
  REQUIRE(r.result.fault);
  CHECK(r.path == std::vector<std::string>{"Approach"});
  CHECK(r.result.fault->kind == runtime::FaultKind::FaultEvent);
  CHECK(r.result.fault->message ==
        "node 'Approach' (type Visual_Servo): fault event 'Out_Of_Reach' has no TRANSITION: "
        "safe stop");
  CHECK(r.stats.max_torque_ratio < 1.0);
  CHECK_FALSE(r.stats.collided);  // the base approaches the wall, not into it
}

namespace {
// The far start with a barrier across the room between the robot and the door: the base stops
// in front of it, 1.5 m or more from the handle, beyond the arm's reach.
World blocked_world() {
  World w = default_world();
  w.robot_start = Vector3(-0.3, 0.2, 0.0);
  w.obstacles.push_back({"barrier", {{0.3, -1.7}, {0.4, -1.7}, {0.4, 3.0}, {0.3, 3.0}}});
  return w;
}
}  // namespace

TEST_CASE("door: a blocked base ends in Out_Of_Reach where the model's guard first holds",
          "[door][model]") {
  const DoorRun r = run_door(blocked_world());
  print("blocked base", r);
  // Visual_Servo's fault event Out_Of_Reach, which the paper's door.mmca does not map: the
  // runtime's safe stop, in Approach.
  REQUIRE(r.result.fault);
  CHECK(r.result.fault->kind == runtime::FaultKind::FaultEvent);
  CHECK(r.result.fault->message ==
        "node 'Approach' (type Visual_Servo): fault event 'Out_Of_Reach' has no TRANSITION: "
        "safe stop");
  CHECK(r.path == std::vector<std::string>{"Approach"});
  CHECK_FALSE(r.stats.collided);
  // Raised exactly where the model's guard first holds: the last recorded state (the one the
  // fault was decided on, at t_node = its t + dt) is the first that breaks the progress bound.
  const ServoMargins m = servo_margins(r);
  REQUIRE(m.first_break >= 0);
  CHECK(static_cast<std::size_t>(m.first_break) == r.approach.size() - 1);
  CHECK_THAT(r.result.fault->t_s, Catch::Matchers::WithinAbs(r.approach.back()[0] + 0.01, 1e-9));
  CHECK(m.rate > 0.0);
  CHECK(r.stats.max_torque_ratio < 1.0);  // the arm stretched out: within the torque limits
  const auto& last = r.approach.back();
  std::printf(
      "blocked base: Out_Of_Reach at t = %.2f s, e0 = %.3f m, last max(ex, ey, ez) = %.3f m, "
      "bound "
      "%.3f m; rate inside the model's rate set by %.3f m/s\n",
      r.result.fault->t_s, m.e0, std::max({last[1], last[2], last[3]}),
      m.e0 - r.servo_min_approach * (last[0] + 0.01 - r.servo_grace), m.rate);
}

TEST_CASE("door: a blocked base takes the spec's Out_Of_Reach path in door_verified.mmca",
          "[door]") {
  // door_verified's Approach has Max_Error = 0.8 m (ENTRY ex, ey, ez IN [0, Max_Error]): the far
  // start's measured |e_x| (1.67 m) lies outside the verified model, so the runtime's entry check
  // stops it on the first cycle, before any command.
  const std::string verified = source_dir() + "/examples/door_opening/door_verified.mmca";
  const DoorRun far = run_door(blocked_world(), {}, 40.0, verified);
  print("blocked base, door_verified", far);
  REQUIRE(far.result.fault);
  CHECK(far.result.fault->kind == runtime::FaultKind::EntryRange);
  CHECK_THAT(far.result.fault->message,
             Catch::StartsWith("node 'Approach' (type Visual_Servo): on entry ex = 1.6"));
  CHECK_THAT(far.result.fault->message, Catch::Contains("outside its ENTRY range [0, 0.8]"));
  CHECK_THAT(far.result.fault->t_s, Catch::Matchers::WithinAbs(0.0, 1e-12));
  // With the library's Max_Error (2.5 m) the same start is inside the model: the spec's path.
  const mmca::test::TempDir dir("door-blocked");
  std::stringstream text;
  text << std::ifstream(verified).rdbuf();
  std::string spec = text.str();
  const std::string from = "  Max_Error = 0.8;";
  REQUIRE(spec.find(from) != std::string::npos);
  spec.replace(spec.find(from), from.size(), "  Max_Error = 2.5;");
  const std::string wide = (dir / "door_wide.mmca").string();
  std::ofstream(wide) << spec;
  const DoorRun r = run_door(blocked_world(), {}, 40.0, wide);
  print("blocked base, door_verified with Max_Error = 2.5 m", r);
  REQUIRE_FALSE(r.result.fault);
  CHECK(r.path == std::vector<std::string>{"Approach", "End"});
  CHECK(r.last_event == "Out_Of_Reach");
  CHECK(r.door_angle_deg < 1.0);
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
