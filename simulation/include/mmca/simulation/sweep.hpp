// Stability sweeps: many simulations of one spec over a box of initial values and parameters,
// each run classified, summarised, in parallel (threads; MPI ranks in mpi.hpp).
//
//   auto axes = spec_axes(program, 5);                // SWEEP lines and INIT ranges
//   auto points = sample(axes, Sampling::Sobol, 64);  // deterministic
//   SweepRunner runner(spec_path, compiler_options, program, axes, options);  // compiles once
//   nlohmann::json runs = runner.run(points, 0, 1);   // every run (this rank's share)
//   nlohmann::json doc = sweep_document(...);         // axes, options, runs + summary
//
// The output depends only on the spec, the axes, the points and the options — never on the
// number of threads or ranks: runs are computed independently and kept in point order.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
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

/// Grid point i of n on [lo, hi]: lo + (hi − lo)·i/(n − 1), multiplied before it is divided, so
/// that a whole-number step gives whole numbers exactly (0:100:101's point 7 is 7, where
/// lo + (i/(n − 1))·(hi − lo) gave 7.000000000000001); exactly lo at i = 0 and hi at i = n − 1
/// (lo + (hi − lo) may round off hi); lo when n = 1.
double grid_point(double lo, double hi, std::size_t i, std::size_t n);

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
  /// Polled on the calling thread after each of its runs (mmca sweep under MPI: another
  /// rank's failure notice, mpi::FailureNotice). Once it returns true no further run starts and
  /// run()/run_encoded() return a cut share — the runs done, the others null in run() and
  /// absent from run_encoded() — fit only for a gather that is bound to fail.
  std::function<bool()> stop;
};

/// The stability classes, in the order of the summary's counts.
inline const char* const kClasses[] = {"converged", "settled", "oscillating",         "drifting",
                                       "diverged",  "zeno",    "invariant_violation", "error",
                                       "fault"};

/// Runs task(state, k) for every k in [0, n) on `jobs` threads (the calling thread is one);
/// each thread makes its own state once with make_state() (a Simulator, a robot session) and
/// reuses it for its tasks. progress(done, n) is called from one thread at a time. After every
/// thread stopped, the exception of the lowest-numbered task that threw is rethrown, whichever
/// thread threw first: tasks are claimed in index order and a claimed task runs to its end, so
/// every lower one ran. When a task's outcome does not depend on the thread that runs it, and
/// neither make_state() nor stop() cut the run, that is the exception one thread would throw. A
/// state make_state() could not make ranks after every task. stop() is called on the calling
/// thread alone, after each of its tasks (never before the first): once it returns true no task
/// starts any more (those under way finish). Returns the number of tasks run (n unless
/// stopped).
template <typename State>
std::size_t parallel_for(std::size_t n, int jobs, const std::function<State()>& make_state,
                         const std::function<void(State&, std::size_t)>& task,
                         const std::function<void(std::size_t, std::size_t)>& progress = {},
                         const std::function<bool()>& stop = {});

class SweepRunner {
 public:
  /// `program` is the spec compiled without overrides (the IR the axes were checked against).
  /// With parameter axes the spec is compiled once more, with those parameters as slots
  /// (compiler::ParamOverride::slot); each run binds its values on a copy of that IR
  /// (compiler::rebind_param): no compile per run.
  SweepRunner(const std::string& spec, compiler::Options compile_options,
              const ir::Program& program, std::vector<Axis> axes, SweepOptions options);
  ~SweepRunner();

  /// Runs the points with index ≡ rank (mod ranks), on options.jobs threads; returns their
  /// records (objects with "index") in index order.
  nlohmann::json run(const std::vector<std::vector<double>>& points, int rank = 0,
                     int ranks = 1) const;

  /// The same runs for another rank's share under MPI, each record encoded by the worker that
  /// ran it (encode_run): what rank 0 needs of it without building JSON from text.
  std::string run_encoded(const std::vector<std::vector<double>>& points, int rank,
                          int ranks) const;

  /// The program and the initial state of one point: the parameter axes bound in the IR, the
  /// variable axes set in the initial state. Throws std::invalid_argument for a value its
  /// parameter does not take (an INT parameter at a fraction).
  void instantiate(const std::vector<double>& point, ir::Program& program,
                   std::vector<double>& x0) const;
  /// The program the runs bind their parameters in (the one given, without parameter axes).
  const ir::Program& base_program() const;
  /// The simulator options every run uses (SAFE monitors, dense trace, horizon filled in).
  const Options& sim_options() const { return options_.sim; }
  const std::vector<std::string>& safe_labels() const { return safe_labels_; }

  const std::vector<Axis>& axes() const { return axes_; }

