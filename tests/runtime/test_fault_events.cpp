// Fault events (language.md 5.6): an unmapped FAULT EVENT whose guard holds is the safe stop
// (FaultKind::FaultEvent naming the node and the event); mapped, it is an event like any other;
// it keeps its place in the declaration order. The times come from the program's math: x' = 1
// from 0 at 100 Hz, so t_node = x exactly at the cycle instants.
#include <catch2/catch.hpp>

#include "mmca/runtime/engine.hpp"
#include "programs.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

namespace {

// One node Wait of type Wait_Or_Give_Up: x' = 1, x := 0 on entry;
//   EVENT Early WHEN x >= early (ordinary), FAULT EVENT Give_Up WHEN x >= give_up,
//   EVENT Done WHEN x >= done -> End (each less 5 ms, so taken at the instant named).
// `map_give_up`: TRANSITION[Give_Up] = End; `map_early`: TRANSITION[Early] = End.
std::shared_ptr<ir::Program> wait_program(double early, double give_up, double done,
                                          bool map_give_up, bool map_early = false) {
  auto p = std::make_shared<ir::Program>(skeleton());
  const int t = add_type(*p, "Wait_Or_Give_Up", {"Early", "Give_Up", "Done"}, true);
  p->types[0].fault_events = {"Give_Up"};
  const int x = add_var(*p, "x", Dim::time());
  // x >= v - 5 ms: taken at the instant v whatever the rounding of x there (x = v +- 1e-15)
  auto ge = [&](double v) {
    return op(Op::Ge, {var(x, Dim::time()), num(v - 0.005, Dim::time())});
  };
  auto& n = add_node(*p, "Wait", t, {ge(early), ge(give_up), ge(done)});
  n.events[1].fault = true;
  add_reset(n, x, num(0.0, Dim::time()));
  add_flow(n, x, num(1.0));
  if (map_early) add_transition(*p, 0, 0, ir::kEndNode);
  if (map_give_up) add_transition(*p, 0, 1, ir::kEndNode);
  add_transition(*p, 0, 2, ir::kEndNode);
  p->initial_node = 0;
  return p;
}

RunResult run(std::shared_ptr<ir::Program> p, FakeInterface& iface) {
  PrimitiveRegistry reg;
  Engine e(iface);
  e.add(std::move(p), {}, reg);
  return e.run_for(5.0);
}

}  // namespace

TEST_CASE("fault event: unmapped it is the safe stop naming the node and the event",
          "[fault][fault_event]") {
  FakeInterface iface;
  // Early never holds (x >= 9 s), Give_Up at x >= 0.5 s, Done at x >= 1 s: the fault first.
  const auto r = run(wait_program(9.0, 0.5, 1.0, false), iface);
  CHECK(r.reason == StopReason::Fault);
  REQUIRE(r.fault);
  CHECK(r.fault->kind == FaultKind::FaultEvent);
  CHECK(std::string(fault_kind_name(r.fault->kind)) == "fault_event");
  CHECK(r.fault->message ==
        "node 'Wait' (type Wait_Or_Give_Up): fault event 'Give_Up' has no TRANSITION: safe stop");
  CHECK(r.fault->node == 0);
  // the first instant with t_node >= 0.5 s is 0.5 s (exact at the instants)
  CHECK_THAT(r.fault->t_s, Catch::Matchers::WithinAbs(0.5, 1e-9));
  CHECK(iface.stopped);
  CHECK(iface.stop_reason == r.fault->message);
}

TEST_CASE("fault event: mapped it is an ordinary transition", "[fault][fault_event]") {
  FakeInterface iface;
  const auto r = run(wait_program(9.0, 0.5, 1.0, true), iface);
  CHECK(r.reason == StopReason::AllEnded);
  CHECK_FALSE(r.fault);
  CHECK_THAT(r.t_end_s, Catch::Matchers::WithinAbs(0.5, 1e-9));
}

TEST_CASE("fault event: priority is the declaration order", "[fault][fault_event]") {
  SECTION("an earlier mapped event wins where both hold") {
    FakeInterface iface;
    // Early (mapped) and Give_Up both at x >= 0.5: Early is declared first.
    const auto r = run(wait_program(0.5, 0.5, 1.0, false, true), iface);
    CHECK(r.reason == StopReason::AllEnded);
    CHECK_FALSE(r.fault);
  }
  SECTION("an earlier unmapped ordinary event is ignored and no later event is tried") {
    FakeInterface iface;
    // Early (unmapped) holds from 0.2 s on, so neither Give_Up nor Done is ever taken.
    const auto r = run(wait_program(0.2, 0.5, 1.0, false), iface);
    CHECK(r.reason == StopReason::Duration);
    CHECK_FALSE(r.fault);
  }
  SECTION("a later mapped event never preempts a fault that holds first") {
    FakeInterface iface;
    // Done at 0.3 s comes before Give_Up at 0.5 s in time: the run ends at Done.
    const auto r = run(wait_program(9.0, 0.5, 0.3, false), iface);
    CHECK(r.reason == StopReason::AllEnded);
    CHECK_THAT(r.t_end_s, Catch::Matchers::WithinAbs(0.3, 1e-9));
  }
}
