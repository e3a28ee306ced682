// Stability sweeps: many simulations of one spec over a box of initial values and parameters,
// each run classified, summarised, in parallel (threads; MPI ranks in mpi.hpp).
//
//   auto axes = spec_axes(program, 5);                // SWEEP lines and INIT ranges
//   auto points = sample(axes, Sampling::Sobol, 64);  // deterministic
//   SweepRunner runner(spec_path, compiler_options, program, axes, options);
//   nlohmann::json runs = runner.run(points, 0, 1);   // every run (this rank's share)
//   nlohmann::json doc = sweep_document(...);         // runs + summary
//
// The output depends only on the spec, the axes, the points and the options — never on the
// number of threads or ranks: runs are computed independently and kept in point order.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/compiler/compiler.hpp"
#include "mmca/simulation/simulator.hpp"

namespace mmca::simulation {

/// One axis of the sweep: a model variable's initial value or a node's numeric parameter.
struct Axis {
  std::string name;  // "x" or "Pull.Speed"
  int var = -1;      // >= 0: a variable axis
  std::string node, param;
  double lo = 0.0, hi = 0.0;
  int steps = 2;  // grid points on this axis (>= 1; 1 means lo only)
};

/// "VAR=lo:hi:n" or "Node.Param=lo:hi:n", checked against the program (a parameter's bounds
/// inside its declared range). Throws std::invalid_argument with the reason.
Axis parse_axis(const ir::Program& program, const std::string& text);

/// The spec's axes: every SWEEP line (its STEPS), then every INIT range with lo < hi
/// (`init_steps` grid points) whose variable no SWEEP line names.
std::vector<Axis> spec_axes(const ir::Program& program, int init_steps);

enum class Sampling { Grid, Lhs, Sobol };

/// Points in axis units, row per run. Grid: the product of the axes' steps, the last axis
/// fastest (`samples` ignored). Lhs: `samples` points, one per stratum of every axis, from a
/// seeded 64-bit Mersenne Twister. Sobol: the first `samples` points of the unscrambled Sobol
/// sequence (Joe–Kuo direction numbers, up to 10 axes; the first point is the low corner).
std::vector<std::vector<double>> sample(const std::vector<Axis>& axes, Sampling method, int samples,
                                        std::uint64_t seed = 1);

/// The unit-cube Sobol points (n × d), Gray-code order, as scipy.stats.qmc.Sobol(scramble=False).
std::vector<std::vector<double>> sobol_points(int n, int d);

struct SweepOptions {
  Options sim;                   // the simulator's options (horizon, tolerances, Zeno guard)
  double window_fraction = 0.1;  // the last part of the horizon the classification looks at
  double settle_tol = 1e-6;    // settled: every |x(t) − x(T)| ≤ tol (1 + |x(T)|) in the window
  double diverge_bound = 1e6;  // diverged: some |x| above it (or not finite)
  /// Extra per-run metrics: "max:VAR", "min:VAR", "final:VAR" (over the dense trace).
  std::vector<std::string> metrics;
  int jobs = 1;  // worker threads
  /// Called (from one thread at a time) after each run with (runs done, runs total).
  std::function<void(std::size_t, std::size_t)> progress;
};

/// The stability classes, in the order of the summary's counts.
inline const char* const kClasses[] = {"converged", "settled", "oscillating",         "drifting",
                                       "diverged",  "zeno",    "invariant_violation", "error"};

class SweepRunner {
 public:
  /// `program` is the spec compiled without overrides (the base for variable-only sweeps and the
  /// IR the axes were checked against). Parameter axes recompile `spec` per run.
  SweepRunner(std::string spec, compiler::Options compile_options, const ir::Program& program,
              std::vector<Axis> axes, SweepOptions options);

  /// Runs the points with index ≡ rank (mod ranks), on options.jobs threads; returns their
  /// records (objects with "index") in index order.
  nlohmann::json run(const std::vector<std::vector<double>>& points, int rank = 0,
                     int ranks = 1) const;

  /// One run's record: index, point, result, class, t_end, switches, safe margins, reach
  /// times, metrics, message.
  nlohmann::json run_one(std::size_t index, const std::vector<double>& point,
                         Simulator* cached) const;

  const std::vector<Axis>& axes() const { return axes_; }

 private:
  std::string spec_;
  compiler::Options compile_options_;
  const ir::Program& program_;
  std::vector<Axis> axes_;
  SweepOptions options_;
  std::vector<std::string> safe_labels_;
  bool has_param_axis_ = false;
};

/// The summary of the runs: counts per class, the class boundary (neighbouring points of
/// different classes: grid neighbours, else nearest neighbours), the worst case per SAFE
/// property (lowest margin, with its point), per REACH property how many runs reached it.
nlohmann::json summarize(const std::vector<Axis>& axes, Sampling method,
                         const nlohmann::json& runs);

const char* sampling_name(Sampling s);

}  // namespace mmca::simulation