 private:
  struct Worker;
  nlohmann::json run_one(std::size_t index, const std::vector<double>& point, Worker& w) const;
  std::size_t run_share(const std::vector<std::vector<double>>& points, int rank, int ranks,
                        const std::function<void(std::size_t)>& reserve,
                        const std::function<void(std::size_t, nlohmann::json&&)>& take) const;

  const ir::Program& program_;
  std::vector<Axis> axes_;
  SweepOptions options_;
  std::vector<std::string> safe_labels_;
  std::unique_ptr<compiler::CompileResult> slotted_;  // with parameter axes
  struct Binding {
    std::size_t axis, node, param;
  };
  std::vector<Binding> bindings_;  // parameter axes: where their slots are
};

/// The summary of the runs: counts per class, the class boundary (neighbouring points of
/// different classes: grid neighbours, else nearest neighbours), the worst case per SAFE
/// property (lowest margin, with its point), per REACH property how many runs reached it.
nlohmann::json summarize(const std::vector<Axis>& axes, Sampling method,
                         const nlohmann::json& runs);

const char* sampling_name(Sampling s);

/// doc.dump(1), byte for byte, with the elements of its top-level "runs" array serialized on
/// `jobs` threads (parallel_for): a 60000-run document is ~16 MB of text, and its serialization
/// was the largest piece of a sweep's serial tail (docs/simulation.md, "Sweeps over --jobs").
/// With `texts` (one per run), a non-empty texts[i] is run i's run_text, already made (another
/// rank's record: doc's runs[i] then holds only its summary fields, decode_runs).
std::string dump_document(const nlohmann::json& doc, int jobs,
                          const std::vector<std::string>* texts = nullptr);

/// A record as an element of the document's top-level "runs" array in dump(1): its own dump(1)
/// with every line after the first indented by 2 more (the first line's indent is the array's).
std::string run_text(const nlohmann::json& record);

/// Records of another rank, compact (mmca sweep under mpirun): per record its run_text and, in
/// binary, the fields summarize() and the stability map read (index, point, class, path, the
/// SAFE margins and their times, whether each was violated, whether each REACH was met).
/// Appends one record to `out`; decode_runs reads them back.
void encode_run(const std::vector<Axis>& axes, const nlohmann::json& record, std::string& out);

/// One decoded record: `fields` holds what summarize() and the map read ({index, point, class,
/// path, safe [{worst_margin, time, violated_at}], reach [{ok}]}, the values bit for bit),
/// `text` its run_text. Throws std::runtime_error on bytes that encode_run did not write.
struct DecodedRun {
  nlohmann::json fields;
  std::string text;
};
void decode_runs(const std::vector<Axis>& axes, const std::string& bytes,
                 std::vector<DecodedRun>& out);

/// The document of `mmca sweep --format json` (docs/simulation.md): command, file, sampling,
/// samples, seed, axes, options (integrator, tolerances, the horizon used), runs and summary.
nlohmann::json sweep_document(const ir::Program& program, const std::string& file,
                              const std::vector<Axis>& axes, Sampling sampling, std::size_t samples,
                              std::uint64_t seed, const SweepOptions& options, nlohmann::json runs);

template <typename State>
std::size_t parallel_for(std::size_t n, int jobs, const std::function<State()>& make_state,
                         const std::function<void(State&, std::size_t)>& task,
                         const std::function<void(std::size_t, std::size_t)>& progress,
                         const std::function<bool()>& stop) {
  // Each on its own cache line: every worker writes both once per task.
  alignas(64) std::atomic<std::size_t> next{0};
  alignas(64) std::atomic<std::size_t> done{0};
  std::mutex mutex;
  std::exception_ptr error;
  std::size_t error_task = n;  // the task `error` came from; n: make_state()
  auto worker = [&](bool caller) {
    std::size_t k = n;
    try {
      State state = make_state();
      for (std::size_t runs = 0;; ++runs) {
        if (caller && runs > 0 && stop && stop()) {
          next = n;  // the others stop after their current task
          break;
        }
        if ((k = next.fetch_add(1)) >= n) break;
        task(state, k);
        const std::size_t d = done.fetch_add(1) + 1;
        if (progress) {
          std::lock_guard<std::mutex> lock(mutex);
          progress(d, n);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error || k < error_task) {
        error = std::current_exception();
        error_task = k;
      }
      next = n;  // the others stop after their current task
    }
  };
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, jobs)),
                                                    std::max<std::size_t>(1, n));
  std::vector<std::thread> pool;
  for (std::size_t j = 1; j < threads; ++j) pool.emplace_back(worker, false);
  worker(true);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return done.load();
}

}  // namespace mmca::simulation
