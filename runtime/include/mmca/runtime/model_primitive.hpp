// The generic model primitive: runs a node whose type declares a model (VAR, FLOW, ENTRY,
// EVENT ... WHEN) but has no C++ implementation.
//
// enter()          applies the ENTRY resets, each evaluated in the pre-state;
// desired_state()  integrates the node's flows x' = f(x, u) over one cycle with fixed-step RK4
//                  (BindContext::model_substeps steps; variables without a flow keep their value;
//                  inputs are held at 0, or at the midpoint of their range when 0 is outside it)
//                  and leaves the desired state untouched (the robot holds);
// jump()           returns the first event, in declaration order, whose WHEN guard holds.
//                  Sensor-driven events (no WHEN) are only taken when injected
//                  (Engine::inject_event).
// The continuous state is the automaton's (one value per Program::variables entry, shared by all
// nodes). Expressions are compiled once into ir::CompiledExpr; a cycle does not allocate.
#pragma once

#include <span>
#include <vector>

#include "mmca/ir/expr.hpp"
#include "mmca/runtime/primitive.hpp"

namespace mmca::runtime {

class ModelPrimitive final : public Primitive {
 public:
  /// Throws BindError when the node's type has no model or an expression does not fit.
  explicit ModelPrimitive(const BindContext& ctx);

  void enter(const Context& ctx) override;
  void desired_state(const Context& ctx, State& desired) override;
  int jump(const Context& ctx) override;

  /// Advances the model state by h seconds (RK4, `substeps` equal steps).
  void integrate(double h);
  /// Values of the node's inputs used by the flows.
  std::span<const double> inputs() const { return u_; }

 private:
  struct Assign {
    int var = -1;
    ir::CompiledExpr expr;
  };
  void derivative(std::span<const double> x, std::span<double> dx) const;

  std::span<double> x_;
  std::vector<double> u_;
  std::vector<Assign> flows_;
  struct RangeAssign {  // ENTRY x IN [lo, hi]
    int var = -1;
    ir::CompiledExpr lo, hi;
  };
  std::vector<RangeAssign> ranges_;
  std::vector<Assign> resets_;
  std::vector<ir::CompiledExpr> guards_;  // empty(): sensor-driven event
  std::vector<double> k1_, k2_, k3_, k4_, xtmp_, comp_, reset_values_;
  int substeps_ = 4;
  int node_ = -1;
};

}  // namespace mmca::runtime
