// The simulator's one value for ENTRY x IN [lo, hi] (language.md 5.6): the held value clamped
// into the range, then the = resets on that value. Oracles: the closed form (x falls at 1 m/s
// from the chosen value, so End comes after it; y = x + 1) and the runtime on the same IR.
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

std::string spec(const std::string& initial, double lo, double hi) {
  return std::string(simulation::test::kHeader) + "INITNODE = " + initial + ";\n" + R"(
PRIMITIVE Go
  VAR x : m;
  FLOW x' = 1 m/s;
  EVENT Next WHEN x >= 0.995 m;
END
PRIMITIVE Hold
  VAR x : m;
  VAR y : m;
  ENTRY x IN [)" +
         std::to_string(lo) + ", " + std::to_string(hi) + R"(];
  ENTRY y = x + 1 m;
  FLOW x' = -1 m/s;
  EVENT Done WHEN x <= 0.005 m;
END
BEGIN  NAME = A;  TYPE = Go;  TRANSITION[Next] = B;  END
BEGIN  NAME = B;  TYPE = Hold;  TRANSITION[Done] = End;  END
)";
}

}  // namespace

TEST_CASE("simulate: a range reset takes the held value clamped into the range",
          "[simulator][entry_range]") {
  const ir::Program p = compile(spec("B", 2.0, 3.0));
  Options o;
  o.cycle_s = 0.0;  // continuous time: End exactly when x reaches 0
  o.horizon_s = 10.0;
  for (const auto& [held, chosen] :
       std::vector<std::pair<double, double>>{{2.5, 2.5}, {0.0, 2.0}, {5.0, 3.0}}) {
    INFO("held " << held);
    Simulator sim(p, o);
    const Result r = sim.run(std::vector<double>{held, 0.0});
    REQUIRE(r.outcome == Outcome::End);
    REQUIRE(r.t_end);
    CHECK_THAT(*r.t_end, Catch::Matchers::WithinAbs(chosen - 0.005, 1e-6));
    CHECK_THAT(r.x[1], Catch::Matchers::WithinAbs(chosen + 1.0, 1e-12));  // y = the fresh x + 1
  }
  // A jump into B at t = 0.995 s: x arrives at 0.995 (< lo = 2) and enters at 2; End 1.995 s
  // later. (The guards sit 5 mm off the 100 Hz instants: no tie for the sampled comparison.)
  const ir::Program q = compile(spec("A", 2.0, 3.0));
  Simulator sim(q, o);
  const Result r = sim.run(std::vector<double>{0.0, 0.0});
  REQUIRE(r.outcome == Outcome::End);
  CHECK_THAT(*r.t_end, Catch::Matchers::WithinAbs(2.99, 1e-6));
  CHECK_THAT(r.x[1], Catch::Matchers::WithinAbs(3.0, 1e-9));
}

TEST_CASE("simulate: the range choice is the runtime's", "[simulator][entry_range]") {
  const ir::Program p = compile(spec("A", 2.0, 3.0));
  Options o;
  o.cycle_s = runtime_period_s(p);
  o.horizon_s = 10.0;
  Simulator sim(p, o);
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.outcome == Outcome::End);
  SpecInterface iface(p);
  runtime::Engine engine(iface);
  runtime::PrimitiveRegistry models_only;
  engine.add(std::make_shared<const ir::Program>(p), {}, models_only);
  const auto rr = engine.run_for(10.0);
  CHECK(rr.reason == runtime::StopReason::AllEnded);
  CHECK_THAT(rr.t_end_s, Catch::Matchers::WithinAbs(*r.t_end, 1e-9));
}

TEST_CASE("simulate: an empty range ends the run in a fault", "[simulator][entry_range]") {
  const ir::Program p = compile(spec("B", 2.0, 3.0));
  ir::Program q = p;
  q.nodes[1].entry_ranges[0].hi = ir::make_const(1.0, ir::Dim::length());  // [2, 1]
  Options o;
  o.horizon_s = 5.0;
  Simulator sim(q, o);
  const Result r = sim.run(std::vector<double>{2.5, 0.0});
  CHECK(r.outcome == Outcome::Fault);
  CHECK(r.message ==
        "node 'B': the ENTRY range of 'x' is empty ([2, 1]): no behaviour of the "
        "model enters it");
}
