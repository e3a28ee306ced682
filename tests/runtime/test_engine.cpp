// The engine in simulated time: scheduling of several automata at their own rates, slow
// channels, injected and ignored events, the trace, access functions, reconfiguration.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "mmca/runtime/engine.hpp"
#include "primitives.hpp"
#include "programs.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

namespace {
std::shared_ptr<ir::Program> hold_program(double value) {
  return single_node_program("Hold", {"Stop"}, {quantity_decl("Value", ir::Dim::angle())},
                             {quantity_value("Value", value, ir::Dim::angle())});
}

PrimitiveRegistry test_registry() {
  PrimitiveRegistry r;
  r.add(hold_spec());
  r.add(simple_spec<BothChannels>("Both", {}));
  r.add(simple_spec<PlatformOnly>("PlatformOnly", {}));
  r.add(simple_spec<Pinger>("Pinger", {"Ping", "Quit"}, 0, 0.1));
  return r;
}
}  // namespace

TEST_CASE("engine: a slow channel is commanded at its declared rate", "[engine]") {
  auto reg = test_registry();
  FakeInterface iface;
  Engine e(iface);
  e.add(single_node_program("Both", {}), {}, reg);
  const auto r = e.run_for(1.0);
  CHECK(r.reason == StopReason::Duration);
  // Deadlines 0, 10 ms, ..., 1000 ms: 101 arm commands; the platform (RATE 10 Hz) 11.
  CHECK(iface.arm_writes.size() == 101);
  REQUIRE(iface.platform_writes.size() == 11);
  for (std::size_t i = 0; i < iface.platform_writes.size(); ++i) {
    CHECK_THAT(iface.platform_writes[i],
               Catch::Matchers::WithinAbs(0.1 * static_cast<double>(i), 1e-12));
  }
  CHECK(e.stats(0).cycles == 101);
}

TEST_CASE("engine: several automata, each at its own rate on its own channels", "[engine]") {
  auto reg = test_registry();
  FakeInterface iface;
  Engine e(iface);
  AutomatonOptions arm;
  arm.name = "arm";
  arm.rate_hz = 250.0;
  arm.channels = {"arm"};
  AutomatonOptions base;
  base.name = "base";
  base.rate_hz = 20.0;
  base.channels = {"platform"};
  e.add(hold_program(0.5), arm, reg);
  e.add(single_node_program("PlatformOnly", {}), base, reg);
  e.run_for(2.0);
  CHECK(e.stats(0).cycles == 501);
  CHECK(e.stats(1).cycles == 41);
  CHECK(iface.arm_writes.size() == 501);
  CHECK(iface.platform_writes.size() == 41);
  CHECK(iface.arm[3] == 0.5);
  // The engine's clock is integer ns: its times (t_ns 1e-9 s) and mean periods (a sum of
  // integer periods over their count) are exact to rounding.
  CHECK_THAT(iface.platform[2], Catch::Matchers::WithinAbs(2.0, 1e-12));
  CHECK_THAT(e.stats(0).period_mean_us, Catch::Matchers::WithinRel(4000.0, 1e-12));
  CHECK_THAT(e.stats(1).period_mean_us, Catch::Matchers::WithinRel(50000.0, 1e-12));
  // Simulated time: the loop wakes exactly at the deadline.
  CHECK(e.stats(0).jitter_us.max == 0.0);

  // A second automaton on a channel that is already driven is refused.
  FakeInterface iface2;
  Engine e2(iface2);
  e2.add(hold_program(0.5), arm, reg);
  AutomatonOptions clash;
  clash.channels = {"arm"};
  CHECK_THROWS_AS(e2.add(hold_program(0.1), clash, reg), BindError);
}

TEST_CASE("engine: events without a transition are traced and ignored", "[engine]") {
  auto reg = test_registry();
  FakeInterface iface;
  Engine e(iface);
  // Ping (event 0) has no TRANSITION; Quit would go to End.
  e.add(single_node_program("Pinger", {"Ping", "Quit"}, {}, {}, {0}), {}, reg);
  int ignored = 0;
  int cycles = 0;
  e.set_trace_sink([&](const TraceRecord& r) {
    ignored += r.kind == TraceKind::Ignored;
    cycles += r.kind == TraceKind::Cycle;
  });
  const auto r = e.run_for(0.5);
  CHECK(r.reason == StopReason::Duration);
  // Pinging from t_node >= 0.1 s: the cycles at 0.1 .. 0.5 s (41 of them).
  CHECK(ignored == 41);
  CHECK(cycles == 51);
  const auto st = e.status(0);
  CHECK(st.node_name == "Only");
  CHECK(st.last_event_name == "Ping");
  CHECK_THAT(st.last_event_t_s, Catch::Matchers::WithinAbs(0.5, 1e-12));
  CHECK_FALSE(st.ended);
}

