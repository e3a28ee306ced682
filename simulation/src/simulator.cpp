#include "mmca/simulation/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "mmca/ir/cycle.hpp"
#include "mmca/ir/program_names.hpp"
#include "mmca/simulation/witness.hpp"
#include "sim_state.hpp"

namespace mmca::simulation {

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::End:
      return "end";
    case Outcome::Horizon:
      return "horizon";
    case Outcome::Zeno:
      return "zeno";
    case Outcome::InvariantViolation:
      return "invariant_violation";
    case Outcome::Fault:
      return "fault";
    case Outcome::Error:
      return "error";
  }
  return "error";
}

const char* method_name(Method m) {
  switch (m) {
    case Method::Bdf:
      return "bdf";
    case Method::Adams:
      return "adams";
    case Method::Dopri5:
      return "dopri5";
    case Method::Auto:
      return "auto";
    case Method::Rodas:
      return "rodas";
    case Method::Ros4:
      return "ros4";
  }
  return "bdf";
}

std::optional<Method> parse_method(std::string_view name) {
  for (const Method m :
       {Method::Bdf, Method::Adams, Method::Dopri5, Method::Auto, Method::Rodas, Method::Ros4})
    if (name == method_name(m)) return m;
  return std::nullopt;
}

Method auto_stiff_method(const Options& o, int nvars) {
  return nvars <= o.auto_rodas_max_vars ? Method::Rodas : Method::Bdf;
}

double runtime_period_s(const ir::Program& p) {
  return ir::cycle_period_s(ir::cycle_rate_hz(p));
}

std::vector<double> initial_state(const ir::Program& p) {
  std::vector<double> x(p.variables.size(), 0.0);
  for (std::size_t v = 0; v < x.size(); ++v) {
    if (p.variables[v].range)
      x[v] = std::clamp(0.0, p.variables[v].range->lo, p.variables[v].range->hi);
  }
  if (p.verify) {
    for (const auto& init : p.verify->init) {
      if (init.var >= 0 && init.var < static_cast<int>(x.size()))
        x[static_cast<std::size_t>(init.var)] = 0.5 * (init.range.lo + init.range.hi);
    }
  }
  return x;
}

