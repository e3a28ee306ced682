// bench_guards: guard checks on a generated automaton — N nodes (1,000 for the goal), each with
// 4 guarded events over 5 variables, an invariant, affine flows, an entry reset and transitions
// to other nodes. Measures build_model (entry sets and domains) plus the guard pass (dead
// guards, pairwise overlaps, blocking, entry states, sample skips), all decided exactly.
//
//   build/bin/bench_guards                      # table for 100, 300 and 1000 nodes
//   build/bin/bench_guards --benchmark_filter=/1000
//
// Counters: lp = linear systems decided, cgal = those that reached CGAL's exact solver (the rest
// the rational presolve settled), findings = findings reported.
#include <benchmark/benchmark.h>

#include <random>

#include "mmca/analysis/guards.hpp"
#include "mmca/analysis/model.hpp"

namespace {

using namespace mmca;
using ir::Op;

constexpr int kVars = 5;
constexpr int kGuards = 4;

ir::Expr var(int i) {
  return ir::make_var(i, ir::Dim::length());
}
ir::Expr num(double v) {
  return ir::make_const(v, ir::Dim::length());
}
ir::Expr op(Op o, std::vector<ir::Expr> a) {
  return ir::make_op(o, std::move(a));
}

// A random linear form sum a_i x_i over 1..3 of the variables, small integer coefficients.
ir::Expr linear(std::mt19937& rng, int terms) {
  std::uniform_int_distribution<int> pick(0, kVars - 1), coef(-3, 3);
  ir::Expr e = num(0);
  for (int t = 0; t < terms; ++t) {
    int a = coef(rng);
    if (a == 0) a = 1;
    e = op(Op::Add, {e, op(Op::Mul, {ir::make_const(a), var(pick(rng))})});
  }
  return e;
}

ir::Program generate(int nodes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> level(1, 9), width(0.05, 2);
  std::uniform_int_distribution<int> pick(0, kVars - 1), kind(0, 3), terms(1, 3),
      target(0, nodes - 1);
  ir::Program p;
  p.interface.name = "Bench";
  p.interface.channels.push_back({"s", 1, {ir::Dim::length()}, 100.0, {}});
  for (int i = 0; i < kVars; ++i)
    p.variables.push_back({"x" + std::to_string(i), ir::Dim::length(), ir::Range{0, 10}, {}});
  for (int k = 0; k < nodes; ++k) {
    ir::Node n;
    n.name = "N" + std::to_string(k);
    n.type = "T" + std::to_string(k);
    // flows: two variables move, x_a' = 1 m/s and x_b' = -0.5*x_b + 2
    const int a = pick(rng), b = (a + 1 + pick(rng) % (kVars - 1)) % kVars;
    n.flows.push_back({a, ir::make_const(1.0, ir::Dim::length() / ir::Dim::time()), {}});
    n.flows.push_back({b, op(Op::Add, {op(Op::Mul, {ir::make_const(-0.5), var(b)}), num(2)}), {}});
    // entry: the first moving variable starts at 0
    n.entry.push_back({a, num(0), {}});
    // invariant: the moving variable stays below a level, and a general half-space
    n.invariant = op(Op::And, {op(Op::Le, {var(a), num(level(rng))}),
                               op(Op::Le, {linear(rng, 2), num(10 + level(rng))})});
    for (int g = 0; g < kGuards; ++g) {
      ir::Expr guard;
      switch (kind(rng)) {
        case 0:  // threshold on one variable
          guard = op(Op::Ge, {var(pick(rng)), num(level(rng))});
          break;
        case 1:  // a half-space over several variables
          guard = op(Op::Le, {linear(rng, terms(rng)), num(level(rng))});
          break;
        case 2:  // a band: abs(form - c) <= w
          guard =
              op(Op::Le, {op(Op::Abs, {op(Op::Sub, {linear(rng, terms(rng)), num(level(rng))})}),
                          num(width(rng))});
          break;
        default:  // two thresholds
          guard = op(Op::And, {op(Op::Ge, {var(pick(rng)), num(level(rng))}),
                               op(Op::Le, {var(pick(rng)), num(level(rng))})});
      }
      n.events.push_back({"E" + std::to_string(g), guard, {}});
      const int t = g == 0 ? (k + 1) % nodes : (g == kGuards - 1 ? ir::kEndNode : target(rng));
      n.transitions.push_back({g, t, {}});
    }
    p.nodes.push_back(std::move(n));
  }
  p.initial_node = 0;
  return p;
}

void BM_guards(benchmark::State& state) {
  const ir::Program program = generate(static_cast<int>(state.range(0)), 42);
  analysis::AnalysisOptions options;
  std::size_t findings = 0;
  long long lp = 0, cgal = 0;
  for (auto _ : state) {
    const analysis::LpStats before = analysis::lp_stats();
    const analysis::ProgramModel model = analysis::build_model(program, options.model);
    const analysis::AnalysisContext ctx{program, model, options};
    const analysis::PassResult r = analysis::GuardPass().run(ctx);
    benchmark::DoNotOptimize(r.findings.data());
    findings = r.findings.size();
    lp = analysis::lp_stats().systems - before.systems;
    cgal = analysis::lp_stats().cgal_calls - before.cgal_calls;
  }
  state.counters["nodes"] = static_cast<double>(state.range(0));
  state.counters["guards"] = static_cast<double>(state.range(0) * kGuards);
  state.counters["findings"] = static_cast<double>(findings);
  state.counters["lp"] = static_cast<double>(lp);
  state.counters["cgal"] = static_cast<double>(cgal);
}

BENCHMARK(BM_guards)->Arg(100)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
