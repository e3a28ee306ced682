// The simulator's fault stop (language.md 5.6): an unmapped FAULT EVENT ends the run with the
// result `fault` naming the node and the event, at the instant the runtime stops. Oracles: the
// analytic time (x' = 1 from 0 meets x >= 0.495 s at t = 0.495 s in continuous time, so at the
// 100 Hz instant 0.5 s sampled), and the runtime itself (runtime::Engine on the same IR).
#include <catch2/catch.hpp>

#include <memory>
#include <string>

#include "mmca/runtime/engine.hpp"
#include "mmca/simulation/simulator.hpp"
#include "models.hpp"
#include "spec_interface.hpp"

using namespace mmca;
using namespace mmca::simulation;
using simulation::test::compile;
using simulation::test::SpecInterface;

namespace {

std::string wait_spec(bool map_give_up) {
  return std::string(simulation::test::kHeader) + R"(
INITNODE = Wait;
PRIMITIVE Wait_Or_Give_Up
  VAR x : s;
  ENTRY x = 0;
  FLOW x' = 1;
  EVENT Done WHEN x >= 2 s;
  FAULT EVENT Give_Up WHEN x >= 0.495 s;
END
BEGIN
  NAME = Wait;
  TYPE = Wait_Or_Give_Up;
  TRANSITION[Done] = End;
)" + (map_give_up ? "  TRANSITION[Give_Up] = End;\n" : "") +
         "END\n";
}

}  // namespace

TEST_CASE("simulate: an unmapped fault event ends the run in the fault result",
          "[simulator][fault_event]") {
  const ir::Program p = compile(wait_spec(false));
  const std::string message =
      "node 'Wait' (type Wait_Or_Give_Up): fault event 'Give_Up' has no TRANSITION: safe stop";
  for (const double cycle : {0.0, 0.01}) {
    INFO("cycle " << cycle);
    Options o;
    o.cycle_s = cycle;
    o.horizon_s = 5.0;
    Simulator sim(p, o);
    const Result r = sim.run(initial_state(p));
    CHECK(r.outcome == Outcome::Fault);
    CHECK(std::string(outcome_name(r.outcome)) == "fault");
    CHECK(r.message == message);
    CHECK_THAT(r.time_s, Catch::Matchers::WithinAbs(cycle > 0 ? 0.5 : 0.495, 1e-6));
    CHECK(r.node == 0);  // stopped in Wait, not End
    CHECK_FALSE(r.t_end);
    REQUIRE_FALSE(r.events.empty());
    CHECK(r.events.back().fault);
    CHECK(r.events.back().event == 1);
  }
  // the runtime stops at the same instant with the same words
  SpecInterface iface(p);
  runtime::Engine engine(iface);
  runtime::PrimitiveRegistry models_only;
  engine.add(std::make_shared<const ir::Program>(p), {}, models_only);
  const auto rr = engine.run_for(5.0);
  REQUIRE(rr.fault);
  CHECK(rr.fault->message == message);
  CHECK_THAT(rr.fault->t_s, Catch::Matchers::WithinAbs(0.5, 1e-9));
}

TEST_CASE("simulate: a mapped fault event is an ordinary jump", "[simulator][fault_event]") {
  const ir::Program p = compile(wait_spec(true));
  Options o;
  o.cycle_s = 0.01;
  o.horizon_s = 5.0;
  Simulator sim(p, o);
  const Result r = sim.run(initial_state(p));
  CHECK(r.outcome == Outcome::End);
  REQUIRE(r.t_end);
  CHECK_THAT(*r.t_end, Catch::Matchers::WithinAbs(0.5, 1e-6));  // the first instant after 0.495 s
}