namespace detail {

namespace {
// The inputs a node's flows see: 0, or the midpoint of the range when 0 is outside (runtime rule).
std::vector<double> held_inputs(const ir::Node& n) {
  std::vector<double> u;
  for (const auto& in : n.inputs)
    u.push_back(in.range.lo <= 0.0 && 0.0 <= in.range.hi ? 0.0 : 0.5 * (in.range.lo + in.range.hi));
  return u;
}

// b^2 as b·b for a base b of at most two levels (a leaf, or an operation on leaves): the
// correctly rounded square for the cost of a multiply. libm's pow costs ~50 ns a call — 15 % of
// the instructions of Robertson's run, 27 % of the oscillator sweep (its guard's squares) — and
// glibc's pow(b, 2) is within an ulp of b·b. Only the simulator's compiled copies change.
ir::Expr squares_as_products(ir::Expr e) {
  for (auto& a : e.args) a = squares_as_products(std::move(a));
  if (e.op == ir::Op::Pow && e.args.size() == 2 && e.args[1].op == ir::Op::Const &&
      e.args[1].value == 2.0 && ir::expr_depth(e.args[0]) <= 2) {
    ir::Expr base = std::move(e.args[0]);
    e.op = ir::Op::Mul;
    e.args = {base, base};
  }
  return e;
}

ir::CompiledExpr compiled(const ir::Expr& e) {
  return ir::CompiledExpr(squares_as_products(e));
}
}  // namespace

// d f_i / d x_j of a node's flows, symbolically (ir::derivative: piecewise for abs, min, max),
// nonzero entries only. A flow without a derivative leaves the node to difference quotients.
// Also the flows (one per variable, as NodeData::flows) and the entries as one block.
void analytic_jacobian(const ir::Node& pn, const std::vector<ir::Expr>& flows, NodeData& d) {
  try {
    std::vector<ir::Expr> entries;
    for (const auto& f : pn.flows) {
      for (const int j : variables_of(f.rhs)) {
        ir::Expr e = ir::derivative(f.rhs, ir::LeafKind::Var, j);
        if (e.op == ir::Op::Const && e.value == 0.0) continue;
        d.jac.push_back({f.var, j});
        entries.push_back(squares_as_products(std::move(e)));
      }
    }
    d.jac_block = ir::ExprBlock(entries);
    entries.insert(entries.begin(), flows.begin(), flows.end());
    d.flows_jac = ir::ExprBlock(entries);
    d.analytic_jac = true;
  } catch (const std::exception&) {
    d.jac.clear();
  }
}

// Root function k of node n as SimState::roots evaluates it (NodeData::roots): the guard
// witnesses padded to ev_roots, the invariant conjuncts padded to inv_roots (1: never a root),
// then the monitors, each as compiled() compiles it.
std::vector<ir::Expr> SimState::root_functions(const ir::Node& pn) const {
  std::vector<ir::Expr> out(static_cast<std::size_t>(nroots), ir::make_const(1.0));
  for (std::size_t e = 0; e < pn.events.size() && e < static_cast<std::size_t>(ev_roots); ++e)
    if (pn.events[e].guard) out[e] = squares_as_products(witness(*pn.events[e].guard));
  if (pn.invariant) {
    const auto cs = conjuncts(*pn.invariant);
    for (std::size_t c = 0; c < cs.size() && c < static_cast<std::size_t>(inv_roots); ++c)
      out[static_cast<std::size_t>(ev_roots) + c] = squares_as_products(witness(*cs[c]));
  }
  for (std::size_t m = 0; m < options.monitors.size(); ++m)
    out[static_cast<std::size_t>(ev_roots + inv_roots) + m] =
        squares_as_products(witness(options.monitors[m]));
  return out;
}

// The compiled expressions of every node (flows, resets, guard witnesses and their rates,
// invariant conjuncts) and of the monitors; the number of root functions they need.
void SimState::load() {
  const ir::Program& p = program;
  nvars = static_cast<int>(p.variables.size());
  const int n = std::max(1, nvars);
  nodes.clear();
  monitors.clear();
  max_events = max_inv = 0;
  std::size_t regs_size = 1;
  std::optional<ir::ProgramNames> names;  // for the invariants' texts, made at the first one
  for (const auto& pn : p.nodes) {
    NodeData d;
    d.u = held_inputs(pn);
    // one output per variable, its flow or 0 (then rhs writes dx whole, in one pass)
    std::vector<ir::Expr> flows(p.variables.size(), ir::make_const(0.0));
    for (const auto& f : pn.flows)
      flows[static_cast<std::size_t>(f.var)] = squares_as_products(f.rhs);
    d.flows = ir::ExprBlock(flows);
    for (const auto& r : pn.entry_ranges)
      d.ranges.push_back({r.var, compiled(r.lo), compiled(r.hi)});
    for (const auto& r : pn.entry) d.resets.push_back({r.var, compiled(r.value)});
    d.target.assign(pn.events.size(), kNoTransition);
    for (std::size_t e = 0; e < pn.events.size(); ++e)
      if (pn.events[e].fault) d.target[e] = kFaultStop;  // unmapped: the fault stop
    for (const auto& t : pn.transitions) d.target[static_cast<std::size_t>(t.event)] = t.target;
    for (const auto& ev : pn.events) {
      d.guard.push_back(ev.guard ? compiled(witness(*ev.guard)) : ir::CompiledExpr());
    }
    d.rate.assign(pn.events.size(), std::nullopt);  // compiled when first needed (rate())
    if (pn.invariant) {
      for (const ir::Expr* c : conjuncts(*pn.invariant)) {
        d.inv.push_back(compiled(witness(*c)));
        d.inv_vars.push_back(variables_of(*c));
        if (!names) names.emplace(p);
        d.inv_text.push_back(ir::to_string(*c, names->of(static_cast<int>(&pn - p.nodes.data()))));
      }
    }
    max_events = std::max(max_events, static_cast<int>(d.guard.size()));
    max_inv = std::max(max_inv, static_cast<int>(d.inv.size()));
    regs_size = std::max(regs_size, d.flows.scratch_size());
    nodes.push_back(std::move(d));
  }
  for (const auto& m : options.monitors) monitors.push_back(compiled(witness(m)));
  const bool sampled = options.cycle_s > 0.0;
  ev_roots = sampled ? 0 : max_events;
  inv_roots = sampled ? 0 : max_inv;
  nroots = ev_roots + inv_roots + static_cast<int>(monitors.size());
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    nodes[k].roots = ir::ExprBlock(root_functions(p.nodes[k]));
    regs_size = std::max(regs_size, nodes[k].roots.scratch_size());
  }
  regs.assign(regs_size, 0.0);
  jac_values.assign(1, 0.0);
  fj_values.assign(1, 0.0);
  reset_values.assign(static_cast<std::size_t>(n), 0.0);
  xinst.assign(static_cast<std::size_t>(n), 0.0);
  xtmp.assign(static_cast<std::size_t>(n), 0.0);
}

