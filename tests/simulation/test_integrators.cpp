// The explicit Dormand–Prince integrator, Rodas4 and `auto` against independent oracles: a
// harmonic oscillator's closed form and energy, CVODE (a second algorithm) on the door models in
// continuous time and in the sampled cycle, Robertson's reference values (auto must go stiff),
// and a finite-time blow-up reported as an error. The stiff cases of Rodas4: test_rodas.cpp. The
// analytic event tests (ball, decay, thermostat) and the event rules run every method in
// test_simulator.cpp / test_events.cpp.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <string>

#include "mmca/compiler/compiler.hpp"
#include "mmca/simulation/report.hpp"
#include "mmca/simulation/simulator.hpp"
#include "models.hpp"

using namespace mmca;
using namespace mmca::simulation;
using simulation::test::compile;

namespace {
// x' = v, v' = -W^2 x from (1, 0): x = cos(W t), v = -W sin(W t), E = v^2 + W^2 x^2 = W^2.
std::string oscillator_spec(double horizon) {
  return std::string(simulation::test::kHeader) + R"(
INITNODE = Swing;
PRIMITIVE Spring
  PARAM W : 1/s = 2;
  VAR x : m;
  VAR v : m/s;
  FLOW x' = v;
  FLOW v' = -W * W * x;
  EVENT Never WHEN x >= 5;
END
BEGIN
  NAME = Swing;
  TYPE = Spring;
  TRANSITION[Never] = End;
END
VERIFY
  INIT x = 1;
  INIT v = 0;
  HORIZON = )" +
         std::to_string(horizon) +
         R"( s;
END
)";
}

Options with(Method m, double rtol = 1e-10, double atol = 1e-12) {
  Options o;
  o.method = m;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

ir::Program load(const std::string& path,
                 const std::vector<std::pair<std::string, double>>& params = {}) {
  auto c = compile_with_params(std::string(MMCA_SOURCE_DIR) + path, {}, params);
  if (!c.program) throw std::runtime_error(path + " does not compile");
  return std::move(*c.program);
}
}  // namespace

TEST_CASE("dopri5 and rodas: a harmonic oscillator keeps its closed form and its energy",
          "[integrators]") {
  const double w = 2.0, horizon = 10.0 * M_PI;  // ten periods
  const ir::Program p = compile(oscillator_spec(horizon));
  for (const Method m : {Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4}) {
    INFO("method " << method_name(m));
    Options o = with(m);
    o.trace = true;
    o.trace_dt_s = 0.05;  // the dense output between the steps
    Simulator sim(p, o);
    const Result r = sim.run(initial_state(p));
    REQUIRE(r.outcome == Outcome::Horizon);
    CHECK_THAT(r.time_s,
               Catch::Matchers::WithinAbs(horizon, 1e-6));  // the spec's horizon has 6 decimals
    CHECK_THAT(r.x[0], Catch::Matchers::WithinAbs(std::cos(w * r.time_s), 1e-7));
    CHECK_THAT(r.x[1], Catch::Matchers::WithinAbs(-w * std::sin(w * r.time_s), 1e-7));
    REQUIRE(r.trace.time.size() > 600);
    double worst = 0.0;
    for (std::size_t k = 0; k < r.trace.time.size(); ++k) {
      const double t = r.trace.time[k], x = r.trace.x[2 * k], v = r.trace.x[2 * k + 1];
      CHECK_THAT(x, Catch::Matchers::WithinAbs(std::cos(w * t), 1e-7));
      worst = std::max(worst, std::abs(v * v + w * w * x * x - w * w) / (w * w));
    }
    CHECK(worst < 1e-7);
    CHECK_FALSE(r.stiff_switch_s);  // imaginary eigenvalues, accuracy-limited steps
    CHECK((r.stats.jac_evals > 0) ==
          (m == Method::Rodas || m == Method::Ros4));  // one Jacobian a step
  }
}

