// Internals of the hybrid reachability (reach.hpp): the per-node dynamics and checks in the
// coordinates of the sets, and the counterexample simulator.
#pragma once

#include <optional>
#include <vector>

#include "mmca/analysis/linear.hpp"
#include "mmca/analysis/model.hpp"
#include "mmca/analysis/reach/linear_flow.hpp"
#include "mmca/analysis/reach/reach.hpp"

namespace mmca::analysis::reach::detail {

/// A conjunction of linear atoms over the joint coordinates [x, t, 1, u]; `exact` is false when
/// nonlinear atoms were left out (the cell then over-approximates the predicate's cell) —
/// those atoms stay in `nonlinear` for interval refutation.
struct LinCell {
  std::vector<LinAtom> atoms;
  std::vector<Atom> nonlinear;
  bool exact = true;
};

/// EventDyn::target of a fault event without a TRANSITION: the fault stop, a terminal that is
/// not End (language.md 5.6). (-2: an ordinary unmapped event; -3 is Frame::sink's "none".)
inline constexpr int kFaultStopTarget = -4;

struct EventDyn {
  int event = -1;   // index into Node::events
  int target = -2;  // node index, ir::kEndNode, kFaultStopTarget, or -2 (no transition)
  bool guarded = false;
  std::vector<LinCell> guard;  // empty with guarded: the guard is FALSE
  ir::Expr guard_expr;         // the WHEN predicate (for the interval containment test)
};

struct NodeDyn {
  int n = 0, m = 0;  // program variables, node inputs
  int dim = 0;       // n + 2: variables, t, 1
  bool affine = true;
  Eigen::MatrixXd a;  // dim x dim (affine nodes)
  Eigen::MatrixXd b;  // dim x m: the centred input part
  Eigen::VectorXd u_center, u_radius;
  std::optional<StepOperators> ops;  // affine: computed once
  // nonlinear nodes: flows, Jacobian (n x (n+m)) and Hessians (n x (n+m) x (n+m))
  std::vector<ir::Expr> f;
  std::vector<std::vector<ir::Expr>> jac;
  std::vector<std::vector<std::vector<ir::Expr>>> hess;
  std::vector<EventDyn> events;
  // where no mapped guard holds: the conjunction of the negated guards of the events with a
  // WHEN and a TRANSITION (a segment that meets none of these cells lies in their union)
  std::vector<LinCell> stay;
  // per program variable: no flow in this node (its value stays what it was on entry), and not
  // reset on entry to it (it keeps the pre-state's value)
  std::vector<bool> still, kept;
  bool stay_known = false;  // false: the DNF was cut off at its cell limit
  // entry resets of this node, applied to the pre-state when it is entered
  IntervalMatrix reset;               // dim x dim (affine resets; identity rows otherwise)
  std::vector<int> nonlinear_resets;  // indices into Node::entry evaluated by intervals
};

/// The cells of a DNF over a node's space in joint coordinates.
std::vector<LinCell> cells_of(const Dnf& dnf, int n, int m);
/// Maps atoms of a node's space (vars, then inputs) to the joint coordinates.
LinExpr to_joint(const LinExpr& e, int n, int m);
/// Builds the dynamics of every node (throws std::invalid_argument for what cannot be handled).
std::vector<NodeDyn> build_dynamics(const ir::Program& program, const ProgramModel& model);
/// The set with the node's input box appended ([x, t, 1, u]).
Zonotope joint(const Zonotope& z, const NodeDyn& d);
/// Interval box (variables, inputs) for ir::eval_interval from a box of the joint coordinates.
struct IBox {
  std::vector<ir::Interval> x, u;
};
IBox interval_box(const Box& joint_box, const NodeDyn& d);

/// One nonlinear step from `x` of at most `delta` (halved until the remainder closes); nullopt
/// when it does not close at delta / 64. Returns the step taken in `taken`; `hint` is the
/// linearisation error bound of the last step (in/out; an empty-dimension box at first).
std::optional<StepResult> nonlinear_step(const NodeDyn& d, const Zonotope& x, double delta,
                                         int order, int terms, double& taken, Box& hint);

/// Applies node `target`'s entry resets to a pre-state box (dimension dim): the range resets
/// x_r IN [lo, hi] first (x_r takes the interval hull of [lo, hi] over the box), then the others
/// on that state (language.md 5.6). `range_may_be_empty` (optional) is set when some range's
/// lo > hi is possible on the box: the runtime faults there (a fault stop, not End).
Zonotope apply_reset(const ir::Program& program, const NodeDyn& target, int target_index,
                     const Box& pre, bool* range_may_be_empty = nullptr);

// ---- counterexample simulation (the runtime's semantics, docs/language.md §5.6) -------------

struct SimOptions {
  double period = 0.01;  // cycle period T (s)
  int substeps = 4;      // RK4 steps per cycle, as the runtime's model primitive
  double horizon = 10;
  bool inject_sensor = false;        // inject every mapped sensor-driven event at its first chance
  std::vector<double> input_choice;  // per input slot in [0, 1]: lo + c (hi - lo); empty: midpoint
};

struct SimTrace {
  std::vector<double> t;
  std::vector<int> node;
  std::vector<std::vector<double>> x;
  std::vector<std::pair<double, std::string>> jumps;
  bool ended = false;  // reached End
  double end_time = 0;
  std::string fault;  // the fault event whose stop ended the run (empty: none)
};
/// SimTrace::fault of a run that entered a node whose ENTRY range was empty (lo > hi).
inline constexpr const char* kEmptyEntryRange = "(empty ENTRY range)";

/// Simulates the automaton from `x0`; `stop(t, node, x)` ends the run early when it returns
/// true (the sample is kept).
SimTrace simulate(const ir::Program& program, const std::vector<double>& x0,
                  const SimOptions& options,
                  const std::function<bool(double, int, const std::vector<double>&)>& stop);

}  // namespace mmca::analysis::reach::detail
