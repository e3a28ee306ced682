// World geometry against hand values, and the door's constraint forces against statics.
#include <catch2/catch.hpp>

#include <cmath>

#include "door_fixture.hpp"
#include "mmca/sim/door_world.hpp"
#include "mmca/sim/world.hpp"

using namespace mmca::sim;
using mmca::robots::Matrix3;
using mmca::robots::Vector3;

namespace {
Polygon2 unit_square() {
  return {"square", {{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
}
}  // namespace

TEST_CASE("world: distances to a polygon and a disk test, by hand", "[world]") {
  const Polygon2 sq = unit_square();
  // Closed-form geometry (m): exact to rounding, hence 1e-12 m.
  CHECK_THAT(signed_distance(sq, {2.0, 0.5}), Catch::Matchers::WithinAbs(1.0, 1e-12));
  CHECK_THAT(signed_distance(sq, {0.5, 0.5}), Catch::Matchers::WithinAbs(-0.5, 1e-12));
  CHECK_THAT(signed_distance(sq, {0.5, 0.9}), Catch::Matchers::WithinAbs(-0.1, 1e-12));
  CHECK_THAT(signed_distance(sq, {2.0, 2.0}), Catch::Matchers::WithinAbs(std::sqrt(2.0), 1e-12));
  CHECK((nearest_point(sq, {2.0, 2.0}) - Vector2(1.0, 1.0)).norm() < 1e-12);
  CHECK((nearest_point(sq, {0.5, -3.0}) - Vector2(0.5, 0.0)).norm() < 1e-12);
  CHECK(disk_intersects(sq, {1.5, 0.5}, 0.6));
  CHECK_FALSE(disk_intersects(sq, {1.5, 0.5}, 0.4));
  CHECK(is_simple(sq));
  CHECK_FALSE(is_simple({"bowtie", {{0, 0}, {1, 1}, {1, 0}, {0, 1}}}));
}

TEST_CASE("world: the door's leaf and handle, by hand", "[world]") {
  const World w = test::default_world();
  const DoorParams& d = w.door;
  // Closed: the leaf runs along +y from the hinge (2, 0); the handle 0.8 m along it, 0.02 + 0.06
  // m off its face towards the robot (-x), 0.95 m up.
  const Vector3 h0 = handle_position(d, 0.0);
  CHECK_THAT(h0.x(), Catch::Matchers::WithinAbs(1.92, 1e-12));
  CHECK_THAT(h0.y(), Catch::Matchers::WithinAbs(0.8, 1e-12));
  CHECK_THAT(h0.z(), Catch::Matchers::WithinAbs(0.95, 1e-12));
  // Open 90 degrees (counter-clockwise): the leaf along -x, the handle at (1.2, -0.08).
  const Vector3 h90 = handle_position(d, M_PI / 2);
  CHECK_THAT(h90.x(), Catch::Matchers::WithinAbs(1.2, 1e-12));
  CHECK_THAT(h90.y(), Catch::Matchers::WithinAbs(-0.08, 1e-12));
  CHECK_THAT(leaf_distance(d, 0.0, {1.0, 0.5}, nullptr), Catch::Matchers::WithinAbs(0.98, 1e-12));
  CHECK_THAT(leaf_distance(d, M_PI / 2, {1.5, 0.5}, nullptr),
             Catch::Matchers::WithinAbs(0.48, 1e-12));
  // The base at (1.0, 0.5), radius 0.31: nearest is the leaf at 0.98 - 0.31; the table
  // (x in [-0.2, 0.6], y from 1.6) is sqrt(0.4^2 + 1.1^2) - 0.31 away.
  std::string what;
  CHECK_THAT(base_clearance(w, 0.0, {1.0, 0.5}, 0.31, &what),
             Catch::Matchers::WithinAbs(0.67, 1e-12));
  CHECK(what == "the door leaf");
  CHECK_THAT(base_clearance(w, 0.0, {0.2, 1.4}, 0.31, &what),
             Catch::Matchers::WithinAbs(0.2 - 0.31, 1e-12));
  CHECK(what == "obstacle 'table'");
}

TEST_CASE("world: malformed world files name the key", "[world]") {
  auto message = [](const std::string& text) {
    try {
      World w = parse_world(text, "w.json");
      validate_world(w, 0.31);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(message(R"({"door": {"leaf_width": -1}})") == "w.json: door.leaf_width: must be > 0");
  CHECK(message(R"({"door": {"colour": 1}})").find("w.json: door.colour: unknown key") == 0);
  CHECK(message(R"({"robot": {"start": [0, 1]}})") ==
        "w.json: robot.start: expected an array of 3 numbers");
  CHECK(message("{\"door\": ").find("w.json: not valid JSON") == 0);
  CHECK(message(R"({"robot": {"start": [2.0, 0.5, 0]}})").find("robot.start: the base") !=
        std::string::npos);
  CHECK(
      message(R"({"obstacles": [{"polygon": [[0,0],[1,1],[1,0],[0,1]]}]})").find("is not simple") !=
      std::string::npos);
}

namespace {
// Holds the handle with the gripper at the handle, then returns the world.
DoorWorld grasped(const World& w) {
  DoorWorld d(w, DoorWorldOptions{});
  d.command_gripper(1.0);
  const Vector3 h = d.handle();
  for (int k = 0; k < 1000 && !d.grip(); ++k)
    d.step(1e-3 * (k + 1), 1e-3, h, Vector3::Zero(), Matrix3::Identity());
  REQUIRE(d.grip());
  return d;
}
}  // namespace

TEST_CASE("door: constraint forces against statics", "[world]") {
  const World w = test::default_world();
  const DoorWorldOptions o;
  const Vector3 h = handle_position(w.door, 0.0);
  const Vector2 arm = h.head<2>() - w.door.hinge;
  const double r = arm.norm();
  const Vector3 radial(arm.x() / r, arm.y() / r, 0.0);
  const Vector3 tangent(-arm.y() / r, arm.x() / r, 0.0);  // counter-clockwise: the opening
  SECTION("a radial pull is taken by the hinge: force K s, no torque, no motion") {
    DoorWorld d = grasped(w);
    const double s = 0.01;
    const Vector3& f = d.step(2.0, 1e-3, h + s * radial, Vector3::Zero(), Matrix3::Identity());
    CHECK((f + o.grasp_stiffness * s * radial).norm() < 1e-9);
    // K (p_h - p_g) differences 2 m coordinates 1 cm apart: ulp(2 m) / 1 cm = 4e-14 relative.
    CHECK_THAT(d.radial_force(), Catch::Matchers::WithinRel(o.grasp_stiffness * s, 1e-12));
    CHECK(std::abs(d.tangential_force()) < 1e-9);
    CHECK(d.angle() == 0.0);
  }
  SECTION("the latch holds below its force and releases above it") {
    DoorWorld d = grasped(w);
    d.step(2.0, 1e-3, h + 0.002 * tangent, Vector3::Zero(), Matrix3::Identity());  // 6 N
    // 2 mm apart: ulp(2 m) / 2 mm = 2e-13 relative.
    CHECK_THAT(d.tangential_force(), Catch::Matchers::WithinRel(6.0, 1e-12));
    CHECK(d.latched());
    CHECK(d.rate() == 0.0);
    const double dx = 0.005;  // 15 N > 10 N
    const double h_s = 1e-3;
    d.step(2.0 + h_s, h_s, h + dx * tangent, Vector3::Zero(), Matrix3::Identity());
    CHECK_FALSE(d.latched());
    // First step from rest (semi-implicit Euler): rate = h tau / I with tau = K dx r.
    CHECK(d.rate() == Approx(h_s * o.grasp_stiffness * dx * r / w.door.inertia).epsilon(1e-9));
  }
  SECTION("a force above the pull-out force takes the handle out of the fingers") {
    DoorWorld d = grasped(w);
    d.step(2.0, 1e-3, h + 0.05 * radial, Vector3::Zero(), Matrix3::Identity());  // 150 N
    CHECK_FALSE(d.grip());
    CHECK(d.grip_losses() == 1);
  }
}

TEST_CASE("door: the camera delivers late, at its rate, with the noise asked for", "[world]") {
  const World w = test::default_world();
  DoorWorldOptions o;
  o.camera_noise_m = 0.01;
  DoorWorld d(w, o);
  const Vector3 grasp = handle_position(w.door, 0.0) - Vector3(0.3, 0.0, 0.0);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  double last = -1.0;
  for (int k = 1; k <= 20000; ++k) {
    const double t = 1e-3 * k;
    d.step(t, 1e-3, grasp, Vector3::Zero(), Matrix3::Identity());
    const CameraSample& s = d.camera(t);
    if (s.t_meas >= 0.0 && s.t_meas != last) {
      // Times (s) on the 1 ms step grid, up to 20 s: exact to rounding (ulp(20 s) = 4e-15 s).
      CHECK_THAT(s.t_deliver, Catch::Matchers::WithinAbs(s.t_meas + o.camera_latency_s, 1e-12));
      CHECK(t - s.t_meas >= o.camera_latency_s - 1e-9);
      if (last >= 0.0)
        CHECK_THAT(s.t_meas - last, Catch::Matchers::WithinAbs(1.0 / o.camera_rate_hz, 1e-12));
      last = s.t_meas;
      const double e = s.handle_tool.x() - 0.3;
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  CHECK_THAT(n, Catch::Matchers::WithinAbs(20.0 * o.camera_rate_hz, 2));
  CHECK(std::abs(sum / n) < 4.0 * o.camera_noise_m / std::sqrt(n));
  CHECK(std::sqrt(sum2 / n) == Approx(o.camera_noise_m).epsilon(0.15));
}
