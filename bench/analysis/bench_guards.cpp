// bench_guards: guard checks on a generated automaton — N nodes (1,000 for the goal), each with
// 4 guarded events over 5 variables, an invariant, affine flows, an entry reset and transitions
// to other nodes. Measures build_model (entry sets and domains) plus the guard pass (dead
// guards, pairwise overlaps, blocking, entry states, sample skips), all decided exactly.
//
//   build/bin/bench_guards                      # table for 100, 300 and 1000 nodes
//   build/bin/bench_guards --benchmark_filter=/1000
//   build/bin/bench_guards --write-ir=1000:/tmp/g1000.ir.json   # the automaton, for mmca guards
//
// Counters: lp = linear systems decided, fast = those the double-precision mirror of the exact
// path decided (analysis/src/fast_lp.cpp; MMCA_LP_MODE=exact turns it off), cgal = those that
// reached CGAL's exact solver, findings = findings reported, pool_kb = the free blocks the
// allocation pools keep afterwards (at most 8 MiB each: analysis/src/block_pool.hpp).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <exception>
#include <string>

#include "guard_automaton.hpp"
#include "mmca/analysis/guards.hpp"
#include "mmca/analysis/model.hpp"
#include "mmca/ir/ir_json.hpp"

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
  const analysis::PoolBytes pools = analysis::pool_free_bytes();
  state.counters["pool_kb"] = static_cast<double>(pools.gmp + pools.terms) / 1024;
}

BENCHMARK(BM_guards)->Arg(100)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

// --write-ir=N:PATH writes the benchmark's N-node automaton (seed 42) as an .ir.json and exits:
// `mmca guards` on it compares two builds' findings on exactly the benchmark's system.
int main(int argc, char** argv) {
  const std::string flag = "--write-ir=";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind(flag, 0) != 0) continue;
    const std::size_t colon = a.find(':', flag.size());
    try {
      if (colon == std::string::npos) throw std::invalid_argument("expected N:PATH");
      const int nodes = std::stoi(a.substr(flag.size(), colon - flag.size()));
      if (nodes < 1) throw std::invalid_argument("N must be positive");
      mmca::ir::write_ir_file(guard_automaton(nodes, 42), a.substr(colon + 1));
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_guards: %s: %s\n", a.c_str(), e.what());
      return 2;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
