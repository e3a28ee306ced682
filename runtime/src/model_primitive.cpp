#include "mmca/runtime/model_primitive.hpp"

#include <algorithm>

#include "mmca/runtime/registry.hpp"

namespace mmca::runtime {

namespace {
ir::CompiledExpr compile_checked(const BindContext& ctx, const ir::Expr& e, const char* what) {
  ir::CompiledExpr c(e);
  const ir::Node& n = ctx.ir_node();
  if (c.num_vars() > static_cast<int>(ctx.model_state.size()) ||
      c.num_inputs() > static_cast<int>(n.inputs.size())) {
    throw BindError(location_prefix(ctx.program, e.loc) + "node '" + n.name + "': " + what +
                    " uses a variable or input the program does not declare");
  }
  if (c.stack_depth() > ir::CompiledExpr::kLocalStack) {
    throw BindError(location_prefix(ctx.program, e.loc) + "node '" + n.name + "': " + what +
                    " is too deeply nested for the runtime evaluator");
  }
  return c;
}
}  // namespace

ModelPrimitive::ModelPrimitive(const BindContext& ctx)
    : x_(ctx.model_state), substeps_(std::max(1, ctx.model_substeps)), node_(ctx.node) {
  const ir::Node& n = ctx.ir_node();
  if (n.type_index < 0 || n.type_index >= static_cast<int>(ctx.program.types.size()) ||
      !ctx.program.types[static_cast<std::size_t>(n.type_index)].has_model) {
    throw BindError(location_prefix(ctx.program, n.loc) + "node '" + n.name + "': type '" + n.type +
                    "' has no model and no registered C++ implementation");
  }
  for (const auto& in : n.inputs) {
    // A bounded disturbance is held at its nominal value: 0 when admissible.
    u_.push_back(in.range.lo <= 0.0 && 0.0 <= in.range.hi ? 0.0
                                                          : 0.5 * (in.range.lo + in.range.hi));
  }
  for (const auto& f : n.flows) {
    if (f.var < 0 || f.var >= static_cast<int>(x_.size())) {
      throw BindError(location_prefix(ctx.program, f.loc) + "node '" + n.name +
                      "': flow of an undeclared variable");
    }
    flows_.push_back({f.var, compile_checked(ctx, f.rhs, "a flow")});
  }
  for (const auto& r : n.entry) {
    if (r.var < 0 || r.var >= static_cast<int>(x_.size())) {
      throw BindError(location_prefix(ctx.program, r.loc) + "node '" + n.name +
                      "': reset of an undeclared variable");
    }
    resets_.push_back({r.var, compile_checked(ctx, r.value, "an ENTRY reset")});
  }
  for (const auto& r : n.entry_ranges) {
    if (r.var < 0 || r.var >= static_cast<int>(x_.size())) {
      throw BindError(location_prefix(ctx.program, r.loc) + "node '" + n.name +
                      "': reset of an undeclared variable");
    }
    ranges_.push_back({r.var, compile_checked(ctx, r.lo, "an ENTRY range"),
                       compile_checked(ctx, r.hi, "an ENTRY range")});
  }
  for (const auto& e : n.events) {
    guards_.push_back(e.guard ? compile_checked(ctx, *e.guard, "a guard") : ir::CompiledExpr{});
  }
  const std::size_t nx = x_.size();
  k1_.assign(nx, 0.0);
  k2_.assign(nx, 0.0);
  k3_.assign(nx, 0.0);
  k4_.assign(nx, 0.0);
  xtmp_.assign(nx, 0.0);
  comp_.assign(nx, 0.0);
  reset_values_.assign(std::max(resets_.size(), ranges_.size()), 0.0);
}

void ModelPrimitive::enter(const Context& /*ctx*/) {
  // Other nodes may have changed the shared state since this node last ran.
  std::fill(comp_.begin(), comp_.end(), 0.0);
  const ir::EvalPoint at{x_, u_, node_};
  // language.md 5.6: the range resets on the pre-state (the held value clamped into [lo, hi];
  // an empty range keeps it, and the automaton's entry check then faults), then the others, all
  // reading that state, then all applied.
  for (std::size_t i = 0; i < ranges_.size(); ++i) {
    const double held = x_[static_cast<std::size_t>(ranges_[i].var)];
    reset_values_[i] =
        ir::range_reset_choice(held, ranges_[i].lo.eval(at), ranges_[i].hi.eval(at)).value_or(held);
  }
  for (std::size_t i = 0; i < ranges_.size(); ++i)
    x_[static_cast<std::size_t>(ranges_[i].var)] = reset_values_[i];
  for (std::size_t i = 0; i < resets_.size(); ++i) reset_values_[i] = resets_[i].expr.eval(at);
  for (std::size_t i = 0; i < resets_.size(); ++i) {
    x_[static_cast<std::size_t>(resets_[i].var)] = reset_values_[i];
  }
}

void ModelPrimitive::derivative(std::span<const double> x, std::span<double> dx) const {
  std::fill(dx.begin(), dx.end(), 0.0);
  const ir::EvalPoint at{x, u_, node_};
  for (const auto& f : flows_) dx[static_cast<std::size_t>(f.var)] = f.expr.eval(at);
}

void ModelPrimitive::integrate(double h) {
  if (flows_.empty() || h <= 0.0) return;
  const double s = h / substeps_;
  const std::size_t nx = x_.size();
  for (int step = 0; step < substeps_; ++step) {
    derivative(x_, k1_);
    for (std::size_t i = 0; i < nx; ++i) xtmp_[i] = x_[i] + 0.5 * s * k1_[i];
    derivative(xtmp_, k2_);
    for (std::size_t i = 0; i < nx; ++i) xtmp_[i] = x_[i] + 0.5 * s * k2_[i];
    derivative(xtmp_, k3_);
    for (std::size_t i = 0; i < nx; ++i) xtmp_[i] = x_[i] + s * k3_[i];
    derivative(xtmp_, k4_);
    for (std::size_t i = 0; i < nx; ++i) {
      // Compensated (Kahan) summation: over many cycles x = x0 + sum of increments stays
      // correctly rounded, so that a flow like g' = 1 reaches g = 1 at exactly t = 1 s.
      const double inc = s * (k1_[i] + 2.0 * k2_[i] + 2.0 * k3_[i] + k4_[i]) / 6.0 - comp_[i];
      const double sum = x_[i] + inc;
      comp_[i] = (sum - x_[i]) - inc;
      x_[i] = sum;
    }
  }
}

void ModelPrimitive::desired_state(const Context& ctx, State& /*desired*/) {
  integrate(ctx.dt);
}

int ModelPrimitive::jump(const Context& /*ctx*/) {
  const ir::EvalPoint at{x_, u_, node_};
  for (std::size_t e = 0; e < guards_.size(); ++e) {
    if (!guards_[e].empty() && guards_[e].holds(at)) return static_cast<int>(e);
  }
  return kNoEvent;
}

}  // namespace mmca::runtime
