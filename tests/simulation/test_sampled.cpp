// The simulator's sampled cycle (Options::cycle_s, docs/language.md 5.6) against two independent
// oracles: analytic switching instants (x' = -K x with the guard x <= c is taken at the first
// k·T >= ln(x0 / c) / K), and the runtime itself (runtime::Engine running the same IR on model
// primitives: RK4 per cycle), whose node switches must fall on the same cycles.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "mmca/runtime/engine.hpp"
#include "mmca/runtime/registry.hpp"
#include "mmca/simulation/report.hpp"
#include "mmca/simulation/simulator.hpp"
#include "models.hpp"
#include "spec_interface.hpp"

using namespace mmca;
using namespace mmca::simulation;
using simulation::test::compile;
using simulation::test::SpecInterface;

namespace {

Options sampled(double period, Method m = Method::Bdf) {
  Options o;
  o.method = m;
  o.cycle_s = period;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}

struct Switch {
  int from, event, to;
  long cycle;
  bool operator==(const Switch&) const = default;
};

std::string describe(const std::vector<Switch>& v) {
  std::string s;
  for (const auto& w : v)
    s += std::to_string(w.from) + "-" + std::to_string(w.event) + "->" + std::to_string(w.to) +
         "@" + std::to_string(w.cycle) + " ";
  return s;
}

/// The runtime's switches: the Engine in simulated time, injections as `mmca run` makes them
/// (run up to the injection's time, then inject).
std::vector<Switch> runtime_switches(const ir::Program& p, double horizon,
                                     const std::vector<ScheduledEvent>& schedule) {
  SpecInterface iface(p);
  runtime::Engine engine(iface);
  runtime::PrimitiveRegistry models_only;
  engine.add(std::make_shared<const ir::Program>(p), {}, models_only);
  const auto period_ns = std::llround(runtime_period_s(p) * 1e9);
  std::vector<Switch> out;
  engine.set_trace_sink([&](const runtime::TraceRecord& r) {
    if (r.kind == runtime::TraceKind::Transition || r.kind == runtime::TraceKind::End)
      out.push_back({r.node, r.event, r.target, static_cast<long>(r.t_ns / period_ns)});
  });
  double elapsed = 0.0;
  for (const auto& s : schedule) {
    const auto res = engine.run_for(s.time_s - elapsed);
    elapsed = s.time_s;
    if (res.reason != runtime::StopReason::Duration) return out;
    engine.inject_event(0, s.event);
  }
  engine.run_for(horizon - elapsed);
  return out;
}

std::vector<Switch> simulated_switches(const ir::Program& p, double horizon,
                                       const std::vector<ScheduledEvent>& schedule,
                                       Method m = Method::Bdf) {
  Options o = sampled(runtime_period_s(p), m);
  o.horizon_s = horizon;
  o.schedule = schedule;
  Simulator sim(p, o);
  const Result r = sim.run(initial_state(p));
  std::vector<Switch> out;
  for (const auto& e : r.events) {
    if (e.ignored) continue;
    const double k = e.time_s / o.cycle_s;
    CHECK(std::abs(k - std::round(k)) < 1e-6);  // every event on a cycle instant
    out.push_back({e.from, e.event, e.to, std::lround(k)});
  }
  return out;
}

}  // namespace

TEST_CASE("sampled cycle: x' = -K x leaves at the first instant after ln(x0 / c) / K",
          "[sampled]") {
  const ir::Program p = compile(simulation::test::decay_spec());  // x0 = 2, K = 1.5, c = 0.1
  const double t_star = std::log(20.0) / 1.5;                     // 1.99715 s
  for (const double period : {0.01, 0.05, 0.1, 0.3, 0.7}) {
    for (Method m :
         {Method::Bdf, Method::Adams, Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4}) {
      Simulator sim(p, sampled(period, m));
      const Result r = sim.run(initial_state(p));
      INFO("T = " << period);
      REQUIRE(r.outcome == Outcome::End);
      REQUIRE(r.events.size() == 1);
      const double expected = std::ceil(t_star / period) * period;
      CHECK_THAT(r.t_end.value(), Catch::Matchers::WithinAbs(expected, 1e-9));
      // The state of the instant, not of the located crossing.
      CHECK(r.x[0] == Approx(2.0 * std::exp(-1.5 * expected)).epsilon(1e-7));
    }
  }
  // The continuous idealization locates the crossing itself.
  Simulator cont(p, sampled(0.0));
  CHECK(cont.run(initial_state(p)).t_end.value() == Approx(t_star).epsilon(1e-8));
}

TEST_CASE("sampled cycle: no event on the cycle of entry and at most one transition per cycle",
          "[sampled]") {
  // A guard that holds already at the start: continuous time takes it at t = 0, the cycle at T.
  const ir::Program decay = compile(simulation::test::decay_spec());
  Simulator sim(decay, sampled(0.02));
  const std::vector<double> x0{0.05};
  CHECK_THAT(sim.run(x0).t_end.value(), Catch::Matchers::WithinAbs(0.02, 1e-12));
  Simulator cont(decay, sampled(0.0));
  CHECK(cont.run(x0).t_end.value() == 0.0);

  // Two nodes whose guards always hold: one switch per cycle, A -> B -> A -> ..., never Zeno.
  const ir::Program ping = compile(std::string(simulation::test::kHeader) + R"(
INITNODE = A;
PRIMITIVE Hold
  VAR x : m;
  FLOW x' = 1;
  EVENT Go WHEN x >= -1;
END
BEGIN
  NAME = A;
  TYPE = Hold;
  TRANSITION[Go] = B;
END
BEGIN
  NAME = B;
  TYPE = Hold;
  TRANSITION[Go] = A;
END
VERIFY
  HORIZON = 1 s;
END
)");
  Simulator s2(ping, sampled(0.01));
  const Result r = s2.run(initial_state(ping));
  CHECK(r.outcome == Outcome::Horizon);
  REQUIRE(r.events.size() == 100);  // instants 0.01 ... 1.00
  for (std::size_t i = 0; i < r.events.size(); ++i) {
    CHECK_THAT(r.events[i].time_s,
               Catch::Matchers::WithinAbs(0.01 * static_cast<double>(i + 1), 1e-12));
    CHECK(r.events[i].from == static_cast<int>(i % 2));
  }
  CHECK(r.x[0] == Approx(1.0).epsilon(1e-9));  // the flow runs on across the switches
}

