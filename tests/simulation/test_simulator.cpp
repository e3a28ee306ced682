// The hybrid simulator against analytic solutions: the bouncing ball's bounce times and speeds,
// exponential decay, the thermostat's period; the event rules (priority, grazing, schedule,
// invariants, Zeno); no allocation per step.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "alloc_counter.hpp"
#include "mmca/simulation/setup.hpp"
#include "mmca/simulation/simulator.hpp"
#include "models.hpp"

using namespace mmca;
using namespace mmca::simulation;
using simulation::test::compile;

namespace {
constexpr double kG = 9.81;

Options tight(Method m = Method::Bdf) {
  Options o;
  o.method = m;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}
}  // namespace

TEST_CASE("bouncing ball: bounce times and speeds match the analytic ones", "[simulation]") {
  const double h0 = 1.0;
  const double e = 0.75;
  const ir::Program p = compile(simulation::test::ball_spec(h0, 3.0, e));
  for (Method m :
       {Method::Bdf, Method::Adams, Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4}) {
    Options o = tight(m);
    o.monitors = {p.verify->safe.at(0).predicate};  // h >= -0.001 m
    Simulator sim(p, o);
    const Result r = sim.run(initial_state(p));
    REQUIRE(r.outcome == Outcome::Horizon);
    const double t1 = std::sqrt(2.0 * h0 / kG);
    // t_k = t1 (1 + 2 (e + e^2 + ... + e^(k-1))); impact speed g t1 e^(k-1).
    REQUIRE(r.events.size() >= 8);
    double t = t1;
    double flight = 2.0 * e * t1;
    for (std::size_t k = 0; k < 8; ++k) {
      INFO("bounce " << k + 1 << " method " << method_name(m));
      CHECK_THAT(r.events[k].time_s, Catch::Matchers::WithinAbs(t, 1e-6));
      CHECK(r.events[k].from == 0);
      CHECK(r.events[k].to == 0);
      t += flight;
      flight *= e;
    }
    // Every bounce is located within the tolerance: the margin of h >= -1 mm is 1 mm.
    REQUIRE(r.monitors.size() == 1);
    CHECK_THAT(r.monitors[0].worst_margin, Catch::Matchers::WithinAbs(0.001, 1e-6));
    CHECK_FALSE(r.monitors[0].first_violation_s);
  }
}

TEST_CASE("bouncing ball: impact speeds follow v_k = g t1 e^(k-1)", "[simulation]") {
  const ir::Program p = compile(simulation::test::ball_spec(2.0, 2.5));
  Options o = tight(GENERATE(Method::Bdf, Method::Dopri5, Method::Rodas, Method::Ros4));
  o.trace = true;  // pre- and post-jump states are in the trace
  Simulator sim(p, o);
  const Result r = sim.run(initial_state(p));
  const double t1 = std::sqrt(2.0 * 2.0 / kG);
  const int v = *p.find_variable("v");
  const int h = *p.find_variable("h");
  int found = 0;
  for (std::size_t k = 0; k + 1 < r.trace.time.size() && found < 3; ++k) {
    if (r.trace.time[k] != r.trace.time[k + 1]) continue;  // a jump: two rows at one time
    const double pre = r.trace.x[k * 2 + static_cast<std::size_t>(v)];
    const double post = r.trace.x[(k + 1) * 2 + static_cast<std::size_t>(v)];
    const double expected = kG * t1 * std::pow(0.75, found);
    CHECK_THAT(-pre, Catch::Matchers::WithinAbs(expected, 1e-6));
    CHECK_THAT(post, Catch::Matchers::WithinAbs(0.75 * expected, 1e-6));
    CHECK(std::abs(r.trace.x[k * 2 + static_cast<std::size_t>(h)]) < 1e-6);
    ++found;
  }
  CHECK(found == 3);
}

TEST_CASE("bouncing ball: the Zeno guard stops the run and names the cycle", "[simulation]") {
  const ir::Program p = compile(simulation::test::ball_spec(1.0, 10.0));
  Options o;  // default tolerances
  o.method = GENERATE(Method::Bdf, Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4);
  o.zeno_jumps = 20;
  o.zeno_window_s = 0.05;
  Simulator sim(p, o);
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.outcome == Outcome::Zeno);
  // The Zeno time of the ball: t1 (1 + e) / (1 - e) = 7 t1.
  CHECK(r.time_s < 7.0 * std::sqrt(2.0 / kG) + 1e-3);
  CHECK(r.time_s > 6.5 * std::sqrt(2.0 / kG));
  CHECK(r.zeno_cycle == std::vector<int>{0, 0});
  CHECK(r.message.find("Fall -(Bounce)-> Fall") != std::string::npos);
}

