// Internal state of a Simulator: the compiled expressions per node and the CVODE objects.
#pragma once

#include <cvode/cvode.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

#include <vector>

#include "mmca/ir/expr.hpp"
#include "mmca/simulation/simulator.hpp"

namespace mmca::simulation::detail {

inline constexpr int kNoTransition = -2;
/// NodeData::target of a fault event without a TRANSITION: the run ends in Outcome::Fault.
inline constexpr int kFaultStop = -3;

struct Assign {
  int var = -1;
  ir::CompiledExpr expr;
};

// One nonzero entry of the flow's Jacobian, d f_row / d x_col (symbolic, ir::derivative).
struct JacEntry {
  int row = -1, col = -1;
  ir::CompiledExpr expr;
};

struct NodeData {
  std::vector<double> u;  // held inputs
  std::vector<Assign> flows;
  std::vector<Assign> resets;
  std::vector<ir::CompiledExpr> guard;  // per event, witness; empty(): sensor-driven
  std::vector<ir::CompiledExpr> rate;   // per event, d(witness)/dt along the flows
  std::vector<int> target;            // per event: node, ir::kEndNode, kNoTransition or kFaultStop
  std::vector<ir::CompiledExpr> inv;  // per invariant conjunct, witness
  std::vector<std::vector<int>> inv_vars;
  std::vector<std::string> inv_text;
  std::vector<JacEntry> jac;  // BDF: the analytic Jacobian's nonzero entries
  bool analytic_jac = false;  // false: CVODE's difference quotients
};

struct SimState {
  SimState(const ir::Program& p, const Options& o);
  ~SimState();
  SimState(const SimState&) = delete;
  SimState& operator=(const SimState&) = delete;

  void load();        // the compiled expressions of the program (as it is now)
  void init_roots();  // CVodeRootInit for nroots witnesses, with their directions
  void reload();      // load() again, keeping the CVODE objects

  // CVODE callbacks: no allocation.
  int rhs(const double* x, double* dx) noexcept;
  int roots(const double* x, double* g) noexcept;
  int jacobian(const double* x, SUNMatrix J) noexcept;
  ir::EvalPoint at(const double* x) const;

  void reinit(double t);  // after a jump; keeps the statistics
  void read_stats(Stats& into) const;
  Stats stats() const;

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
  std::vector<int> rootsfound;
  std::vector<double> scratch, reset_values;
  Stats total, base;
  char last_error[512] = {0};

  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  N_Vector ytmp = nullptr;
  N_Vector yinst = nullptr;  // the state at a cycle instant (dense output)
  void* mem = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver ls = nullptr;
  SUNNonlinearSolver nls = nullptr;
};

}  // namespace mmca::simulation::detail

namespace mmca::simulation {
struct Simulator::Impl : detail::SimState {
  using SimState::SimState;
};
}  // namespace mmca::simulation
