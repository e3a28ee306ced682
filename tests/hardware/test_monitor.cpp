// Runtime monitors: a node invariant left at the analytically known time, a measured binding,
// and atoms with inputs left out.
#include <catch2/catch.hpp>

#include <cmath>

#include "mmca/runtime/engine.hpp"
#include "mmca/runtime/monitor.hpp"
#include "programs.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

TEST_CASE("monitor: ex' = -ex from 0.3 leaves `ex >= 0.1` at t = ln 3", "[monitor]") {
  // ex(t) = 0.3 e^{-t} < 0.1  <=>  t > ln 3 = 1.0986 s: at 100 Hz the first cycle that sees it
  // is the one at 1.10 s (the model state after the cycle at 1.09 s is ex(1.10)).
  auto p = decay_program(1.0, 0.3, 0.005);
  p->nodes[0].invariant = op(Op::And, {op(Op::Le, {var(0), num(0.5, Dim::length())}),
                                       op(Op::Ge, {var(0), num(0.1, Dim::length())})});
  FakeInterface iface;
  EngineOptions eo;
  eo.monitors = true;
  Engine engine(iface, eo);
  engine.add(p);
  const RunResult r = engine.run_for(5.0);
  REQUIRE(r.fault.has_value());
  CHECK(r.fault->kind == FaultKind::MonitorViolation);
  const double t_cross = std::log(3.0);
  CHECK(r.fault->t_s > t_cross - 0.011);
  CHECK(r.fault->t_s < t_cross + 0.011);
  CHECK_THAT(r.fault->message, Catch::Contains("node Servo") && Catch::Contains("ex >= 0.1") &&
                                   Catch::Contains("ex = 0.09") && Catch::Contains("bound 0.1"));
  CHECK(iface.stopped);  // the safe stop was taken

  // Without monitors the same program runs to End (the guard |ex| <= 0.005 at ln 60 = 4.09 s).
  FakeInterface iface2;
  Engine plain(iface2);
  plain.add(p);
  const RunResult r2 = plain.run_for(5.0);
  CHECK_FALSE(r2.fault.has_value());
  CHECK(r2.reason == StopReason::AllEnded);
}

TEST_CASE("monitor: a VAR named channel_i is the measured element", "[monitor]") {
  auto p = decay_program(1.0, 0.3, 0.005);
  const int q = add_var(*p, "arm_2", Dim::angle());
  p->nodes[0].invariant = op(Op::Le, {var(q, Dim::angle()), num(0.5, Dim::angle())});
  FakeInterface iface;
  const Monitor m(*p, iface.info().sensors);
  REQUIRE(m.bindings() == std::vector<std::string>{"arm_2 <- arm[2]"});
  CHECK(m.monitored_atoms() == 1);

  iface.arm[2] = 0.7;  // the model's arm_2 stays 0: only the measurement can break the bound
  EngineOptions eo;
  eo.monitors = true;
  Engine engine(iface, eo);
  engine.add(p);
  const RunResult r = engine.run_for(1.0);
  REQUIRE(r.fault.has_value());
  CHECK(r.fault->kind == FaultKind::MonitorViolation);
  CHECK(r.fault->t_s == 0.0);
  CHECK_THAT(r.fault->message, Catch::Contains("arm_2 = 0.7") && Catch::Contains("bound 0.5"));
}

TEST_CASE("monitor: atoms over node inputs are not monitored, and say so", "[monitor]") {
  auto p = decay_program(1.0, 0.3, 0.005);
  ir::Input in;
  in.name = "w";
  in.dim = Dim::length();
  in.range = {-1.0, 1.0};
  p->nodes[0].inputs.push_back(in);
  p->nodes[0].invariant =
      op(Op::And, {op(Op::Le, {ir::make_input(0, Dim::length()), num(2.0, Dim::length())}),
                   op(Op::Le, {var(0), num(1.0, Dim::length())})});
  FakeInterface iface;
  const Monitor m(*p, iface.info().sensors);
  CHECK(m.monitored_atoms() == 1);
  CHECK(m.skipped_atoms() == 1);
  State measured(iface.info().sensors);
  std::array<char, 256> msg{};
  const std::array<double, 1> x{0.5};
  CHECK(m.check(0, x, measured, msg));
  const std::array<double, 1> y{1.5};
  CHECK_FALSE(m.check(0, y, measured, msg));
  CHECK_THAT(std::string(msg.data()), Catch::Contains("ex <= 1"));
  CHECK(m.check(ir::kEndNode, y, measured, msg));  // End has no invariant
}