TEST_CASE("engine: injected sensor-driven events take their transition at the next cycle",
          "[engine]") {
  DoorNumbers d;
  d.close_rate = 0.7;
  auto p = door_program(d);
  FakeInterface iface;
  Engine e(iface);
  PrimitiveRegistry none;
  e.add(p, {}, none);
  std::vector<std::pair<int, double>> moves;
  e.set_trace_sink([&](const TraceRecord& r) {
    if (r.kind == TraceKind::Transition || r.kind == TraceKind::End) {
      moves.emplace_back(r.target, static_cast<double>(r.t_ns) * 1e-9);
    }
  });
  e.run_for(2.2);  // Approach -> Grasp at 2.05 s
  REQUIRE(e.status(0).node_name == "Grasp");
  CHECK_THAT(e.status(0).time_in_node_s, Catch::Matchers::WithinAbs(0.15, 1e-12));
  REQUIRE(e.inject_event(0, "Lost_Grip"));
  e.run_for(0.01);
  CHECK(e.status(0).node_name == "Approach");
  CHECK(e.status(0).last_event_name == "Lost_Grip");
  // |ex| is already within tolerance: back to Grasp at the next cycle, then on to End.
  const auto r = e.run_for(10.0);
  CHECK(r.reason == StopReason::AllEnded);
  REQUIRE(moves.size() == 5);
  CHECK(moves[1].first == 0);
  CHECK_THAT(moves[1].second, Catch::Matchers::WithinAbs(2.21, 1e-12));
  CHECK(moves[2].first == 1);
  CHECK_THAT(moves[2].second, Catch::Matchers::WithinAbs(2.22, 1e-12));
  CHECK(moves[4].first == ir::kEndNode);
  // An event the node does not declare is ignored.
  CHECK(e.inject_event(0, "No_Such_Event"));
}

TEST_CASE("engine: the trace has a record per cycle with the declared columns", "[engine]") {
  auto reg = test_registry();
  FakeInterface iface;
  Engine e(iface);
  e.add(hold_program(0.25), {}, reg);
  const auto cols = e.trace_columns();
  REQUIRE(cols.size() == 6 + 3 + 6 + 3 + 1);
  CHECK(cols.front() == "arm[0]");
  CHECK(cols[9] == "desired.arm[0]");
  CHECK(cols.back() == "probe");
  std::vector<TraceRecord> records;
  e.set_trace_sink([&](const TraceRecord& r) { records.push_back(r); });
  e.run_for(0.1);
  REQUIRE(records.size() == 11);
  for (std::size_t i = 0; i < records.size(); ++i) {
    CHECK(records[i].kind == TraceKind::Cycle);
    CHECK(records[i].t_ns == static_cast<std::int64_t>(i) * 10'000'000);
    CHECK(records[i].value_count == cols.size());
    CHECK(records[i].values[9] == 0.25);   // desired arm[0]
    CHECK(records[i].values[18] == 42.0);  // probe
  }
  // Measured values are those read at the start of the cycle: the fake robot reached the first
  // command one cycle later.
  CHECK(records[0].values[0] == 0.0);
  CHECK(records[1].values[0] == 0.25);
  CHECK(e.trace_dropped() == 0);
}

TEST_CASE("engine: swap_program at a cycle boundary holds the commanded values", "[engine]") {
  auto reg = test_registry();
  FakeInterface iface;
  Engine e(iface);
  e.add(hold_program(1.0), {}, reg);
  e.run_for(0.5);
  CHECK(iface.arm[0] == 1.0);
  CHECK(e.status(0).generation == 0);
  e.swap_program(0, hold_program(2.0));
  CHECK(iface.arm[0] == 1.0);  // nothing changes before the next boundary
  e.run_for(0.01);
  CHECK(iface.arm[0] == 2.0);
  CHECK(e.status(0).generation == 1);
  CHECK(e.status(0).time_in_node_s == 0.0);
  CHECK(e.program(0)->nodes[0].params[0].number == 2.0);
  // A program that does not bind is refused, and nothing changes.
  CHECK_THROWS_AS(e.swap_program(0, single_node_program("Unknown", {})), BindError);
  e.run_for(0.1);
  CHECK(e.status(0).generation == 1);
  CHECK(iface.arm[0] == 2.0);
}

TEST_CASE("engine: swap_node replaces a node's parameters and re-enters it", "[engine]") {
  auto reg = test_registry();
  FakeInterface iface;
  Engine e(iface);
  auto p = hold_program(1.0);
  e.add(p, {}, reg);
  e.run_for(0.3);
  ir::Node replacement = p->nodes[0];
  replacement.params[0].number = 3.0;
  e.swap_node(0, replacement);
  e.run_for(0.01);
  CHECK(iface.arm[5] == 3.0);
  CHECK(e.status(0).time_in_node_s == 0.0);  // re-entered at the boundary
  e.run_for(0.1);
  CHECK_THAT(e.status(0).time_in_node_s, Catch::Matchers::WithinAbs(0.1, 1e-12));
  // A node swap keeps the type.
  replacement.type = "Other";
  CHECK_THROWS_AS(e.swap_node(0, replacement), BindError);
  replacement = p->nodes[0];
  replacement.name = "Nope";
  CHECK_THROWS_AS(e.swap_node(0, replacement), BindError);
}

TEST_CASE("engine: a model node swap changes the flow mid-run", "[engine]") {
  // Pull at 0.5 rad/s; after 1 s swap to 1.0 rad/s: Ready at 1 s + (pi/2) / 1.0 (re-entered,
  // phi reset to 0 by ENTRY).
  DoorNumbers d;
  auto p = door_program(d);
  p->initial_node = 2;
  FakeInterface iface;
  Engine e(iface);
  PrimitiveRegistry none;
  e.add(p, {}, none);
  e.run_for(1.0);
  ir::Node faster = p->nodes[2];
  faster.flows[0].rhs = num(1.0);
  e.swap_node(0, faster);
  const auto r = e.run_for(10.0);
  CHECK(r.reason == StopReason::AllEnded);
  CHECK_THAT(e.status(0).last_event_t_s,
             Catch::Matchers::WithinAbs(1.01 + std::ceil(M_PI / 2 / 0.01) * 0.01, 1e-12));
}