SimState::SimState(const ir::Program& p, const Options& o) : program(p), options(o) {
  load();
  switch (o.method) {
    case Method::Bdf:
    case Method::Adams:
      integ = make_cvode(*this, o.method == Method::Bdf);
      break;
    case Method::Dopri5:
      integ = make_dopri5(*this, false);
      break;
    case Method::Auto:
      integ = make_auto(*this);
      break;
    case Method::Rodas:
      integ = make_rodas(*this);
      break;
    case Method::Ros4:
      integ = make_ros4(*this);
      break;
  }
}

SimState::~SimState() = default;

void SimState::reload() {
  const int old_vars = nvars, old_roots = nroots;
  load();
  if (nvars != old_vars)
    throw std::invalid_argument("Simulator::reload: the program's variables changed");
  if (nroots != old_roots) integ->roots_changed();
}

// The flows in one pass of the node's block, straight into dx (a variable without a flow: 0).
int SimState::rhs(const double* x, double* dx) noexcept {
  const NodeData& d = nodes[static_cast<std::size_t>(node)];
  const auto n = static_cast<std::size_t>(nvars);
  if (n == 0) {
    dx[0] = 0.0;
    return 0;
  }
  try {
    d.flows.eval(at(x), {dx, n}, regs);
  } catch (...) {
    return -1;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(dx[i])) return 1;  // recoverable: CVODE retries with a smaller step
  return 0;
}

int SimState::jacobian(const double* x) noexcept {
  const NodeData& d = nodes[static_cast<std::size_t>(node)];
  try {
    d.jac_block.eval(at(x), jac_values, regs);
  } catch (...) {
    return -1;
  }
  for (std::size_t k = 0; k < d.jac.size(); ++k)
    if (!std::isfinite(jac_values[k])) return 1;
  return 0;
}

int SimState::rhs_and_jacobian(const double* x, double* dx) noexcept {
  const NodeData& d = nodes[static_cast<std::size_t>(node)];
  const auto n = static_cast<std::size_t>(nvars);
  try {
    d.flows_jac.eval(at(x), fj_values, regs);
  } catch (...) {
    return -1;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(fj_values[i])) return 1;
    dx[i] = fj_values[i];
  }
  if (n == 0) dx[0] = 0.0;
  for (std::size_t k = 0; k < d.jac.size(); ++k)
    if (!std::isfinite(fj_values[n + k])) return 2;
  return 0;
}

