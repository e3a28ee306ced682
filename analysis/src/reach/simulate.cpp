// The counterexample simulator: the runtime's semantics (docs/language.md §5.6) on the IR —
// cycles of period T, range resets clamp the held value into [lo, hi] of the pre-state, then the
// entry resets read that state, no event on the cycle of entry, then the
// first guarded event in declaration order whose guard holds (an unmapped one keeps the node; an
// unmapped fault event stops the run, SimTrace::fault),
// the flow integrated by RK4 with `substeps` steps per cycle (as the model primitive does).
// A sensor-driven event is injected only when asked (then at every cycle where it can be).
#include <cmath>

#include "internal.hpp"
#include "mmca/ir/expr.hpp"

namespace mmca::analysis::reach::detail {

namespace {

struct CompiledNode {
  std::vector<int> var;  // flow variable per compiled flow
  std::vector<ir::CompiledExpr> rhs;
  std::vector<ir::CompiledExpr> guard;  // per event (empty: sensor-driven)
  std::vector<int> target;              // per event: -2 unmapped, kFaultStopTarget
  std::vector<int> reset_var;
  std::vector<ir::CompiledExpr> reset;
  std::vector<int> range_var;
  std::vector<ir::CompiledExpr> range_lo, range_hi;
  std::vector<double> u;
};

std::vector<CompiledNode> compile_nodes(const ir::Program& p, const SimOptions& o) {
  std::vector<CompiledNode> out;
  std::size_t slot = 0;
  for (const ir::Node& node : p.nodes) {
    CompiledNode c;
    for (const ir::Flow& f : node.flows) {
      c.var.push_back(f.var);
      c.rhs.emplace_back(f.rhs);
    }
    for (std::size_t e = 0; e < node.events.size(); ++e) {
      c.guard.push_back(node.events[e].guard ? ir::CompiledExpr(*node.events[e].guard)
                                             : ir::CompiledExpr());
      int target = node.events[e].fault ? kFaultStopTarget : -2;
      for (const ir::Transition& t : node.transitions)
        if (t.event == static_cast<int>(e)) target = t.target;
      c.target.push_back(target);
    }
    for (const ir::Reset& r : node.entry) {
      c.reset_var.push_back(r.var);
      c.reset.emplace_back(r.value);
    }
    for (const ir::RangeReset& r : node.entry_ranges) {
      c.range_var.push_back(r.var);
      c.range_lo.emplace_back(r.lo);
      c.range_hi.emplace_back(r.hi);
    }
    for (const ir::Input& in : node.inputs) {
      const double s = slot < o.input_choice.size() ? o.input_choice[slot] : 0.5;
      ++slot;
      c.u.push_back(in.range.lo + s * (in.range.hi - in.range.lo));
    }
    out.push_back(std::move(c));
  }
  return out;
}

void rhs(const CompiledNode& c, const std::vector<double>& x, std::vector<double>& dx) {
  std::fill(dx.begin(), dx.end(), 0.0);
  const ir::EvalPoint at{x, c.u};
  for (std::size_t k = 0; k < c.rhs.size(); ++k)
    dx[static_cast<std::size_t>(c.var[k])] = c.rhs[k].eval(at);
}

void rk4(const CompiledNode& c, std::vector<double>& x, double h) {
  const std::size_t n = x.size();
  std::vector<double> k1(n), k2(n), k3(n), k4(n), y(n);
  rhs(c, x, k1);
  for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * k1[i];
  rhs(c, y, k2);
  for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * k2[i];
  rhs(c, y, k3);
  for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + h * k3[i];
  rhs(c, y, k4);
  for (std::size_t i = 0; i < n; ++i) x[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

// The entry resets (language.md 5.6); false when a range is empty (the run faults).
bool enter(const CompiledNode& c, std::vector<double>& x) {
  const std::vector<double> pre = x;
  const ir::EvalPoint at_pre{pre, {}};
  for (std::size_t k = 0; k < c.range_var.size(); ++k) {
    const auto i = static_cast<std::size_t>(c.range_var[k]);
    const auto v =
        ir::range_reset_choice(pre[i], c.range_lo[k].eval(at_pre), c.range_hi[k].eval(at_pre));
    if (!v) return false;
    x[i] = *v;
  }
  std::vector<double> v(c.reset.size());
  const ir::EvalPoint at{x, {}};
  for (std::size_t k = 0; k < c.reset.size(); ++k) v[k] = c.reset[k].eval(at);
  for (std::size_t k = 0; k < c.reset.size(); ++k)
    x[static_cast<std::size_t>(c.reset_var[k])] = v[k];
  return true;
}

}  // namespace

SimTrace simulate(const ir::Program& program, const std::vector<double>& x0, const SimOptions& o,
                  const std::function<bool(double, int, const std::vector<double>&)>& stop) {
  const std::vector<CompiledNode> nodes = compile_nodes(program, o);
  SimTrace tr;
  std::vector<double> x = x0;
  int node = program.initial_node;
  double t = 0;
  long cycle = 0;  // cycles since entry
  const long total = static_cast<long>(std::ceil(o.horizon / o.period - 1e-9));
  auto record = [&] {
    tr.t.push_back(t);
    tr.node.push_back(node);
    tr.x.push_back(x);
    return stop && stop(t, node, x);
  };
  if (!enter(nodes[static_cast<std::size_t>(node)], x)) {
    tr.fault = kEmptyEntryRange;
    record();
    return tr;
  }
  if (record()) return tr;
  for (long k = 0; k < total; ++k) {
    const CompiledNode& c = nodes[static_cast<std::size_t>(node)];
    if (cycle > 0) {
      int chosen = -1;
      if (o.inject_sensor)
        for (std::size_t e = 0; e < c.guard.size() && chosen < 0; ++e)
          if (c.guard[e].empty() && c.target[e] != -2) chosen = static_cast<int>(e);
      for (std::size_t e = 0; e < c.guard.size() && chosen < 0; ++e)
        if (!c.guard[e].empty() && c.guard[e].holds(ir::EvalPoint{x, c.u, node}))
          chosen = static_cast<int>(e);
      if (chosen >= 0 && c.target[static_cast<std::size_t>(chosen)] != -2) {
        const int target = c.target[static_cast<std::size_t>(chosen)];
        if (target == kFaultStopTarget) {
          tr.fault = program.nodes[static_cast<std::size_t>(node)]
                         .events[static_cast<std::size_t>(chosen)]
                         .name;
          return tr;
        }
        tr.jumps.emplace_back(t, program.node_name(target));
        if (target == ir::kEndNode) {
          tr.ended = true;
          tr.end_time = t;
          return tr;
        }
        node = target;
        cycle = 0;
        if (!enter(nodes[static_cast<std::size_t>(node)], x)) {
          tr.fault = kEmptyEntryRange;
          record();
          return tr;
        }
        if (record()) return tr;
      }
    }
    const CompiledNode& cur = nodes[static_cast<std::size_t>(node)];
    for (int s = 0; s < o.substeps; ++s) rk4(cur, x, o.period / o.substeps);
    t = static_cast<double>(k + 1) * o.period;
    ++cycle;
    if (record()) return tr;
  }
  return tr;
}

}  // namespace mmca::analysis::reach::detail
