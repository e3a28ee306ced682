// Internal state of a Simulator: the compiled expressions per node and the integrator.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "integrator.hpp"

#include "mmca/ir/expr.hpp"
#include "mmca/ir/expr_block.hpp"
#include "mmca/simulation/simulator.hpp"

namespace mmca::simulation::detail {

inline constexpr int kNoTransition = -2;
/// NodeData::target of a fault event without a TRANSITION: the run ends in Outcome::Fault.
inline constexpr int kFaultStop = -3;

struct Assign {
  int var = -1;
  ir::CompiledExpr expr;
};

// Where a nonzero entry of the flow's Jacobian, d f_row / d x_col (symbolic, ir::derivative),
// goes: NodeData::jac_block's output of the same position.
struct JacEntry {
  int row = -1, col = -1;
};

// ENTRY x IN [lo, hi] (the bounds read the pre-state).
struct RangeAssign {
  int var = -1;
  ir::CompiledExpr lo, hi;
};

struct NodeData {
  std::vector<double> u;  // held inputs
  ir::ExprBlock flows;    // output v: the flow of variable v (or 0), shared subexpressions once
  std::vector<RangeAssign> ranges;  // applied before `resets` (language.md 5.6)
  std::vector<Assign> resets;
  std::vector<ir::CompiledExpr> guard;  // per event, witness; empty(): sensor-driven
  // per event, d(witness)/dt along the flows: SimState::rate() compiles it on first use
  std::vector<std::optional<ir::CompiledExpr>> rate;
  std::vector<int> target;            // per event: node, ir::kEndNode, kNoTransition or kFaultStop
  std::vector<ir::CompiledExpr> inv;  // per invariant conjunct, witness
  std::vector<std::vector<int>> inv_vars;
  std::vector<std::string> inv_text;
  // BDF, rodas (and auto): the analytic Jacobian's nonzero entries; it, jac_block, flows_jac
  // and analytic_jac are built by SimState::has_analytic_jacobian on first use (jac_built)
  std::vector<JacEntry> jac;
  ir::ExprBlock jac_block;  // their values, in jac's order, in one pass
  ir::ExprBlock flows_jac;  // the outputs of `flows`, then those of jac_block: one pass
  // The root functions of SimState::roots in one pass, output k = root function k: the guard
  // witnesses (1 for a sensor-driven event and past the node's events), the invariant conjuncts
  // (1 past the node's), the monitors.
  ir::ExprBlock roots;
  bool analytic_jac = false;  // false: CVODE's difference quotients
  bool jac_built = false;
};

struct SimState {
  SimState(const ir::Program& p, const Options& o);
  ~SimState();
  SimState(const SimState&) = delete;
  SimState& operator=(const SimState&) = delete;

  void load();    // the compiled expressions of the program (as it is now)
  void reload();  // load() again, keeping the integrator
  std::vector<ir::Expr> root_functions(const ir::Node& pn) const;  // NodeData::roots' outputs
  const ir::CompiledExpr& rate(std::size_t event);  // the active node's (NodeData::rate)

  // The active node's flow and root functions (the integrators' callbacks): no allocation.
  // rhs: 0, 1 when a value is not finite (recoverable: a smaller step), -1 on an exception.
  int rhs(const double* x, double* dx) noexcept;
  int roots(const double* x, double* g) noexcept;
  // Whether the active node has a symbolic Jacobian (jacobian(), rhs_and_jacobian()); built on
  // the first call after a (re)load. Callers ask before they use NodeData::jac.
  bool has_analytic_jacobian();
  // The active node's Jacobian entries at x: jac_values[k] = d f_row / d x_col of its jac[k]
  // (the codes of rhs).
  int jacobian(const double* x) noexcept;
  // Both at once (rodas at a step's start, sharing what flows and derivatives have in common):
  // 0, 1 a flow not finite, 2 a Jacobian entry not finite (dx is then valid), −1 an exception.
  // The entries stay in fj_values (jac[k]'s at fj_values[nvars + k]: not copied).
  int rhs_and_jacobian(const double* x, double* dx) noexcept;
  ir::EvalPoint at(const double* x) const {
    return {std::span<const double>(x, static_cast<std::size_t>(nvars)),
            nodes[static_cast<std::size_t>(node)].u, node};
  }

  const ir::Program& program;
  const Options& options;
  int nvars = 0;
  int node = 0;
  std::vector<NodeData> nodes;
  std::vector<ir::CompiledExpr> monitors;  // witnesses
  int max_events = 0;
  int max_inv = 0;
  // Root functions: guard witnesses [0, ev_roots), invariant conjuncts [ev_roots, +inv_roots),
  // then the monitors. The sampled cycle evaluates guards and invariants at the instants only.
  int ev_roots = 0;
  int inv_roots = 0;
  int nroots = 0;
  /// The crossing direction of root function k: +1 a guard rising into it, −1 an invariant
  /// conjunct or monitor falling out of it.
  int direction(int k) const { return k < ev_roots ? 1 : -1; }
  std::vector<double> reset_values;
  std::vector<double> regs;        // the ExprBlocks' registers (the largest block's)
  std::vector<double> jac_values;  // jacobian()'s
  std::vector<double> fj_values;   // rhs_and_jacobian()'s flows_jac outputs
  std::vector<double> xinst;       // the state at a cycle instant (dense output)
  std::vector<double> xtmp;        // a trace row (dense output)
  std::unique_ptr<Integrator> integ;
};

}  // namespace mmca::simulation::detail

namespace mmca::simulation {
struct Simulator::Impl : detail::SimState {
  using SimState::SimState;
};
}  // namespace mmca::simulation
