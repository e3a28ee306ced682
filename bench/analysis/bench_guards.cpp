// bench_guards: guard checks on a generated automaton — N nodes (1,000 for the goal), each with
// 4 guarded events over 5 variables, an invariant, affine flows, an entry reset and transitions
// to other nodes. Measures build_model (entry sets and domains) plus the guard pass (dead
// guards, pairwise overlaps, blocking, entry states, sample skips), all decided exactly.
//
//   build/bin/bench_guards                      # table for 100, 300 and 1000 nodes
//   build/bin/bench_guards --benchmark_filter=/1000
//
// Counters: lp = linear systems decided, fast = those the double-precision mirror of the exact
// path decided (analysis/src/fast_lp.cpp; MMCA_LP_MODE=exact turns it off), cgal = those that
// reached CGAL's exact solver, findings = findings reported.
#include <benchmark/benchmark.h>

#include "guard_automaton.hpp"
#include "mmca/analysis/guards.hpp"
#include "mmca/analysis/model.hpp"

namespace {

using namespace mmca;
using bench::guard_automaton;
using bench::kGuards;

void BM_guards(benchmark::State& state) {
  const ir::Program program = guard_automaton(static_cast<int>(state.range(0)), 42);
  analysis::AnalysisOptions options;
  std::size_t findings = 0;
  long long lp = 0, cgal = 0, fast = 0;
  for (auto _ : state) {
    const analysis::LpStats before = analysis::lp_stats();
    const analysis::ProgramModel model = analysis::build_model(program, options.model);
    const analysis::AnalysisContext ctx{program, model, options};
    const analysis::PassResult r = analysis::GuardPass().run(ctx);
    benchmark::DoNotOptimize(r.findings.data());
    findings = r.findings.size();
    lp = analysis::lp_stats().systems - before.systems;
    cgal = analysis::lp_stats().cgal_calls - before.cgal_calls;
    fast = analysis::lp_stats().fast - before.fast;
  }
  state.counters["nodes"] = static_cast<double>(state.range(0));
  state.counters["guards"] = static_cast<double>(state.range(0) * kGuards);
  state.counters["findings"] = static_cast<double>(findings);
  state.counters["lp"] = static_cast<double>(lp);
  state.counters["cgal"] = static_cast<double>(cgal);
  state.counters["fast"] = static_cast<double>(fast);
}

BENCHMARK(BM_guards)->Arg(100)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
