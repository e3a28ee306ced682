// The simulated Puma560_XR4000 against its specification: PD servos settle on their setpoint
// within the torque limits, the base follows its command within its acceleration limits and
// covers the commanded distance, odometry arrives at its rate with its delay, the safe stop
// holds the arm and stops the base, and a sampled cycle does not allocate.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <vector>

#include "alloc_counter.hpp"
#include "mmca/sim/sim_interface.hpp"

using namespace mmca;
using namespace mmca::sim;

namespace {
runtime::State sensors(const SimInterface& s) {
  return runtime::State(s.info().sensors);
}
runtime::State commands(const SimInterface& s) {
  return runtime::State(s.info().command);
}
void command_arm(SimInterface& s, double t, const Vector6& q) {
  runtime::State d = commands(s);
  for (int i = 0; i < 6; ++i) d.at(0, i) = q[i];
  d.set_updated(0);
  s.write(t, d);
}
}  // namespace

TEST_CASE("sim: the PD servos settle on a setpoint step without steady-state error", "[sim]") {
  SimInterface s;
  const Vector6 q0 = s.q();
  Vector6 step;
  step << 0.05, -0.05, 0.05, 0.1, -0.1, 0.1;
  command_arm(s, 0.0, q0 + step);
  double max_overshoot = 0.0;
  for (int k = 1; k <= 100; ++k) {
    s.advance_to(0.01 * k);
    for (int i = 0; i < 6; ++i) {
      // Past the setpoint, in the direction of the step.
      max_overshoot = std::max(max_overshoot, (s.q()[i] - (q0 + step)[i]) / step[i]);
    }
    if (k == 25) CHECK((s.q() - (q0 + step)).cwiseAbs().maxCoeff() < 0.01 * 0.1);
  }
  // Critically damped per joint: little overshoot (the joints are coupled through M).
  CHECK(max_overshoot < 0.05);
  // Gravity compensation, no friction: the error goes to zero.
  CHECK((s.q() - (q0 + step)).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(s.qd().norm() < 1e-5);
}

TEST_CASE("sim: servo torques are limited", "[sim]") {
  SimInterface s;
  Vector6 target = s.q();
  target[1] += 1.0;  // Kp * 1 rad is far above joint 2's 186.4 N m
  command_arm(s, 0.0, target);
  s.advance_to(0.002);
  // Clamped to the limit: equal to rounding.
  CHECK_THAT(std::abs(s.torque()[1]),
             Catch::Matchers::WithinRel(s.config().torque_limit_Nm[1], 1e-12));
  for (int i = 0; i < 6; ++i) CHECK(std::abs(s.torque()[i]) <= s.config().torque_limit_Nm[i]);
}

TEST_CASE("sim: the base follows a scripted command within its acceleration limit", "[sim]") {
  SimConfig c;
  ScenarioParams sp;
  sp.start_s = 0.5;
  c.script = BaseScript::translate(sp);  // +x 0.3 m at 0.2 m/s from 0.5 s to 2.0 s
  SimInterface s(c);
  const double a = c.base.max_acceleration.x();
  double v_max = 0.0;
  for (int k = 1; k <= 300; ++k) {
    s.advance_to(0.01 * k);
    v_max = std::max(v_max, s.base_velocity().x());
    if (k == 60)
      CHECK_THAT(s.base_velocity().x(), Catch::Matchers::WithinAbs(a * 0.1, 2e-3));  // ramping
  }
  CHECK_THAT(v_max, Catch::Matchers::WithinAbs(0.2, 1e-9));
  // Trapezoid: the ramps up and down cancel, the distance is speed * command time.
  CHECK_THAT(s.base_pose().x(), Catch::Matchers::WithinAbs(0.3, 1e-3));
  CHECK_THAT(s.base_pose().y(), Catch::Matchers::WithinAbs(0.0, 1e-12));
  CHECK_THAT(s.base_velocity().norm(), Catch::Matchers::WithinAbs(0.0, 1e-12));
}

TEST_CASE("sim: a rotation script turns the base by its leg", "[sim]") {
  SimConfig c;
  ScenarioParams sp;
  sp.start_s = 0.2;
  c.script = BaseScript::rotate(sp);
  SimInterface s(c);
  const double leg_end = 0.2 + (M_PI / 6) / 0.4 + 0.5;  // after the first leg and its ramp
  s.advance_to(leg_end);
  CHECK_THAT(s.base_pose().z(), Catch::Matchers::WithinAbs(M_PI / 6, 2e-3));
  CHECK(s.base_pose().head<2>().norm() < 1e-12);  // pure rotation about the base axis
  s.advance_to(c.script.end_s());
  CHECK_THAT(s.base_pose().z(), Catch::Matchers::WithinAbs(0.0, 4e-3));
}

TEST_CASE("sim: odometry arrives at its rate, with its delay", "[sim]") {
  SimConfig c;
  c.odometry_rate_hz = 10.0;
  c.odometry_delay_s = 0.1;
  c.script = BaseScript({{0.0, 5.0, Vector3(0.1, 0.05, 0.2)}}, 5.0);
  SimInterface s(c);
  runtime::State m = sensors(s);
  std::map<long, Vector3> truth;  // true pose by time in ms
  int updates = 0;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.01 * k;
    s.advance_to(t);
    truth[std::lround(t * 1000)] = s.base_pose();
    REQUIRE(s.read(t, m));
    updates += m.updated(1);
    if (k >= 20 && k % 5 == 0) {
      // At t the newest sample measured at or before t - delay: a multiple of 100 ms.
      const long t_meas = static_cast<long>(std::floor((t - 0.1) * 10.0 + 1e-9)) * 100;
      const Vector3& p = truth.at(t_meas);
      CHECK_THAT(m.at(1, 0), Catch::Matchers::WithinAbs(p.x(), 1e-12));
      CHECK_THAT(m.at(1, 1), Catch::Matchers::WithinAbs(p.y(), 1e-12));
      CHECK_THAT(m.at(1, 2), Catch::Matchers::WithinAbs(p.z(), 1e-12));
      CHECK_THAT(m.stamp(1), Catch::Matchers::WithinAbs(t_meas * 1e-3 + 0.1, 1e-9));
      CHECK((s.base_pose() - p).norm() > 0.0);  // the base did move since
    }
    // The commanded twist is known at once.
    CHECK_THAT(m.at(2, 0), Catch::Matchers::WithinAbs(k * 0.01 < 5.0 ? 0.1 : 0.0, 1e-12));
  }
  // The initial pose at t = 0, then the samples of 0 .. 2.9 s, arrived by 3.0 s.
  CHECK(updates == 31);
}

