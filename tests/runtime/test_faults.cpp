// Every fault ends in the defined safe stop: the interface's safe_stop() is called with the
// reason, the run stops with StopReason::Fault, and the bad command never reaches the robot.
#include <catch2/catch.hpp>

#include <cmath>

#include "mmca/runtime/engine.hpp"
#include "primitives.hpp"
#include "programs.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

TEST_CASE("fault: a primitive that throws", "[fault]") {
  PrimitiveRegistry reg;
  reg.add(simple_spec<Thrower>("Thrower", {}, 0.25));
  FakeInterface iface;
  Engine e(iface);
  e.add(single_node_program("Thrower", {}), {}, reg);
  bool traced = false;
  e.set_trace_sink([&](const TraceRecord& r) { traced = traced || r.kind == TraceKind::Fault; });
  const auto r = e.run_for(5.0);
  CHECK(r.reason == StopReason::Fault);
  REQUIRE(r.fault);
  CHECK(r.fault->kind == FaultKind::PrimitiveThrew);
  CHECK_THAT(r.fault->t_s, Catch::Matchers::WithinAbs(0.25, 1e-12));  // s: integer-ns clock
  CHECK(r.fault->node == 0);
  CHECK_THAT(r.fault->message,
             Catch::Contains("node 'Only' (type Thrower) threw in desired_state()"));
  CHECK_THAT(r.fault->message, Catch::Contains("overcurrent"));
  CHECK(iface.stopped);
  CHECK_THAT(iface.stop_time, Catch::Matchers::WithinAbs(0.25, 1e-12));
  CHECK(iface.stop_reason == r.fault->message);
  CHECK(traced);
  // The run is over: running again does nothing.
  CHECK(e.run_for(1.0).reason == StopReason::Fault);
  CHECK_THAT(e.now_s(), Catch::Matchers::WithinAbs(0.25, 1e-12));
}

TEST_CASE("fault: a NaN in the desired state never reaches the robot", "[fault]") {
  PrimitiveRegistry reg;
  reg.add(simple_spec<NanMaker>("NanMaker", {}, 0.1));
  FakeInterface iface;
  Engine e(iface);
  e.add(single_node_program("NanMaker", {}), {}, reg);
  const auto r = e.run_for(5.0);
  REQUIRE(r.fault);
  CHECK(r.fault->kind == FaultKind::NonFiniteDesired);
  CHECK_THAT(r.fault->message, Catch::Contains("channel 'arm'[2]"));
  CHECK_THAT(r.fault->t_s, Catch::Matchers::WithinAbs(0.1, 1e-12));
  CHECK(iface.stopped);
  for (double v : iface.arm) CHECK(std::isfinite(v));
  CHECK(iface.arm_writes.size() == 10);  // 0 .. 90 ms
}

TEST_CASE("fault: an interface that stops answering", "[fault]") {
  DoorNumbers d;
  auto p = door_program(d);
  FakeInterface iface;
  iface.silent_from = 0.3;
  EngineOptions o;
  o.interface_miss_limit = 5;
  Engine e(iface, o);
  PrimitiveRegistry none;
  e.add(p, {}, none);
  const auto r = e.run_for(10.0);
  REQUIRE(r.fault);
  CHECK(r.fault->kind == FaultKind::InterfaceTimeout);
  // Misses at 0.30, 0.31, 0.32, 0.33, 0.34 s: the fifth is the fault.
  CHECK_THAT(r.fault->t_s, Catch::Matchers::WithinAbs(0.34, 1e-12));
  CHECK_THAT(r.fault->message, Catch::Contains("stopped answering: 5 consecutive cycles"));
  CHECK_THAT(r.fault->message, Catch::Contains("since t=0.300000 s"));
  CHECK(iface.stopped);
  // The automaton was not run on stale data: 30 cycles ran before the silence.
  CHECK(e.status(0).node_name == "Approach");
}

TEST_CASE("fault: a streak of overruns", "[fault]") {
  PrimitiveRegistry reg;
  reg.add(simple_spec<Slow>("Slow", {}, 0.05, 0.025));  // 25 ms of work at 100 Hz from 50 ms
  FakeInterface iface;
  EngineOptions o;
  o.mode = ClockMode::RealTime;
  o.overrun_streak_limit = 3;
  o.realtime_priority = false;
  o.lock_memory = false;
  Engine e(iface, o);
  e.add(single_node_program("Slow", {}), {}, reg);
  const auto r = e.run_for(5.0);
  REQUIRE(r.fault);
  CHECK(r.fault->kind == FaultKind::OverrunStreak);
  CHECK_THAT(r.fault->message, Catch::Contains("overran its 10.000 ms period 3 times in a row"));
  CHECK(iface.stopped);
  const auto s = e.stats(0);
  CHECK(s.overruns >= 3);
  CHECK(s.max_overrun_streak == 3);
  CHECK(s.missed_deadlines >= 6);  // each 25 ms cycle skips at least two deadlines
  CHECK(r.t_end_s < 1.0);
}

TEST_CASE("fault: jump() returning an undeclared event index", "[fault]") {
  PrimitiveRegistry reg;
  reg.add(simple_spec<BadJump>("BadJump", {"A"}));
  FakeInterface iface;
  Engine e(iface);
  e.add(single_node_program("BadJump", {"A"}), {}, reg);
  const auto r = e.run_for(1.0);
  REQUIRE(r.fault);
  CHECK_THAT(r.fault->message, Catch::Contains("jump() returned 7 but the type declares 1 events"));
  CHECK(iface.stopped);
}