TEST_CASE("dopri5 and rodas agree with CVODE on the door models", "[integrators]") {
  for (const char* spec :
       {"/examples/door_opening/door_verified.mmca", "/examples/door_opening/door.mmca"}) {
    // Close_Rate 0.7/s: the grip closes between two instants of the sampled cycle (at 1/s it
    // closes exactly on one, and the last bit of either integrator decides the cycle).
    const ir::Program p = load(spec, {{"Grasp.Close_Rate", 0.7}});
    for (const bool sampled : {false, true}) {
      INFO(spec << (sampled ? " sampled" : " continuous"));
      Options ref = with(Method::Bdf);
      ref.cycle_s = sampled ? runtime_period_s(p) : 0.0;
      ref.schedule = {{3.0, "Lost_Grip"}};  // exercised where the model declares it
      Simulator cvode(p, ref);
      const Result a = cvode.run(initial_state(p));
      for (const Method m : {Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4}) {
        Options o = ref;
        o.method = m;
        Simulator rk(p, o);
        const Result b = rk.run(initial_state(p));
        INFO("method " << method_name(m));
        CHECK(b.outcome == a.outcome);
        CHECK(b.node == a.node);
        REQUIRE(b.events.size() == a.events.size());
        for (std::size_t k = 0; k < a.events.size(); ++k) {
          CHECK(b.events[k].from == a.events[k].from);
          CHECK(b.events[k].to == a.events[k].to);
          CHECK(b.events[k].event == a.events[k].event);
          CHECK_THAT(b.events[k].time_s, Catch::Matchers::WithinAbs(a.events[k].time_s, 1e-6));
        }
        CHECK_THAT(b.time_s, Catch::Matchers::WithinAbs(a.time_s, 1e-6));
        for (std::size_t v = 0; v < a.x.size(); ++v)
          CHECK_THAT(b.x[v], Catch::Matchers::WithinAbs(a.x[v], 1e-6));
        CHECK_FALSE(b.stiff_switch_s);
      }
    }
  }
}

TEST_CASE("auto: Robertson's kinetics are detected stiff and finished implicitly",
          "[integrators]") {
  // Reference (Hairer & Wanner's stiff test problem; Radau IIA at rtol 1e-12): y1 = 0.715827069,
  // y2 = 9.18553476e-6, y3 = 0.284163746 at t = 40 s.
  const ir::Program p = load("/bench/sweep/robertson.mmca");
  Simulator sim(p, with(Method::Auto, 1e-8, 1e-10));
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.outcome == Outcome::Horizon);
  REQUIRE(r.stiff_switch_s);
  CHECK(*r.stiff_switch_s < 1.0);  // within the initial transient's end
  CHECK(r.x[0] == Approx(0.715827069).epsilon(1e-6));
  CHECK(r.x[1] == Approx(9.18553476e-6).epsilon(1e-5));
  CHECK(r.x[2] == Approx(0.284163746).epsilon(1e-6));
  CHECK_THAT(r.x[0] + r.x[1] + r.x[2], Catch::Matchers::WithinAbs(1.0, 1e-9));
  CHECK(r.stats.jac_evals > 0);  // the implicit method (Rodas4 for 3 variables) ran
  // The same run without the switch needs the explicit method's stability-limited steps.
  Simulator explicit_only(p, with(Method::Dopri5, 1e-8, 1e-10));
  const Result e = explicit_only.run(initial_state(p));
  CHECK(e.x[0] == Approx(0.715827069).epsilon(1e-6));
  CHECK(e.stats.steps > 10 * r.stats.steps);
}

TEST_CASE("dopri5 and rodas: a finite-time blow-up ends the run with an error", "[integrators]") {
  const ir::Program p = compile(std::string(simulation::test::kHeader) + R"(
INITNODE = Grow;
PRIMITIVE Blow
  PARAM A : 1/s = 1;
  VAR x : 1;
  FLOW x' = A * x * x;
  EVENT Never WHEN x <= -1;
END
BEGIN
  NAME = Grow;
  TYPE = Blow;
  TRANSITION[Never] = End;
END
VERIFY
  INIT x = 1;
  HORIZON = 2 s;
END
)");
  for (const Method m : {Method::Dopri5, Method::Rodas, Method::Ros4}) {
    INFO("method " << method_name(m));
    Simulator sim(p, with(m, 1e-8, 1e-10));
    const Result r = sim.run(initial_state(p));
    REQUIRE(r.outcome == Outcome::Error);
    CHECK_THAT(r.time_s,
               Catch::Matchers::WithinAbs(1.0, 1e-6));  // x = 1 / (1 - t): the step size collapses
    CHECK(r.x[0] > 1e6);
    CHECK(r.message.find(method_name(m)) != std::string::npos);
  }
}
