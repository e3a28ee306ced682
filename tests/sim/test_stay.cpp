// Stay (section 5 of the seed paper) on the simulated robot: with fresh odometry the
// end-effector stays put while the base moves; with delayed odometry it lags by about the
// base's travel over the delay, and the estimators take most of that away.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "alloc_counter.hpp"
#include "mmca/runtime/engine.hpp"
#include "mmca/sim/register.hpp"
#include "mmca/sim/sim_interface.hpp"
#include "mmca/sim/stay.hpp"

using namespace mmca;
using namespace mmca::sim;

namespace {
/// The spec of examples/stay/stay.mmca, as the compiler lowers it.
std::shared_ptr<ir::Program> stay_program() {
  auto p = std::make_shared<ir::Program>();
  p->files = {"stay.mmca"};
  p->interface.name = "Puma560_XR4000";
  ir::Channel arm{"arm", 6, std::vector<ir::Dim>(6, ir::Dim::angle()), 100.0, {}};
  ir::Channel platform{
      "platform", 3, {ir::Dim::length(), ir::Dim::length(), ir::Dim::angle()}, 10.0, {}};
  p->interface.channels = {arm, platform};
  ir::PrimitiveType t;
  t.name = "Stay";
  t.events = {"Unreachable"};
  p->types.push_back(t);
  ir::Node n;
  n.name = "Keep";
  n.type = "Stay";
  n.type_index = 0;
  ir::Event e;
  e.name = "Unreachable";
  n.events.push_back(e);
  ir::Transition tr;
  tr.event = 0;
  tr.target = ir::kEndNode;
  n.transitions.push_back(tr);
  p->nodes.push_back(n);
  p->initial_node = 0;
  return p;
}

struct Outcome {
  double peak_mm = 0.0;
  double rms_mm = 0.0;
  runtime::RunResult result;
  double max_joint_step = 0.0;  // largest change of a desired joint between cycles (rad)
  double joint_path = 0.0;      // sum over cycles of |q(k) - q(k-1)|_1 of the true joints (rad)
  double base_travel = 0.0;     // m
};

Outcome run_stay(SimConfig c, const std::string& estimator, double duration,
                 const std::string& compensation = "ik") {
  runtime::PrimitiveRegistry reg;
  runtime::InterfaceRegistry ifaces;
  register_sim(reg, ifaces);
  SimInterface s(std::move(c));
  runtime::Engine e(s);
  runtime::AutomatonOptions o;
  o.primitive_options["estimator"] = estimator;
  o.primitive_options["estimator_latency"] = std::to_string(s.config().odometry_delay_s);
  o.primitive_options["compensation"] = compensation;
  e.add(stay_program(), o, reg);
  const Vector3 ee0 = s.end_effector();
  Outcome out;
  Vector6 q_true = s.q();
  Vector3 base = s.base_pose();
  double sum2 = 0.0;
  int n = 0;
  Vector6 prev = s.q();
  const auto cols = e.trace_columns();
  const auto c_desired = static_cast<std::size_t>(
      std::find(cols.begin(), cols.end(), "desired.arm[0]") - cols.begin());
  REQUIRE(c_desired < cols.size());
  e.set_trace_sink([&](const runtime::TraceRecord& r) {
    if (r.kind != runtime::TraceKind::Cycle) return;
    const double d = (s.end_effector() - ee0).norm() * 1e3;
    out.peak_mm = std::max(out.peak_mm, d);
    sum2 += d * d;
    ++n;
    Vector6 q;
    for (int i = 0; i < 6; ++i) q[i] = r.values[c_desired + static_cast<std::size_t>(i)];
    out.max_joint_step = std::max(out.max_joint_step, (q - prev).cwiseAbs().maxCoeff());
    prev = q;
    out.joint_path += (s.q() - q_true).cwiseAbs().sum();
    q_true = s.q();
    out.base_travel += (s.base_pose().head<2>() - base.head<2>()).norm();
    base = s.base_pose();
  });
  out.result = e.run_for(duration);
  out.rms_mm = std::sqrt(sum2 / std::max(n, 1));
  return out;
}

SimConfig translate(double delay, double rate) {
  SimConfig c;
  c.odometry_delay_s = delay;
  c.odometry_rate_hz = rate;
  ScenarioParams sp;
  sp.start_s = 0.5;
  c.script = BaseScript::translate(sp);
  return c;
}
}  // namespace

