// The hybrid simulator: runs one compiled IR program (a hybrid automaton) from an initial state
// with SUNDIALS CVODE, either in the runtime's sampled cycle (Options::cycle_s > 0) or in the
// continuous-time idealization (cycle_s = 0).
//
//   auto compiled = mmca::compiler::compile_file("ball.mmca");
//   mmca::simulation::Simulator sim(*compiled.program, {.horizon_s = 5.0});
//   mmca::simulation::Result r = sim.run(mmca::simulation::initial_state(*compiled.program));
//   for (const auto& e : r.events) ...;  // located jumps: time, from, event, to
//
// Sampled cycle (cycle_s = T > 0; docs/language.md 5.6, the runtime's semantics): events are
// looked for only at the cycle instants k·T, never on the cycle a node is entered; at an instant
// an injected event (Options::schedule, consumed one per cycle by the first instant after its
// time, as mmca run's) comes first, else the first guarded event in declaration order whose
// guard holds; at most one transition per instant. Between instants CVODE integrates freely
// (the instant's state is its dense output); a jump re-initialises it at the instant. At an
// instant where the node stays, a state outside its invariant stops the run
// (InvariantViolation): the runtime does not enforce invariants, but the model is then used
// outside its declared domain. Monitors are watched in continuous time.
//
// Continuous time (cycle_s = 0; docs/simulation.md):
//  - In a node the flows x' = f(x, u) are integrated (BDF with Newton and a dense linear solver
//    for stiff models, or Adams with fixed-point iteration); a variable without a flow keeps its
//    value; a node's inputs are held at 0 (at the midpoint of their range when 0 is outside it),
//    as in the runtime.
//  - Every guard becomes a witness function w(x), positive where the guard holds (a < b: b − a,
//    AND: min, OR: max, NOT: −w), given to CVodeRootInit with the rising direction, so an event is
//    located to the solver's tolerance when its guard becomes true.
//  - On entry to a node (at the start and after each jump) a guard that holds already is taken at
//    once, unless it only grazes: |w| ≤ event_tol and the flow leaves it (dw/dt < 0) — the
//    bouncing ball's floor guard right after the bounce.
//  - Several events enabled at one instant: the first in the type's declaration order is taken.
//    Sensor-driven events (no WHEN) come from Options::schedule at their times.
//  - A jump applies the target node's ENTRY resets, all evaluated in the pre-state; End stops.
//  - Each invariant conjunct is a witness too (falling direction): leaving it without an enabled
//    event stops the run with InvariantViolation, naming the conjunct and its variables.
//  - More than zeno_jumps jumps within zeno_window_s stops the run with Zeno, naming the cycle.
// The right-hand side and the root functions evaluate ir::CompiledExpr and do not allocate.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mmca/ir/ir.hpp"