// d(witness)/dt of the active node's event e along its flows, symbolic (lie_derivative), compiled
// on the first entry that needs it: the grazing test is rare, and its derivative and
// simplification were 80 % of a parameter sweep's instructions when every reload built them.
const ir::CompiledExpr& SimState::rate(std::size_t e) {
  auto& r = nodes[static_cast<std::size_t>(node)].rate[e];
  if (!r) {
    const ir::Node& pn = program.nodes[static_cast<std::size_t>(node)];
    ir::Expr rate = ir::make_const(0.0);
    try {
      rate = lie_derivative(witness(*pn.events[e].guard), pn.flows);
    } catch (const std::exception&) {
      // no derivative (e.g. a predicate inside): treat as not leaving at entry
    }
    r = compiled(rate);
  }
  return *r;
}

// The active node's symbolic Jacobian (analytic_jacobian), derived and compiled when a stiff
// method first asks for it after a (re)load, as rate() does: auto runs most sweep points with
// dopri5 alone, and the derivatives were 2.9 % of the oscillator sweep's instructions when every
// reload built them. The same expressions and the same compile as before, so the same bits.
bool SimState::has_analytic_jacobian() {
  NodeData& d = nodes[static_cast<std::size_t>(node)];
  if (d.jac_built) return d.analytic_jac;
  d.jac_built = true;
  if (options.method == Method::Adams || options.method == Method::Dopri5 ||
      !options.analytic_jacobian)
    return false;
  const ir::Node& pn = program.nodes[static_cast<std::size_t>(node)];
  std::vector<ir::Expr> flows(program.variables.size(), ir::make_const(0.0));
  for (const auto& f : pn.flows)
    flows[static_cast<std::size_t>(f.var)] = squares_as_products(f.rhs);
  analytic_jacobian(pn, flows, d);
  regs.resize(std::max({regs.size(), d.jac_block.scratch_size(), d.flows_jac.scratch_size()}));
  jac_values.resize(std::max(jac_values.size(), d.flows_jac.outputs()));
  fj_values.resize(std::max(fj_values.size(), d.flows_jac.outputs()));
  return d.analytic_jac;
}

// Every root function of the active node in one pass of its block, straight into g.
int SimState::roots(const double* x, double* g) noexcept {
  const NodeData& d = nodes[static_cast<std::size_t>(node)];
  try {
    d.roots.eval(at(x), {g, static_cast<std::size_t>(nroots)}, regs);
  } catch (...) {
    return -1;
  }
  return 0;
}

}  // namespace detail

Simulator::Simulator(const ir::Program& program, Options options)
    : program_(program), options_(std::move(options)) {
  if (program_.initial_node < 0 || program_.initial_node >= static_cast<int>(program_.nodes.size()))
    throw std::invalid_argument("the program has no valid initial node");
  if (!(options_.rtol > 0.0) || !(options_.atol > 0.0))
    throw std::invalid_argument("rtol and atol must be positive");
  if (options_.horizon_s && !(*options_.horizon_s > 0.0 && std::isfinite(*options_.horizon_s)))
    throw std::invalid_argument("the horizon must be positive and finite");
  if (options_.zeno_jumps < 1 || !(options_.zeno_window_s >= 0.0))
    throw std::invalid_argument("bad Zeno guard (zeno_jumps >= 1, zeno_window_s >= 0)");
  if (!(options_.cycle_s == 0.0 || (options_.cycle_s >= 1e-5 && options_.cycle_s <= 1e3)))
    throw std::invalid_argument("cycle_s must be 0 (continuous time) or in [1e-5, 1000] s");
  if (options_.trace_dt_s < 0.0 || !std::isfinite(options_.trace_dt_s))
    throw std::invalid_argument("trace_dt_s must be >= 0");
  for (const auto& s : options_.schedule)
    if (!(s.time_s >= 0.0) || !std::isfinite(s.time_s))
      throw std::invalid_argument("scheduled event '" + s.event + "' at a bad time");
  std::stable_sort(
      options_.schedule.begin(), options_.schedule.end(),
      [](const ScheduledEvent& a, const ScheduledEvent& b) { return a.time_s < b.time_s; });
  impl_ = std::make_unique<Impl>(program_, options_);
}

Simulator::~Simulator() = default;

void Simulator::reload() {
  impl_->reload();
}

}  // namespace mmca::simulation
