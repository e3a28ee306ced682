// The event rules of the simulator: declaration-order priority, sensor-driven events from a
// schedule, invariants, grazing guards on entry, parameter overrides.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "mmca/simulation/setup.hpp"
#include "mmca/simulation/simulator.hpp"
#include "models.hpp"

using namespace mmca;
using namespace mmca::simulation;
using simulation::test::compile;

namespace {
// The event rules are the loop's, whatever the integrator: each case runs with CVODE's BDF,
// the explicit Dormand–Prince pair and auto.
Options with_method() {
  Options o;
  o.method = GENERATE(Method::Bdf, Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4);
  return o;
}
}  // namespace

namespace {
// x' = 1; First and Second become true together at x = 1; Lost is sensor-driven.
std::string race_spec(const char* first_target) {
  return std::string(simulation::test::kHeader) + R"(
INITNODE = Run;
PRIMITIVE Mover
  PARAM Speed : m/s IN [0, 10] = 1;
  VAR x : m;
  FLOW x' = Speed;
  INVARIANT x <= 3;
  EVENT First WHEN x >= 1;
  EVENT Second WHEN x >= 1;
  EVENT Lost;
END
PRIMITIVE Idle
  VAR x : m;
  EVENT Never WHEN x >= 100;
END
BEGIN
  NAME = Run;
  TYPE = Mover;
  TRANSITION[First] = )" +
         first_target + R"(;
  TRANSITION[Second] = B;
  TRANSITION[Lost] = B;
END
BEGIN
  NAME = A;
  TYPE = Idle;
END
BEGIN
  NAME = B;
  TYPE = Idle;
END
VERIFY
  INIT x = 0;
  HORIZON = 5 s;
END
)";
}
}  // namespace

TEST_CASE("simultaneous events: the first in declaration order is taken", "[simulation]") {
  const ir::Program p = compile(race_spec("A"));
  Simulator sim(p, with_method());
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.events.size() == 1);
  CHECK_THAT(r.events[0].time_s, Catch::Matchers::WithinAbs(1.0, 1e-7));
  CHECK(p.nodes[static_cast<std::size_t>(r.events[0].to)].name == "A");
  CHECK(r.events[0].event == 0);
  CHECK(r.outcome == Outcome::Horizon);
}

TEST_CASE("sensor-driven events come from the schedule", "[simulation]") {
  const ir::Program p = compile(race_spec("A"));
  Options o = with_method();
  o.schedule = {{0.25, "Lost"}, {0.5, "Lost"}};  // the second finds node B: ignored
  Simulator sim(p, o);
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.events.size() == 2);
  CHECK(r.events[0].time_s == 0.25);
  CHECK(r.events[0].scheduled);
  CHECK(p.nodes[static_cast<std::size_t>(r.events[0].to)].name == "B");
  CHECK(r.events[1].ignored);
  CHECK_THAT(r.x[0], Catch::Matchers::WithinAbs(0.25, 1e-9));  // x stops flowing in B
}

TEST_CASE("an invariant left without an event stops the run and names the variable",
          "[simulation]") {
  const ir::Program p = compile(std::string(simulation::test::kHeader) + R"(
INITNODE = Go;
PRIMITIVE Walk
  VAR x : m;
  VAR y : m;
  FLOW x' = 1;
  INVARIANT y <= 1 AND x <= 3;
  EVENT Late WHEN x >= 10;
END
BEGIN
  NAME = Go;
  TYPE = Walk;
  TRANSITION[Late] = End;
END
)");
  Simulator sim(p, with_method());
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.outcome == Outcome::InvariantViolation);
  CHECK_THAT(r.time_s, Catch::Matchers::WithinAbs(3.0, 1e-6));
  CHECK(r.violated_vars == std::vector<int>{*p.find_variable("x")});
  CHECK(r.message.find("x <= 3") != std::string::npos);
}

TEST_CASE("an invariant left from its boundary at entry stops the run", "[simulation]") {
  // x = 1 on x <= 1 at t = 0, x' = 1: outside at once (CVODE's root finding keeps a function
  // that is exactly 0 at a restart inactive; the loop catches it after the first step).
  const ir::Program p = compile(std::string(simulation::test::kHeader) + R"(
INITNODE = Go;
PRIMITIVE Walk
  VAR x : m;
  FLOW x' = 1;
  INVARIANT x <= 1;
  EVENT Late WHEN x >= 10;
END
BEGIN
  NAME = Go;
  TYPE = Walk;
  TRANSITION[Late] = End;
END
VERIFY
  INIT x = 1;
  HORIZON = 5 s;
END
)");
  Options o = with_method();
  o.rtol = 1e-10;
  o.atol = 1e-12;
  Simulator sim(p, o);
  const Result r = sim.run(initial_state(p));
  INFO("method " << method_name(o.method));
  REQUIRE(r.outcome == Outcome::InvariantViolation);
  CHECK(r.time_s < 0.01);
  CHECK_THAT(r.x[0], Catch::Matchers::WithinAbs(1.0 + r.time_s, 1e-9));
}

TEST_CASE("a guard that keeps holding across a self-loop is zero-time Zeno", "[simulation]") {
  // Run -> Run at x = 1: on re-entry First's guard holds and the flow does not leave it.
  const ir::Program p = compile(race_spec("Run"));
  Options o = with_method();
  o.zeno_jumps = 10;
  Simulator sim(p, o);
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.outcome == Outcome::Zeno);
  CHECK_THAT(r.time_s, Catch::Matchers::WithinAbs(1.0, 1e-7));
  CHECK(r.zeno_cycle == std::vector<int>{0, 0});
  CHECK(r.message.find("Run -(First)-> Run") != std::string::npos);
}

TEST_CASE("a parameter override changes the folded model", "[simulation]") {
  const ir::Program p0 = compile(race_spec("A"));
  CHECK_THROWS_WITH(check_param(p0, "Run.Speed", 11.0), Catch::Contains("outside"));
  CHECK_THROWS_WITH(check_param(p0, "Run.Sped", 1.0), Catch::Contains("no parameter"));
  CHECK_THROWS_WITH(check_param(p0, "Nope.Speed", 1.0), Catch::Contains("no node"));
  compiler::Options co;
  co.param_overrides = {check_param(p0, "Run.Speed", 4.0)};
  const ir::Program p = compile(race_spec("A"), co);
  CHECK(param_value(p, "Run", "Speed") == 4.0);
  Simulator sim(p, {});
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.events.size() == 1);
  CHECK_THAT(r.events[0].time_s, Catch::Matchers::WithinAbs(0.25, 1e-7));
}

TEST_CASE("command-line assignments are parsed and checked", "[simulation]") {
  CHECK(parse_assignment("x=0.5") == std::pair<std::string, double>("x", 0.5));
  CHECK_THROWS_WITH(parse_assignment("x"), Catch::Contains("NAME=VALUE"));
  CHECK_THROWS_WITH(parse_assignment("x=nan"), Catch::Contains("finite"));
  CHECK_THROWS_WITH(parse_assignment("x=1e999"), Catch::Contains("finite"));
  const ir::Program p = compile(race_spec("A"));
  std::vector<double> x = initial_state(p);
  apply_inits(p, x, {{"x", 2.0}});
  CHECK(x[0] == 2.0);
  CHECK_THROWS_WITH(apply_inits(p, x, {{"y", 2.0}}), Catch::Contains("the variables are: x"));
}