TEST_CASE("stay: with fresh odometry the end-effector stays within a few millimetres", "[stay]") {
  // Odometry at the control rate, no delay: the pose used is at most one sample (10 ms) old;
  // at 0.2 m/s that is 2 mm, plus the servo's tracking error.
  const Outcome o = run_stay(translate(0.0, 100.0), "none", 3.5);  // the first leg
  CHECK(o.result.reason == runtime::StopReason::Duration);
  CHECK(o.peak_mm < 3.0);
  CHECK(o.max_joint_step < 0.01);  // one IK branch throughout: no jumps
}

TEST_CASE("stay: delayed odometry costs the base's travel over the delay", "[stay]") {
  const Outcome none = run_stay(translate(0.1, 10.0), "none", 3.5);
  // Between 0.2 m/s x 100 ms and 0.2 m/s x 200 ms (odometry age up to delay + 1/rate).
  CHECK(none.peak_mm > 20.0);
  CHECK(none.peak_mm < 45.0);
  const Outcome predict = run_stay(translate(0.1, 10.0), "predict", 3.5);
  const Outcome kalman = run_stay(translate(0.1, 10.0), "kalman", 3.5);
  CHECK(predict.peak_mm < none.peak_mm / 5.0);
  CHECK(kalman.peak_mm < none.peak_mm / 5.0);
}

TEST_CASE("stay: rotations of the base are rejected with the predictor", "[stay]") {
  SimConfig c;
  c.odometry_delay_s = 0.05;
  ScenarioParams sp;
  sp.start_s = 0.3;
  c.script = BaseScript::rotate(sp);
  const Outcome none = run_stay(c, "none", 2.5);
  const Outcome predict = run_stay(c, "predict", 2.5);
  CHECK(none.peak_mm > 15.0);
  CHECK(predict.peak_mm < none.peak_mm / 5.0);
}

TEST_CASE("stay: out of reach, Stay reports Unreachable and the arm holds", "[stay]") {
  SimConfig c;
  c.odometry_delay_s = 0.0;
  c.odometry_rate_hz = 100.0;
  c.script = BaseScript({{0.2, 10.0, Vector3(-0.5, 0.0, 0.0)}}, 10.0);  // backs away for ever
  runtime::PrimitiveRegistry reg;
  runtime::InterfaceRegistry ifaces;
  register_sim(reg, ifaces);
  SimInterface s(c);
  runtime::Engine e(s);
  e.add(stay_program(), {}, reg);
  const auto r = e.run_for(10.0);
  CHECK(r.reason == runtime::StopReason::AllEnded);
  const auto st = e.status(0);
  CHECK(st.last_event_name == "Unreachable");
  CHECK(st.last_event_t_s > 0.5);
  CHECK(st.last_event_t_s < 4.0);
  // The arm keeps the last setpoint it was given.
  s.advance_to(r.t_end_s + 1.0);
  CHECK((s.q() - s.setpoint()).cwiseAbs().maxCoeff() < 1e-3);
}

TEST_CASE("stay: the contract and its options", "[stay]") {
  const runtime::PrimitiveSpec spec = stay_spec();
  CHECK(spec.type == "Stay");
  CHECK(spec.params.empty());
  CHECK(spec.events == std::vector<std::string>{"Unreachable"});
  runtime::PrimitiveRegistry reg;
  runtime::InterfaceRegistry ifaces;
  register_sim(reg, ifaces);
  register_sim(reg, ifaces);  // idempotent
  SimInterface s;
  runtime::Engine e(s);
  runtime::AutomatonOptions o;
  o.primitive_options["estimator"] = "oracle";
  CHECK_THROWS_WITH(e.add(stay_program(), o, reg), Catch::Contains("unknown estimator 'oracle'"));
}