namespace mmca::simulation {

/// The integrator (docs/simulation.md, "Integrators"): CVODE's BDF (stiff) or Adams, the
/// explicit Dormand–Prince 5(4) pair with its dense output and event location, the Rosenbrock
/// method Rodas4 (stiff, small systems), or Auto: the explicit pair until Hairer's stiffness
/// test fires, then an implicit method for the rest of the run (auto_stiff_method).
enum class Method { Bdf, Adams, Dopri5, Auto, Rodas, Ros4 };
/// "bdf", "adams", "dopri5", "auto", "rodas", "ros4".
const char* method_name(Method m);
/// The Method of a name (method_name's), or nullopt.
std::optional<Method> parse_method(std::string_view name);
struct Options;
/// The implicit method Method::Auto switches to once stiff, for a program of nvars variables.
Method auto_stiff_method(const Options& o, int nvars);

/// A sensor-driven event injected at a time (`mmca simulate --event Lost_Grip@0.5`). Taken if the
/// node active at that time declares the event; otherwise recorded as ignored.
struct ScheduledEvent {
  double time_s = 0.0;
  std::string event;
};

struct Options {
  Method method = Method::Auto;  // measured: docs/simulation.md, "Integrators"
  /// The control period T in s: > 0 the runtime's sampled cycle, 0 continuous time (see above).
  /// runtime_period_s(program) is the runtime's period.
  double cycle_s = 0.0;
  double rtol = 1e-8;
  double atol = 1e-10;
  /// BDF: the Newton iteration's Jacobian from the flows' symbolic derivatives (compiled like
  /// the flows); false, or a flow without a derivative: CVODE's difference quotients.
  bool analytic_jacobian = true;
  /// Method::Auto, once stiff: Rodas4 for programs of at most this many variables, CVODE's BDF
  /// above (measured: docs/simulation.md, "Integrators"; 0: always BDF).
  int auto_rodas_max_vars = 16;
  /// End of the simulated time; unset: the spec's VERIFY HORIZON, else 10 s.
  std::optional<double> horizon_s;
  int zeno_jumps = 100;         // more than this many jumps ...
  double zeno_window_s = 1e-3;  // ... within this much time: a Zeno result
  double event_tol = 1e-9;      // grazing band of a witness at entry (see above)
  long max_steps = 1000000;     // solver steps over the whole run
  std::vector<ScheduledEvent> schedule;
  /// Predicates watched over the run (SAFE properties): worst margin and first violation.
  std::vector<ir::Expr> monitors;
  /// Dense output: record the state every trace_dt_s seconds (interpolated by CVODE), plus
  /// every event; 0 with `trace` set: every solver step; `trace` unset: no trace.
  bool trace = false;
  double trace_dt_s = 0.0;
};

/// Fault: an unmapped fault event was taken (language.md 5.6): the runtime's safe stop; the
/// message names the node and the event, Result::node is the node it stopped in.
enum class Outcome { End, Horizon, Zeno, InvariantViolation, Fault, Error };
/// "end", "horizon", "zeno", "invariant_violation", "fault", "error".
const char* outcome_name(Outcome o);

struct EventRecord {
  double time_s = 0.0;
  int from = -1;           // node index
  int to = -1;             // node index or ir::kEndNode; -1 with `ignored`
  int event = -1;          // index into the from-node's events
  bool scheduled = false;  // from Options::schedule (sensor-driven)
  bool ignored = false;    // no TRANSITION for it in the node (or not an event of the node)
  bool fault = false;      // an unmapped fault event: the run stopped (Outcome::Fault)
};

/// Dense trace: row k is (time[k], node[k], x[k*nvars ... (k+1)*nvars)).
struct Trace {
  int nvars = 0;
  std::vector<double> time;
  std::vector<int> node;
  std::vector<double> x;
};

struct Stats {
  long steps = 0;
  long rhs_evals = 0;  // including those of the difference-quotient Jacobian
  long root_evals = 0;
  long jac_evals = 0;
  long jumps = 0;
};

/// What the run of one monitor (SAFE predicate) saw. Margin = the witness value: ≥ 0 holds.
struct MonitorResult {
  double worst_margin = 0.0;
  double worst_time_s = 0.0;
  std::optional<double> first_violation_s;  // located by root finding
};

struct Result {
  Outcome outcome = Outcome::Horizon;
  std::string message;  // for zeno, invariant_violation, fault, error
  double time_s = 0.0;  // final time
  int node = -1;        // final node (ir::kEndNode after End)
  std::vector<double> x;
  std::optional<double> t_end;  // when End was reached
  std::vector<EventRecord> events;
  std::vector<int> zeno_cycle;          // Zeno: the nodes of the cycle, first = last
  std::vector<int> violated_vars;       // InvariantViolation: variables of the conjunct
  std::string violated;                 // InvariantViolation: the conjunct as text
  std::vector<MonitorResult> monitors;  // one per Options::monitors
  std::vector<double> first_entry_s;    // per node: first time entered (NaN: never)
  Trace trace;
  Stats stats;
  /// Method::Auto: when stiffness was detected and the implicit method (auto_stiff_method) took
  /// over (unset: explicit throughout).
  std::optional<double> stiff_switch_s;
};

/// The runtime's control period for the program, s: ir::cycle_period_s(ir::cycle_rate_hz) — the
/// fastest channel rate, or ir::kDefaultCycleRateHz without one — in whole nanoseconds.
double runtime_period_s(const ir::Program& program);

/// The initial state of the runtime: each variable 0 clamped into its declared range, then the
/// VERIFY INIT value (the midpoint of an INIT range).
std::vector<double> initial_state(const ir::Program& program);

class Simulator {
 public:
  /// Compiles the program's expressions and sets up CVODE. Throws std::invalid_argument for a
  /// program it cannot run (no initial node, bad options).
  Simulator(const ir::Program& program, Options options);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Simulates from x0 (one value per program variable) in the initial node at t = 0.
  Result run(std::span<const double> x0);

  /// Reads the program's expressions again after the caller changed values in it (a sweep
  /// gives a parameter a new value with compiler::rebind_param), keeping the CVODE objects: no
  /// new solver memory, linear solver or context per run. The variables must stay the same.
  void reload();

  const ir::Program& program() const { return program_; }
  const Options& options() const { return options_; }

 private:
  struct Impl;
  const ir::Program& program_;
  Options options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mmca::simulation