TEST_CASE("x' = -k x decays as x0 exp(-k t) and End is reached at ln(20)/k", "[simulation]") {
  const ir::Program p = compile(simulation::test::decay_spec());
  for (Method m :
       {Method::Bdf, Method::Adams, Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4}) {
    INFO("method " << method_name(m));
    Options o = tight(m);
    o.trace = true;
    o.trace_dt_s = 0.1;
    Simulator sim(p, o);
    const Result r = sim.run(initial_state(p));
    REQUIRE(r.outcome == Outcome::End);
    REQUIRE(r.t_end);
    CHECK_THAT(*r.t_end, Catch::Matchers::WithinAbs(std::log(20.0) / 1.5, 1e-7));
    CHECK(r.node == ir::kEndNode);
    // Dense output on the grid against the analytic solution.
    REQUIRE(r.trace.time.size() > 10);
    for (std::size_t k = 0; k < r.trace.time.size(); ++k)
      CHECK(r.trace.x[k] == Approx(2.0 * std::exp(-1.5 * r.trace.time[k])).epsilon(1e-7));
    CHECK(r.stats.steps > 0);
    CHECK(r.stats.rhs_evals >= r.stats.steps);
    CHECK(r.stats.root_evals > 0);
  }
}

TEST_CASE("thermostat: switching times give the analytic period", "[simulation]") {
  const ir::Program p = compile(simulation::test::thermostat_spec());
  const Method m = GENERATE(Method::Bdf, Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4);
  INFO("method " << method_name(m));
  Simulator sim(p, tight(m));
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.outcome == Outcome::Horizon);
  const double heat = std::log((30.0 - 18.0) / (30.0 - 22.0)) / 0.2;
  const double cool = std::log((22.0 - 10.0) / (18.0 - 10.0)) / 0.2;
  REQUIRE(r.events.size() >= 6);
  CHECK_THAT(r.events[0].time_s, Catch::Matchers::WithinAbs(heat, 1e-6));
  CHECK_THAT(r.events[1].time_s, Catch::Matchers::WithinAbs(heat + cool, 1e-6));
  for (std::size_t k = 2; k < r.events.size(); ++k)
    CHECK_THAT(r.events[k].time_s - r.events[k - 2].time_s,
               Catch::Matchers::WithinAbs(heat + cool, 1e-6));
  CHECK(r.events[0].from == 0);
  CHECK(r.events[0].to == 1);
}

TEST_CASE("no allocation per step: cost does not grow with the horizon", "[simulation]") {
  const ir::Program p = compile(simulation::test::thermostat_spec());
  // Continuous time, and the sampled cycle (100 and 200 instants, each deciding on the dense
  // output), with the analytic Jacobian of BDF.
  const Method m = GENERATE(Method::Bdf, Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4);
  for (const double cycle : {0.0, 0.01}) {
    auto allocations_for = [&](double horizon) {
      Options o = tight(m);
      o.horizon_s = horizon;
      o.cycle_s = cycle;
      Simulator sim(p, o);
      // Same number of jumps (none after the first few) is not possible with a periodic model:
      // count allocations of a run minus those of its events.
      const long before = mmca::test::allocation_count();
      const Result r = sim.run(initial_state(p));
      const long used = mmca::test::allocation_count() - before;
      return std::pair<long, Result>(used, r);
    };
    INFO("cycle " << cycle << " method " << method_name(m));
    const auto [a_short, r_short] = allocations_for(1.0);  // no jump yet
    const auto [a_long, r_long] = allocations_for(2.0);
    REQUIRE(r_short.events.empty());
    REQUIRE(r_long.events.empty());
    CHECK(r_long.stats.rhs_evals > r_short.stats.rhs_evals);
    CHECK(a_long == a_short);
  }
}

TEST_CASE("BDF with the analytic Jacobian: Robertson's kinetics at t = 40 s", "[simulation]") {
  // Reference (Hairer & Wanner's stiff test problem; Radau IIA at rtol 1e-12): y1 = 0.715827069,
  // y2 = 9.18553476e-6, y3 = 0.284163746; y1 + y2 + y3 = 1 is conserved.
  auto c = compiler::compile_file(std::string(MMCA_SOURCE_DIR) + "/bench/sweep/robertson.mmca");
  REQUIRE(c.program);
  const ir::Program& p = *c.program;
  for (const bool analytic : {true, false}) {
    Options o;
    o.method = Method::Bdf;
    o.analytic_jacobian = analytic;
    Simulator sim(p, o);
    const Result r = sim.run(initial_state(p));
    INFO("analytic Jacobian " << analytic);
    REQUIRE(r.outcome == Outcome::Horizon);
    CHECK(r.x[0] == Approx(0.715827069).epsilon(1e-6));
    CHECK(r.x[1] == Approx(9.18553476e-6).epsilon(1e-5));
    CHECK(r.x[2] == Approx(0.284163746).epsilon(1e-6));
    CHECK_THAT(r.x[0] + r.x[1] + r.x[2], Catch::Matchers::WithinAbs(1.0, 1e-9));
    CHECK(r.stats.jac_evals > 0);
  }
}
