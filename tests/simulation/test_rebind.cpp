// Parameter axes compile once: a parameter kept as a slot (compiler::ParamOverride::slot) and
// rebound on the IR (compiler::rebind_param) must give the model a fresh compile with that value
// folded in gives. The oracle is the compiler's own folding path (a second lowering), compared
// expression by expression at sampled states and by whole simulations.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "mmca/compiler/compiler.hpp"
#include "mmca/ir/expr.hpp"
#include "mmca/simulation/report.hpp"
#include "mmca/simulation/sweep.hpp"

using namespace mmca;

namespace {
const std::string kOscillator =
    std::string(MMCA_SOURCE_DIR) + "/examples/simulation/oscillator.mmca";

// Every model expression of node `n` of both programs at `x`: equal to a few ulps.
void same_model(const ir::Program& a, const ir::Program& b, std::size_t n,
                const std::vector<double>& x) {
  const ir::Node& na = a.nodes[n];
  const ir::Node& nb = b.nodes[n];
  const std::vector<double> u(na.inputs.size(), 0.0);
  const ir::EvalPoint p{x, u, static_cast<int>(n)};
  auto same = [&](const ir::Expr& ea, const ir::Expr& eb) {
    const double va = ir::CompiledExpr(ea).eval(p), vb = ir::CompiledExpr(eb).eval(p);
    CHECK(va == Approx(vb).epsilon(1e-14).margin(1e-300));
  };
  REQUIRE(na.flows.size() == nb.flows.size());
  for (std::size_t i = 0; i < na.flows.size(); ++i) same(na.flows[i].rhs, nb.flows[i].rhs);
  for (std::size_t i = 0; i < na.events.size(); ++i)
    if (na.events[i].guard) same(*na.events[i].guard, *nb.events[i].guard);
  if (na.invariant) same(*na.invariant, *nb.invariant);
}
}  // namespace

TEST_CASE("a rebound parameter slot gives the model of a fresh compile", "[simulation][sweep]") {
  compiler::Options o;
  o.param_overrides = {{"Swing", "C", 0.2, true}, {"Swing", "K", 1.0, true}};
  const auto slotted = compiler::compile_file(kOscillator, o);
  REQUIRE(slotted.program);
  ir::Program p = *slotted.program;
  const std::size_t n = static_cast<std::size_t>(*p.find_node("Swing"));
  std::size_t ci = 0, ki = 0;
  for (std::size_t i = 0; i < p.nodes[n].params.size(); ++i) {
    if (p.nodes[n].params[i].name == "C") ci = i;
    if (p.nodes[n].params[i].name == "K") ki = i;
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> state(-3.0, 3.0);
  for (const auto& [c, k] : {std::pair{-0.3, 0.5}, std::pair{0.7, 3.25}, std::pair{1.0, 4.0}}) {
    CHECK(compiler::rebind_param(p.nodes[n], ci, c) == 1);  // v' = -K x - C v
    CHECK(compiler::rebind_param(p.nodes[n], ki, k) == 1);
    CHECK(p.nodes[n].params[ci].number == c);
    const auto fresh =
        simulation::compile_with_params(kOscillator, {}, {{"Swing.C", c}, {"Swing.K", k}});
    REQUIRE(fresh.program);
    for (int s = 0; s < 20; ++s) same_model(p, *fresh.program, n, {state(rng), state(rng)});
    // Whole runs: the same events and final state.
    simulation::Options so;
    so.horizon_s = 30.0;
    simulation::Simulator a(p, so), b(*fresh.program, so);
    const auto x0 = simulation::initial_state(p);
    const auto ra = a.run(x0), rb = b.run(x0);
    CHECK(ra.outcome == rb.outcome);
    CHECK(ra.events.size() == rb.events.size());
    CHECK(ra.time_s == Approx(rb.time_s).epsilon(1e-9));
    for (std::size_t v = 0; v < ra.x.size(); ++v)
      CHECK_THAT(ra.x[v], Catch::Matchers::WithinAbs(rb.x[v], 1e-9));
  }
  // A parameter not compiled as a slot has none to set; the model keeps its folded value.
  const auto plain = compiler::compile_file(kOscillator);
  REQUIRE(plain.program);
  ir::Program q = *plain.program;
  CHECK(compiler::rebind_param(q.nodes[n], ci, 0.9) == 0);
}

TEST_CASE("a sweep over parameters reuses one simulator per thread: reload after a rebind",
          "[simulation][sweep]") {
  // One Simulator, its program rebound between runs, against a new Simulator per value.
  compiler::Options o;
  o.param_overrides = {{"Swing", "C", 0.2, true}};
  const auto slotted = compiler::compile_file(kOscillator, o);
  REQUIRE(slotted.program);
  ir::Program p = *slotted.program;
  const std::size_t n = static_cast<std::size_t>(*p.find_node("Swing"));
  std::size_t ci = 0;
  for (std::size_t i = 0; i < p.nodes[n].params.size(); ++i)
    if (p.nodes[n].params[i].name == "C") ci = i;
  simulation::Options so;
  so.horizon_s = 30.0;
  simulation::Simulator reused(p, so);
  const auto x0 = simulation::initial_state(p);
  for (double c : {1.0, -0.3, 0.0, 0.5}) {
    compiler::rebind_param(p.nodes[n], ci, c);
    reused.reload();
    const auto r = reused.run(x0);
    simulation::Simulator fresh(p, so);
    const auto f = fresh.run(x0);
    CHECK(r.outcome == f.outcome);
    CHECK(r.time_s == f.time_s);  // same program, same solver settings: the same arithmetic
    CHECK(r.x == f.x);
    CHECK(r.stats.steps == f.stats.steps);
  }
}
