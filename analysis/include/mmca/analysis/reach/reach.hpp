// Hybrid reachability over the IR: zonotope flowpipes per node, jumps through guards, entry
// resets, and the verdicts on the VERIFY properties.
//
// Semantics (docs/language.md §5.6, over-approximated, never contradicted): the flow is the
// continuous ODE of the node; events are evaluated at the cycle instants k T after entry
// (T = 1 / rate, none on the cycle of entry). The analysis lets a guarded event fire from any
// state of the flowpipe where its guard holds (may-semantics: priority is ignored, a sound
// over-approximation: every state the runtime jumps from is such a state), and a sensor-driven
// event from any state. A trajectory must leave the node at the first cycle instant where a
// mapped guard holds and no earlier-declared unmapped guard can hold: once a flowpipe segment
// that contains a cycle instant lies entirely inside such a guard, every trajectory has jumped
// and the flowpipe ends (the only way a flowpipe ends besides the horizon). Invariants are not
// enforced by the runtime, so they do not cut flowpipes (they are the guard pass' business).
//
// State layout of the sets: the program variables, then the global time t, then the constant 1
// (the affine part of a flow is a linear flow of that coordinate, so the curvature term of the
// first segment covers it too).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mmca/analysis/reach/box.hpp"
#include "mmca/analysis/reach/zonotope.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::analysis::reach {

struct ReachSettings {
  std::optional<double> horizon_s;  // default: VERIFY HORIZON, else 10 s
  std::optional<double> step_s;     // default: horizon / 1000, at most the cycle period
  int order = 20;                   // zonotope order after each step
  int check_order = 2;              // order of the copy of a segment the guard/SAFE LPs see
  int max_jumps = 50;
  long max_segments = 2'000'000;
  std::optional<double> rate_hz;  // cycle rate; default Interface::max_rate_hz() (0: continuous)
  int taylor_terms = 4;           // minimum K of e^{A d}
  /// Bisections of the initial box tried when a property is not proved on the whole box.
  int max_splits = 64;
  /// Counterexample search: simulated trajectories from the initial set (corners and samples).
  int simulations = 64;
  unsigned seed = 1;
  /// Called now and then with (segments so far, current global time lower bound).
  std::function<void(long, double)> progress;
};

enum class Verdict { Safe, Unsafe, Reached, Unreached, Unknown };
const char* verdict_name(Verdict v);  // "safe", "unsafe", "reached", "unreached", "unknown"

struct Counterexample {
  double time = 0;              // s
  std::string node;             // where the property fails (or the state at the deadline)
  std::vector<double> initial;  // initial state (program variables)
  std::vector<double> state;    // the state at `time`
  std::vector<std::pair<double, std::string>> jumps;            // (time, node entered)
  std::vector<std::pair<double, std::vector<double>>> samples;  // the simulated trajectory
  std::string fault;  // the run ended in the fault stop of this event of `node` (empty: no)
};

struct PropertyResult {
  std::string label;  // the SAFE label or "REACH N WITHIN T"
  std::string kind;   // "SAFE" or "REACH"
  int index = 0;      // into Verify::safe / Verify::reach
  Verdict verdict = Verdict::Unknown;
  std::string reason;
  std::optional<Counterexample> counterexample;
  std::optional<double> time;  // REACH: latest time by which every trajectory entered N
};

/// A flowpipe segment, for bounds, plots and the soundness harness.
struct Segment {
  int node = 0;
  Box box;            // interval hull (program variables, t, 1)
  Zonotope zonotope;  // the segment itself (reduced)
};

struct NodeBounds {
  Box box;  // hull of every segment of the node (empty box when not reached)
  long segments = 0;
  long jumps = 0;  // jumps out of the node
};

struct ReachResult {
  std::vector<NodeBounds> nodes;  // per Program::nodes
  Box bounds;                     // over all nodes
  std::vector<Segment> segments;  // every segment (when kept)
  std::vector<PropertyResult> properties;
  long total_segments = 0;
  long total_jumps = 0;
  bool complete = true;  // no branch was cut by max-jumps or max-segments before the horizon
  std::vector<std::string> notes;  // why something could not be decided
  double seconds = 0;
  double horizon_s = 0, step_s = 0, rate_hz = 0;
};

/// The reachable set up to the horizon and the verdicts on every SAFE and REACH property.
/// `keep_segments`: store every segment (plots, tests). Throws std::invalid_argument for a
/// program the analysis cannot handle (no initial node, unbounded initial variables), with a
/// message that says why.
ReachResult analyze(const ir::Program& program, const ReachSettings& settings = {},
                    bool keep_segments = false);

}  // namespace mmca::analysis::reach