TEST_CASE("sim: an interface that stalls stops answering", "[sim]") {
  SimConfig c;
  c.stall_at_s = 0.5;
  SimInterface s(c);
  runtime::State m = sensors(s);
  s.advance_to(0.49);
  CHECK(s.read(0.49, m));
  s.advance_to(0.5);
  CHECK_FALSE(s.read(0.5, m));
}

TEST_CASE("sim: the safe stop holds the arm and brings the base to rest", "[sim]") {
  SimConfig c;
  c.script = BaseScript({{0.0, 10.0, Vector3(0.3, 0.0, 0.3)}}, 10.0);
  SimInterface s(c);
  Vector6 moving = s.q();
  for (int k = 1; k <= 100; ++k) {
    moving[0] = 0.2 * std::sin(0.01 * k);
    command_arm(s, 0.01 * k, moving);
    s.advance_to(0.01 * k);
  }
  // The ramp's last step lands on the command (m/s): equal to rounding.
  CHECK_THAT(s.base_velocity().x(), Catch::Matchers::WithinAbs(0.3, 1e-12));
  s.safe_stop(1.0, "test");
  CHECK(s.stopped());
  CHECK(s.stop_reason() == "test");
  const Vector6 q_stop = s.q();
  command_arm(s, 1.0, q_stop + Vector6::Constant(0.5));  // ignored after the stop
  s.advance_to(1.5);
  CHECK_THAT(s.base_velocity().norm(),
             Catch::Matchers::WithinAbs(0.0, 1e-12));  // 0.3 m/s at 1 m/s^2: 0.3 s
  CHECK((s.q() - q_stop).cwiseAbs().maxCoeff() < 0.01);
  s.advance_to(2.0);
  CHECK((s.q() - s.setpoint()).cwiseAbs().maxCoeff() < 1e-4);
  CHECK((s.setpoint() - q_stop).norm() == 0.0);
}

