// Construction of the analysis model (see model.hpp for the sets and why they are sound).
#include "mmca/analysis/model.hpp"

#include <algorithm>
#include <stdexcept>
#include <tuple>

namespace mmca::analysis {

int DomainCell::add_base(const std::optional<ir::Range>& range) {
  const int j = num_base++;
  if (range) {
    LinExpr lo = lin_const(to_rational(range->lo));  // lo - w <= 0
    lo.add_term(static_cast<std::size_t>(j), -1);
    LinExpr hi = lin_const(-to_rational(range->hi));  // w - hi <= 0
    hi.add_term(static_cast<std::size_t>(j), 1);
    constraints.push_back({std::move(lo), Rel::Le});
    constraints.push_back({std::move(hi), Rel::Le});
  }
  return j;
}

std::vector<LinExpr> DomainCell::bind_space(const ir::Node& node) {
  std::vector<LinExpr> map = x;
  for (const ir::Input& in : node.inputs)
    map.push_back(lin_var(static_cast<std::size_t>(add_base(in.range))));
  return map;
}

void add_atoms(std::vector<LinAtom>& out, std::span<const LinAtom> atoms,
               std::span<const LinExpr> map) {
  out.reserve(out.size() + atoms.size());
  for (const LinAtom& a : atoms) out.push_back({substitute(a.e, map), a.rel});
}

void add_atoms(std::vector<LinAtom>& out, const Cell& cell, std::span<const LinExpr> map) {
  out.reserve(out.size() + cell.atoms.size());
  for (const Atom& a : cell.atoms)
    if (a.lin) out.push_back({substitute(*a.lin, map), a.rel});
}

std::vector<double> state_at(const std::vector<LinExpr>& x, std::span<const Rational> w) {
  std::vector<double> v;
  v.reserve(x.size());
  for (const LinExpr& e : x) v.push_back(to_double(e.eval(w)));
  return v;
}

bool in_ranges(const ir::Program& program, std::span<const double> x) {
  for (std::size_t i = 0; i < program.variables.size(); ++i) {
    const auto& r = program.variables[i].range;
    if (r && (x[i] < r->lo || x[i] > r->hi)) return false;
  }
  return true;
}

namespace {

bool is_zero(const ir::Expr& e) {
  return e.op == ir::Op::Const && !e.boolean && e.value == 0.0;
}

// Multiplies a list of cells by the cells of a DNF whose atoms are bound through `map_for`
// (called once per cell: it may append input base variables; it returns the cell's map, built
// in the storage it is given only when that is not an existing vector). Nonlinear atoms are dropped
// and mark the cell inexact; an incomplete DNF is dropped altogether (over-approximation).
template <class MapFor>
std::vector<DomainCell> multiply(std::vector<DomainCell> cells, const Dnf& dnf, MapFor&& map_for,
                                 std::size_t max_cells) {
  if (!dnf.complete || dnf.cells.size() * cells.size() > max_cells) {
    for (DomainCell& c : cells) c.exact = false;
    return cells;
  }
  std::vector<DomainCell> out;
  out.reserve(cells.size() * dnf.cells.size());
  for (DomainCell& c : cells)
    for (std::size_t k = 0; k < dnf.cells.size(); ++k) {
      const Cell& d = dnf.cells[k];
      // the last product of c takes c itself (most DNFs have one cell: no copy at all)
      // NOLINTNEXTLINE(bugprone-use-after-move): moved only at the last k, then c is not read
      DomainCell n = k + 1 == dnf.cells.size() ? std::move(c) : c;
      std::vector<LinExpr> storage;
      const std::vector<LinExpr>& map = map_for(n, storage);
      if (!d.linear()) n.exact = false;
      add_atoms(n.constraints, d, map);
      out.push_back(std::move(n));
    }
  return out;
}

void mark_vars(const ir::Expr& e, std::vector<bool>& used) {
  if (e.op == ir::Op::Var && e.index >= 0 && e.index < static_cast<int>(used.size()))
    used[static_cast<std::size_t>(e.index)] = true;
  for (const ir::Expr& a : e.args) mark_vars(a, used);
}

// Per variable: VERIFY INIT gives its range.
std::vector<bool> init_covered(const ir::Program& program) {
  std::vector<bool> init(program.variables.size(), false);
  if (program.verify)
    for (const ir::InitRange& r : program.verify->init)
      if (r.var >= 0 && r.var < static_cast<int>(init.size()))
        init[static_cast<std::size_t>(r.var)] = true;
  return init;
}

// Every variable the invariant of node k reads has a VERIFY INIT range (or there is none).
bool node_invariant_covered(const ir::Program& program, int k, const std::vector<bool>& init) {
  const ir::Node& node = program.nodes[static_cast<std::size_t>(k)];
  if (!node.invariant) return true;
  std::vector<bool> used(program.variables.size(), false);
  mark_vars(*node.invariant, used);
  for (std::size_t i = 0; i < used.size(); ++i)
    if (used[i] && !init[i]) return false;
  return true;
}

// Removes the cells that are empty (one exact decision each).
void prune(std::vector<DomainCell>& cells) {
  std::vector<DomainCell> kept;
  for (DomainCell& c : cells)
    if (find_point(c.num_base, c.constraints).feasible) kept.push_back(std::move(c));
  cells = std::move(kept);
}

}  // namespace

namespace {

// The declared ranges as atoms over the variables (lo - x <= 0, x - hi <= 0).
std::vector<LinAtom> range_atoms(const ir::Program& program) {
  std::vector<LinAtom> ranges;
  for (std::size_t i = 0; i < program.variables.size(); ++i) {
    const auto& r = program.variables[i].range;
    if (!r) continue;
    LinExpr lo = lin_const(to_rational(r->lo));
    lo.add_term(i, -1);
    LinExpr hi = lin_const(-to_rational(r->hi));
    hi.add_term(i, 1);
    ranges.push_back({std::move(lo), Rel::Le});
    ranges.push_back({std::move(hi), Rel::Le});
  }
  return ranges;
}

// A node's predicates in DNF, its flows and resets in exact affine form.
NodeModel node_model(const ir::Node& node, int n, const ModelOptions& options) {
  NodeModel nm;
  nm.space = Space{n, static_cast<int>(node.inputs.size())};
  nm.has_invariant = node.invariant.has_value();
  const ir::Expr inv = node.invariant ? *node.invariant : ir::make_bool(true);
  std::tie(nm.invariant, nm.not_invariant) = to_dnf_pair(inv, nm.space, options.max_cells);
  nm.events.resize(node.events.size());
  for (std::size_t e = 0; e < node.events.size(); ++e) {
    EventModel& em = nm.events[e];
    em.guarded = node.events[e].guard.has_value();
    const ir::Expr g = em.guarded ? *node.events[e].guard : ir::make_bool(true);
    std::tie(em.guard, em.not_guard) = to_dnf_pair(g, nm.space, options.max_cells);
    em.fault_stop = node.events[e].fault;  // cleared below when a TRANSITION maps it
  }
  for (std::size_t t = 0; t < node.transitions.size(); ++t) {
    const ir::Transition& tr = node.transitions[t];
    if (tr.event < 0 || tr.event >= static_cast<int>(nm.events.size())) continue;
    nm.events[static_cast<std::size_t>(tr.event)].transition = static_cast<int>(t);
    nm.events[static_cast<std::size_t>(tr.event)].target = tr.target;
    nm.events[static_cast<std::size_t>(tr.event)].fault_stop = false;
  }
  nm.flow.assign(static_cast<std::size_t>(n), LinExpr{});
  nm.flowing.assign(static_cast<std::size_t>(n), false);
  for (const ir::Flow& f : node.flows) {
    if (f.var < 0 || f.var >= n) continue;
    const auto v = static_cast<std::size_t>(f.var);
    nm.flow[v] = exact_affine(f.rhs, nm.space);
    nm.flowing[v] = !is_zero(f.rhs);
  }
  nm.reset.assign(static_cast<std::size_t>(n), std::nullopt);
  nm.reset_nonlinear.assign(static_cast<std::size_t>(n), false);
  const Space pre_space{n, 0};  // a reset reads the pre-state
  for (const ir::Reset& r : node.entry) {
    if (r.var < 0 || r.var >= n) continue;
    const auto v = static_cast<std::size_t>(r.var);
    nm.reset[v] = exact_affine(r.value, pre_space);
    nm.reset_nonlinear[v] = !nm.reset[v].has_value();
  }
  nm.ranged.assign(static_cast<std::size_t>(n), false);
  nm.range_lo.assign(static_cast<std::size_t>(n), std::nullopt);
  nm.range_hi.assign(static_cast<std::size_t>(n), std::nullopt);
  for (const ir::RangeReset& r : node.entry_ranges) {
    if (r.var < 0 || r.var >= n) continue;
    const auto v = static_cast<std::size_t>(r.var);
    nm.ranged[v] = true;
    nm.range_lo[v] = exact_affine(r.lo, pre_space);
    nm.range_hi[v] = exact_affine(r.hi, pre_space);
  }
  return nm;
}

// The state after the range resets of `target` (language.md 5.6): z with each range-reset
// variable replaced by a fresh base variable w, lo(z) <= w <= hi(z). A side that is not affine
// is dropped (the cell is inexact, and w is then bounded only by the declared range).
std::vector<LinExpr> range_map(DomainCell& c, const NodeModel& target,
                               const std::vector<LinExpr>& z) {
  std::vector<LinExpr> mid = z;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (!target.ranged[i]) continue;
    mid[i] = lin_var(static_cast<std::size_t>(c.add_base(std::nullopt)));
    if (target.range_lo[i])  // lo(z) - w <= 0
      c.constraints.push_back({substitute(*target.range_lo[i], z) - mid[i], Rel::Le});
    if (target.range_hi[i])  // w - hi(z) <= 0
      c.constraints.push_back({mid[i] - substitute(*target.range_hi[i], z), Rel::Le});
    if (!target.range_lo[i] || !target.range_hi[i]) c.exact = false;
  }
  return mid;
}

// The jump into `target` from the pre-state: the range resets (z), then x_i := R_i(z) for a reset
// variable, a fresh base variable for a nonlinear reset (inexact), x_i := z_i for the others.
void entry_map(DomainCell& c, const NodeModel& target, const std::vector<LinExpr>& pre) {
  const std::size_t n = pre.size();
  c.pre = pre;
  std::vector<LinExpr> ranged_z;  // only when a variable is range-reset (else z is pre itself)
  const bool any_ranged =
      std::find(target.ranged.begin(), target.ranged.end(), true) != target.ranged.end();
  if (any_ranged) ranged_z = range_map(c, target, pre);
  const std::vector<LinExpr>& z = any_ranged ? ranged_z : pre;
  c.x.assign(n, LinExpr{});
  for (std::size_t i = 0; i < n; ++i) {
    if (target.reset[i]) {
      c.x[i] = substitute(*target.reset[i], z);
    } else if (target.reset_nonlinear[i]) {
      c.x[i] = lin_var(static_cast<std::size_t>(c.add_base(std::nullopt)));
      c.exact = false;
    } else {
      c.x[i] = z[i];
    }
  }
}

// A fresh pre-state: one base variable per program variable, within the declared ranges.
std::vector<LinExpr> fresh_state(DomainCell& c, const ProgramModel& model) {
  const bool first = c.num_base == 0;  // then z_i = w_i: the ranges need no substitution
  std::vector<LinExpr> z;
  z.reserve(static_cast<std::size_t>(model.num_vars));
  for (int i = 0; i < model.num_vars; ++i)
    z.push_back(lin_var(static_cast<std::size_t>(c.add_base({}))));
  if (first)
    c.constraints.insert(c.constraints.end(), model.ranges.begin(), model.ranges.end());
  else
    add_atoms(c.constraints, model.ranges, z);
  return z;
}

// The inputs of `node` bound as fresh base variables after the state map `x`: x itself when the
// node has no inputs, else x and the inputs in `storage`.
const std::vector<LinExpr>& with_inputs(DomainCell& cell, const std::vector<LinExpr>& x,
                                        const ir::Node& node, std::vector<LinExpr>& storage) {
  if (node.inputs.empty()) return x;
  storage = x;
  for (const ir::Input& in : node.inputs)
    storage.push_back(lin_var(static_cast<std::size_t>(cell.add_base(in.range))));
  return storage;
}

// The initial node's entry cells: the VERIFY INIT box within the ranges, through the entry
// resets; kept before the invariant in nm.initial. A variable without an INIT range starts
// anywhere in its range; if the invariant reads such a variable, the run is assumed to start
// inside it (after the resets: a run is inside it once entered).
void initial_entry(const ir::Program& program, ProgramModel& model, std::size_t k,
                   const ModelOptions& options, std::vector<DomainCell>& entry) {
  NodeModel& nm = model.nodes[k];
  DomainCell c;
  const std::vector<LinExpr> z = fresh_state(c, model);
  if (program.verify)
    for (const ir::InitRange& init : program.verify->init) {
      if (init.var < 0 || init.var >= model.num_vars) continue;
      const auto v = static_cast<std::size_t>(init.var);
      LinExpr lo = z[v] * Rational(-1);  // lo - z <= 0
      lo.constant += to_rational(init.range.lo);
      LinExpr hi = z[v];  // z - hi <= 0
      hi.constant -= to_rational(init.range.hi);
      c.constraints.push_back({std::move(lo), Rel::Le});
      c.constraints.push_back({std::move(hi), Rel::Le});
    }
  const bool covered = node_invariant_covered(program, static_cast<int>(k), model.init_covered);
  if (!program.nodes[k].entry_ranges.empty()) {
    nm.pre_entry.push_back(c);
    nm.pre_entry.back().x = z;
  }
  entry_map(c, nm, z);
  nm.initial.push_back(c);
  prune(nm.initial);
  if (covered) {
    entry.push_back(std::move(c));
    return;
  }
  nm.initial_assumed = true;
  c.assumed_invariant = true;
  const ir::Node& init_node = program.nodes[k];
  std::vector<DomainCell> start;
  start.push_back(std::move(c));
  for (DomainCell& d : multiply(
           std::move(start), nm.invariant,
           [&](DomainCell&cell, std::vector<LinExpr>&storage) -> const std::vector<LinExpr>& {
             return with_inputs(cell, cell.x, init_node, storage);
           },
           options.max_domain_cells))
    entry.push_back(std::move(d));
}

// The transitions into each node, as (source node, transition index), in the order of the
// sources and of their transitions (one pass over the program, not one per target node).
using Incoming = std::vector<std::vector<std::pair<std::size_t, std::size_t>>>;
Incoming incoming_transitions(const ir::Program& program, const ProgramModel& model) {
  Incoming in(program.nodes.size());
  for (std::size_t m = 0; m < program.nodes.size(); ++m)
    for (std::size_t t = 0; t < program.nodes[m].transitions.size(); ++t) {
      const ir::Transition& tr = program.nodes[m].transitions[t];
      if (tr.target < 0 || tr.target >= static_cast<int>(program.nodes.size()) || tr.event < 0 ||
          tr.event >= static_cast<int>(model.nodes[m].events.size()))
        continue;
      in[static_cast<std::size_t>(tr.target)].emplace_back(m, t);
    }
  return in;
}

// The entry cells of node k from every transition M --e--> k: the states z in
// ranges ∩ Inv_M ∩ guard_e, through k's entry resets.
void transition_entries(const ir::Program& program, ProgramModel& model, std::size_t k,
                        const Incoming& incoming, const ModelOptions& options,
                        std::vector<DomainCell>& entry) {
  NodeModel& nm = model.nodes[k];
  const bool ranged = !program.nodes[k].entry_ranges.empty();
  for (const auto& [m, t] : incoming[k]) {
    const ir::Node& src = program.nodes[m];
    const NodeModel& sm = model.nodes[m];
    const ir::Transition& tr = src.transitions[t];
    {
      DomainCell c;
      c.source_node = static_cast<int>(m);
      c.source_event = tr.event;
      const std::vector<LinExpr> z = fresh_state(c, model);
      std::vector<DomainCell> cells;
      cells.push_back(std::move(c));
      auto bind_src = [&](DomainCell& d,
                          std::vector<LinExpr>& storage) -> const std::vector<LinExpr>& {
        return with_inputs(d, z, src, storage);
      };
      cells = multiply(std::move(cells), sm.invariant, bind_src, options.max_domain_cells);
      cells = multiply(std::move(cells), sm.events[static_cast<std::size_t>(tr.event)].guard,
                       bind_src, options.max_domain_cells);
      for (DomainCell& d : cells) {
        if (ranged) {
          nm.pre_entry.push_back(d);
          nm.pre_entry.back().x = z;
        }
        entry_map(d, nm, z);
        entry.push_back(std::move(d));
      }
    }
  }
}

// The domain of node k: the entry cells with every flowing variable freed, intersected with the
// ranges (for the values that changed) and the invariant.
std::vector<DomainCell> domain_of(const ir::Program& program, const NodeModel& nm,
                                  const ir::Node& node, const std::vector<DomainCell>& entry,
                                  const ModelOptions& options) {
  std::vector<DomainCell> domain;
  for (const DomainCell& e : entry) {
    DomainCell d = e;
    for (std::size_t v = 0; v < program.variables.size(); ++v) {
      // a variable that flows is free (within its range); one that kept its pre-state value
      // already carries the range on the pre-state: only new values get the range again
      const bool moved = nm.flowing[v] || nm.reset[v] || nm.reset_nonlinear[v] || nm.ranged[v];
      if (nm.flowing[v]) d.x[v] = lin_var(static_cast<std::size_t>(d.add_base({})));
      const auto& r = program.variables[v].range;
      if (!moved || !r) continue;
      LinExpr lo = d.x[v] * Rational(-1);
      lo.constant += to_rational(r->lo);
      LinExpr hi = d.x[v];
      hi.constant -= to_rational(r->hi);
      d.constraints.push_back({std::move(lo), Rel::Le});
      d.constraints.push_back({std::move(hi), Rel::Le});
    }
    domain.push_back(std::move(d));
  }
  domain = multiply(
      std::move(domain), nm.invariant,
      [&](DomainCell& d, std::vector<LinExpr>& storage) -> const std::vector<LinExpr>& {
        return with_inputs(d, d.x, node, storage);  // bind_space without copying x
      },
      options.max_domain_cells);
  prune(domain);
  return domain;
}

}  // namespace

ProgramModel build_model(const ir::Program& program, const ModelOptions& options) {
  ProgramModel model;
  model.program = &program;
  const int n = static_cast<int>(program.variables.size());
  model.num_vars = n;
  model.init_covered = init_covered(program);
  model.ranges = range_atoms(program);
  for (const ir::Node& node : program.nodes) model.nodes.push_back(node_model(node, n, options));
  const Incoming incoming = incoming_transitions(program, model);
  for (std::size_t k = 0; k < program.nodes.size(); ++k) {
    std::vector<DomainCell> entry;
    if (static_cast<int>(k) == program.initial_node)
      initial_entry(program, model, k, options, entry);
    transition_entries(program, model, k, incoming, options, entry);
    prune(entry);
    NodeModel& nm = model.nodes[k];
    nm.entered = !entry.empty();
    nm.domain = domain_of(program, nm, program.nodes[k], entry, options);
    nm.entry = std::move(entry);
    prune(nm.pre_entry);
  }
  return model;
}

}  // namespace mmca::analysis