TEST_CASE("stay: a Stay cycle on the simulated robot does not allocate", "[stay]") {
  for (const char* mode : {"ik", "null_space"}) {
    INFO("compensation " << mode);
    runtime::PrimitiveRegistry reg;
    runtime::InterfaceRegistry ifaces;
    register_sim(reg, ifaces);
    SimConfig c = translate(0.1, 10.0);
    SimInterface s(c);
    runtime::Engine e(s);
    runtime::AutomatonOptions o;
    o.primitive_options["estimator"] = "kalman";
    o.primitive_options["estimator_latency"] = "0.1";
    o.primitive_options["compensation"] = mode;
    e.add(stay_program(), o, reg);
    for (int i = 0; i < 20; ++i) e.step();
    const long before = mmca::test::allocation_count();
    for (int i = 0; i < 200; ++i) e.step();  // through the first leg of the translation
    CHECK(mmca::test::allocation_count() - before == 0);
    CHECK(s.base_pose().x() > 0.1);
  }
}

TEST_CASE("stay: null-space compensation beside the IK Stay in one run", "[stay][null_space]") {
  // The same base motions (the translate and rotate scripts, fresh and delayed odometry) under
  // both modes; the table is the comparison of issue 12 (peak and RMS end-effector deviation,
  // the joints' travel). Eq. (1) keeps the end-effector in the kinematic limit to 1e-6
  // ([behavior]); here the real servo, the odometry and the base's own motion add to it.
  SimConfig rot;
  rot.odometry_delay_s = 0.0;
  rot.odometry_rate_hz = 100.0;
  ScenarioParams sp;
  sp.start_s = 0.3;
  rot.script = BaseScript::rotate(sp);
  struct Case {
    const char* name;
    SimConfig config;
    const char* estimator;
    double duration;
  };
  // With `none` there is no model of the base's velocity and the null-space mode takes the
  // commanded twist for it (it leads the acceleration-limited base); the others model it.
  const Case cases[] = {{"translate, fresh, none", translate(0.0, 100.0), "none", 3.5},
                        {"translate, fresh, predict", translate(0.0, 100.0), "predict", 3.5},
                        {"translate, 100 ms, predict", translate(0.1, 10.0), "predict", 3.5},
                        {"rotate, fresh, predict", rot, "predict", 2.5}};
  std::printf("%-28s %-11s %9s %9s %12s %12s %9s\n", "base motion", "mode", "peak mm", "rms mm",
              "joints rad", "max step", "base m");
  for (const Case& c : cases) {
    const Outcome ik = run_stay(c.config, c.estimator, c.duration, "ik");
    const Outcome ns = run_stay(c.config, c.estimator, c.duration, "null_space");
    for (const auto* o : {&ik, &ns}) {
      std::printf("%-28s %-11s %9.2f %9.2f %12.4f %12.5f %9.3f\n", c.name,
                  o == &ik ? "ik" : "null_space", o->peak_mm, o->rms_mm, o->joint_path,
                  o->max_joint_step, o->base_travel);
    }
    CHECK(ns.result.reason == runtime::StopReason::Duration);  // never Unreachable
    CHECK_THAT(ns.base_travel,
               Catch::Matchers::WithinAbs(ik.base_travel, 1e-3));  // the same base motion
    // The null-space arm follows the base like the IK one: the joints travel about as far
    // (the same compensating motion, found differently) and the end-effector stays put.
    CHECK(ns.joint_path == Approx(ik.joint_path).epsilon(0.25));
    CHECK(ns.max_joint_step < 0.01);
    CHECK(ns.peak_mm < ik.peak_mm + 10.0);
  }
}

TEST_CASE("stay: the compensation option is checked", "[stay][null_space]") {
  runtime::PrimitiveRegistry reg;
  runtime::InterfaceRegistry ifaces;
  register_sim(reg, ifaces);
  SimInterface s;
  runtime::Engine e(s);
  runtime::AutomatonOptions o;
  o.primitive_options["compensation"] = "magic";
  CHECK_THROWS_WITH(e.add(stay_program(), o, reg),
                    Catch::Contains("compensation 'magic': expected ik or null_space"));
}