TEST_CASE("sim: a platform pose command moves the base there", "[sim]") {
  SimInterface s;
  runtime::State d = commands(s);
  d.at(1, 0) = 0.2;
  d.at(1, 1) = -0.1;
  d.at(1, 2) = 0.3;
  d.set_updated(1);
  s.write(0.0, d);
  s.advance_to(10.0);
  CHECK_THAT(s.base_pose().x(), Catch::Matchers::WithinAbs(0.2, 1e-3));
  CHECK_THAT(s.base_pose().y(), Catch::Matchers::WithinAbs(-0.1, 1e-3));
  CHECK_THAT(s.base_pose().z(), Catch::Matchers::WithinAbs(0.3, 1e-3));
}

TEST_CASE("sim: options are parsed and checked", "[sim]") {
  const SimConfig c = sim_config_from_options({{"odometry_delay", "0.05"},
                                               {"odometry_rate", "20"},
                                               {"scenario", "rotate"},
                                               {"q0", "qz"},
                                               {"speed", "0.3"},
                                               {"friction", "1"}});
  CHECK(c.odometry_delay_s == 0.05);
  CHECK(c.odometry_rate_hz == 20.0);
  CHECK(c.friction);
  CHECK(c.q0.norm() == 0.0);
  CHECK(c.script.segments().size() == 3);
  CHECK_THAT(c.script.segments()[0].twist.z(), Catch::Matchers::WithinRel(0.3, 1e-12));
  CHECK_THROWS_WITH(sim_config_from_options({{"odometry_dealy", "1"}}),
                    Catch::Contains("unknown sim option 'odometry_dealy'"));
  CHECK_THROWS_WITH(sim_config_from_options({{"odometry_rate", "fast"}}),
                    Catch::Contains("not a number"));
  CHECK_THROWS_WITH(sim_config_from_options({{"odometry_rate", "0"}}),
                    Catch::Contains("0 is outside [0.01, 100000] Hz"));
  CHECK_THROWS_WITH(sim_config_from_options({{"scenario", "spin"}}),
                    Catch::Contains("unknown scenario 'spin'"));
  CHECK_THROWS_WITH(sim_config_from_options({{"q0", "1,2"}}), Catch::Contains("six"));
}

TEST_CASE("sim: advancing, sampling and commanding do not allocate", "[sim]") {
  SimConfig c;
  c.script = BaseScript::translate();
  SimInterface s(c);
  runtime::State m = sensors(s);
  runtime::State d = commands(s);
  std::array<double, 12> probe{};
  auto cycle = [&](int k) {
    const double t = 0.01 * k;
    s.advance_to(t);
    s.read(t, m);
    for (int i = 0; i < 6; ++i) d.at(0, i) = m.at(0, i) + 0.001 * std::sin(t);
    d.set_updated(0);
    s.write(t, d);
    s.probe(probe);
  };
  for (int k = 0; k < 10; ++k) cycle(k);
  const long before = mmca::test::allocation_count();
  for (int k = 10; k < 400; ++k) cycle(k);
  CHECK(mmca::test::allocation_count() - before == 0);
  CHECK(s.base_pose().x() > 0.1);
}