TEST_CASE("sampled cycle: of the guards that hold at an instant the first declared wins",
          "[sampled]") {
  const ir::Program p = compile(std::string(simulation::test::kHeader) + R"(
INITNODE = Decay;
PRIMITIVE Two
  PARAM K : 1/s = 1.5;
  VAR x : m;
  FLOW x' = -K * x;
  EVENT Low WHEN x <= 0.5;
  EVENT Mid WHEN x <= 1.0;
END
BEGIN
  NAME = Decay;
  TYPE = Two;
  TRANSITION[Low] = End;
  TRANSITION[Mid] = End;
END
VERIFY
  INIT x = 2;
  HORIZON = 10 s;
END
)");
  // T = 1 s: x(1) = 2 e^-1.5 = 0.446, both hold, Low (declared first) is taken.
  Simulator coarse(p, sampled(1.0));
  Result r = coarse.run(initial_state(p));
  REQUIRE(r.events.size() == 1);
  CHECK(r.events[0].event == 0);
  // T = 0.2 s: x(0.4) = 1.098, x(0.6) = 0.813: only Mid holds at 0.6 s.
  Simulator fine(p, sampled(0.2));
  r = fine.run(initial_state(p));
  REQUIRE(r.events.size() == 1);
  CHECK(r.events[0].event == 1);
  CHECK_THAT(r.t_end.value(), Catch::Matchers::WithinAbs(0.6, 1e-12));
}

TEST_CASE("sampled cycle: the node switches of the runtime engine on the same cycles",
          "[sampled][runtime]") {
  SECTION("thermostat") {
    const ir::Program p = compile(simulation::test::thermostat_spec());
    const auto rt = runtime_switches(p, 60.0, {});
    REQUIRE(rt.size() > 8);
    for (Method m :
         {Method::Bdf, Method::Adams, Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4}) {
      const auto sim = simulated_switches(p, 60.0, {}, m);
      INFO("runtime " << describe(rt) << "\nsimulator " << describe(sim));
      CHECK(sim == rt);
    }
  }
  SECTION("bouncing ball with its rest speed") {
    auto c = simulation::compile_with_params(
        std::string(MMCA_SOURCE_DIR) + "/examples/simulation/bouncing_ball.mmca", {}, {});
    REQUIRE(c.program);
    const ir::Program& p = *c.program;
    const auto rt = runtime_switches(p, 20.0, {});
    // Sampled at 100 Hz the ball is still below the floor one cycle after its first bounce, now
    // rising: Stop (h <= 0 AND v >= -Rest_Speed) holds and the run ends there, unlike in
    // continuous time (9 bounces). The runtime does that too.
    REQUIRE(rt.size() == 2);
    CHECK(rt.back().to == ir::kEndNode);
    const auto sim = simulated_switches(p, 20.0, {});
    INFO("runtime " << describe(rt) << "\nsimulator " << describe(sim));
    CHECK(sim == rt);
  }
  SECTION("bouncing ball without a rest speed") {
    const ir::Program p = compile(simulation::test::ball_spec(1.0, 3.0));
    const auto rt = runtime_switches(p, 3.0, {});
    REQUIRE(!rt.empty());
    const auto sim = simulated_switches(p, 3.0, {});
    INFO("runtime " << describe(rt) << "\nsimulator " << describe(sim));
    CHECK(sim == rt);
  }
  SECTION("door with a lost grip injected") {
    // Close_Rate 0.7/s: the grip closes at 1/0.7 s, between two instants (an exact tie at an
    // instant would compare rounding, not semantics).
    auto c = simulation::compile_with_params(
        std::string(MMCA_SOURCE_DIR) + "/examples/door_opening/door_verified.mmca", {},
        {{"Grasp.Close_Rate", 0.7}});
    REQUIRE(c.program);
    // The servo error starts inside Tolerance (4 mm on each axis): the library's Visual_Servo is
    // a rate interval whose inputs both runs hold at 0, so from the INIT midpoint (0.15, 0.15,
    // 0.35) m both would take Out_Of_Reach after Grace and never grasp.
    for (ir::InitRange& i : c.program->verify->init)
      if (c.program->variables[static_cast<std::size_t>(i.var)].name != "retries")
        i.range = {0.004, 0.004};
    const ir::Program& p = *c.program;
    // 1.0 s: in Grasp (End_Position at 10 ms, the grip closes at 1.44 s); 3.0 s: in Pull, which
    // does not declare Lost_Grip (logged, the guards decide).
    const std::vector<ScheduledEvent> schedule{{1.0, "Lost_Grip"}, {3.0, "Lost_Grip"}};
    const auto rt = runtime_switches(p, 30.0, schedule);
    REQUIRE(rt.size() >= 6);
    CHECK(rt.back().to == ir::kEndNode);
    const auto sim = simulated_switches(p, 30.0, schedule);
    INFO("runtime " << describe(rt) << "\nsimulator " << describe(sim));
    CHECK(sim == rt);
  }
}
