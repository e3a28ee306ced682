// Front-end throughput on generated door-opening chains of 100 ... 100,000 nodes:
//   BM_check    compile_file with check_only, what `mmca check` runs (read, lex, parse, load the
//               robot library, every check of the language reference);
//   BM_compile  the same plus lowering every node's model to the IR (what `mmca compile` runs
//               before writing the JSON).
//   BM_setup    on the compiled IR, the per-node setup of a run: a simulation::Simulator
//               (every node's flows, guards and invariant texts) and a runtime::Monitor (every
//               invariant's atoms and texts). Both printed per-node texts through
//               Program::names(node), which re-reads every name: O(nodes^2) until the loops
//               took an ir::ProgramNames (10,000 nodes: 881 ms, now 117 ms; mmca simulate on
//               100,000 nodes: 221 s, now 3.9 s).
// After the Google Benchmark output, a table of nodes, bytes, ms and ns/node per benchmark;
// linear cost shows as a flat ns/node column. Goal: 100,000 nodes checked in under 1 s.
//
//   build/bin/bench_check                       # all sizes
//   build/bin/bench_check --benchmark_filter=/100000
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "mmca/compiler/compiler.hpp"
#include "mmca/runtime/monitor.hpp"
#include "mmca/simulation/simulator.hpp"

namespace {

// A chain of door openings: Approach_i -> Grasp_i -> Pull_i -> Approach_{i+1} ... -> End, with
// Lost_Grip back to Approach_i; every node reachable, every node with a path to End, no warnings.
std::string generate(int nodes) {
  std::string s = "INTERFACE = Puma560_XR4000;\nINITNODE = Approach_0;\n";
  s.reserve(static_cast<std::size_t>(nodes) * 150);
  auto name = [](int k) {
    const char* kind[] = {"Approach_", "Grasp_", "Pull_"};
    return kind[k % 3] + std::to_string(k / 3);
  };
  for (int k = 0; k < nodes; ++k) {
    const std::string next = k + 1 < nodes ? name(k + 1) : "End";
    s += "BEGIN\n  NAME = " + name(k) + ";\n";
    switch (k % 3) {
      case 0:
        s += "  TYPE = Visual_Servo;\n  Object = Door_Handle;  % servo\n  Gain = 2.5;\n"
             "  TRANSITION[End_Position] = " +
             next + ";\n";
        break;
      case 1:
        s += "  TYPE = Grasp_Object;\n  Object = Door_Handle;\n  TRANSITION[Got_Grip] = " + next +
             ";\n  TRANSITION[Lost_Grip] = " + name(k - 1) + ";\n";
        break;
      default:
        s += "  TYPE = Follow_Arc;\n  Radius = 0.8;\n  Angle = 90;\n  TRANSITION[Ready] = " + next +
             ";\n";
        break;
    }
    s += "END\n";
  }
  return s;
}

struct Spec {
  std::string path;
  std::size_t bytes = 0;
};

const Spec& spec_file(int nodes) {
  static std::map<int, Spec> cache;
  auto it = cache.find(nodes);
  if (it != cache.end()) return it->second;
  const auto dir = std::filesystem::path(MMCA_BINARY_DIR) / "bench_frontend";
  std::filesystem::create_directories(dir);
  Spec s;
  s.path = (dir / ("chain_" + std::to_string(nodes) + ".mmca")).string();
  const std::string text = generate(nodes);
  std::ofstream(s.path, std::ios::binary) << text;
  s.bytes = text.size();
  return cache.emplace(nodes, s).first->second;
}

void run(benchmark::State& state, bool check_only) {
  const int nodes = static_cast<int>(state.range(0));
  const Spec& spec = spec_file(nodes);
  mmca::compiler::Options options;
  options.use_mmca_path = false;
  options.check_only = check_only;
  for (auto _ : state) {
    auto result = mmca::compiler::compile_file(spec.path, options);
    if (!result.diagnostics.empty() || result.node_count != static_cast<std::size_t>(nodes) ||
        result.program.has_value() == check_only) {
      state.SkipWithError("the generated spec did not compile clean");
      break;
    }
    benchmark::DoNotOptimize(result.node_count);
  }
  state.counters["nodes"] = nodes;
  state.counters["bytes"] = static_cast<double>(spec.bytes);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * spec.bytes));
}
void BM_check(benchmark::State& state) {
  run(state, true);
}
void BM_compile(benchmark::State& state) {
  run(state, false);
}
void BM_setup(benchmark::State& state) {
  const int nodes = static_cast<int>(state.range(0));
  const Spec& spec = spec_file(nodes);
  mmca::compiler::Options options;
  options.use_mmca_path = false;
  auto result = mmca::compiler::compile_file(spec.path, options);
  if (!result.program) {
    state.SkipWithError("the generated spec did not compile");
    return;
  }
  const mmca::ir::Program& program = *result.program;
  for (auto _ : state) {
    mmca::simulation::Simulator sim(program, mmca::simulation::Options{});
    mmca::runtime::Monitor monitor(program, {});
    benchmark::DoNotOptimize(monitor.monitored_atoms());
    benchmark::DoNotOptimize(&sim);
  }
  state.counters["nodes"] = nodes;
  state.counters["bytes"] = static_cast<double>(spec.bytes);
}
// Every benchmark over the same chains, at least 1 s each.
void chain_sizes(benchmark::internal::Benchmark* b) {
  b->Arg(100)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->MinTime(1.0);
}
BENCHMARK(BM_check)->Apply(chain_sizes);
BENCHMARK(BM_compile)->Apply(chain_sizes);
BENCHMARK(BM_setup)->Apply(chain_sizes);

// Collects the runs to print the summary table.
class TableReporter : public benchmark::ConsoleReporter {
 public:
  struct Row {
    std::string name;
    int nodes;
    double bytes, ms, cpu_ms;
  };
  std::vector<Row> rows;
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs) {
      if (r.error_occurred || r.run_type != Run::RT_Iteration) continue;
      // Adjusted times are in the run's unit; the multiplier is units per second.
      const double to_ms = 1e3 / benchmark::GetTimeUnitMultiplier(r.time_unit);
      const std::string name = r.benchmark_name();
      rows.push_back({name.substr(0, name.find('/')),
                      static_cast<int>(r.counters.at("nodes").value), r.counters.at("bytes").value,
                      r.GetAdjustedRealTime() * to_ms, r.GetAdjustedCPUTime() * to_ms});
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  TableReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  // Real (wall) time is what a user waits for; CPU time is shown beside it because on a loaded
  // machine the two differ.
  std::printf("\n%-12s %10s %12s %10s %10s %10s\n", "benchmark", "nodes", "bytes", "ms", "ns/node",
              "cpu ms");
  for (const auto& r : reporter.rows)
    std::printf("%-12s %10d %12.0f %10.2f %10.0f %10.2f\n", r.name.c_str(), r.nodes, r.bytes, r.ms,
                r.ms * 1e6 / r.nodes, r.cpu_ms);
  benchmark::Shutdown();
  return 0;
}
