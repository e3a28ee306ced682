// Construction of the analysis model (see model.hpp for the sets and why they are sound).
#include "mmca/analysis/model.hpp"

#include <stdexcept>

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
// (called once per cell: it may append input base variables). Nonlinear atoms are dropped and
// mark the cell inexact; an incomplete DNF is dropped altogether (over-approximation).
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
      DomainCell n = k + 1 == dnf.cells.size() ? std::move(c) : c;
      const std::vector<LinExpr> map = map_for(n);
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

ProgramModel build_model(const ir::Program& program, const ModelOptions& options) {
  ProgramModel model;
  model.program = &program;
  const int n = static_cast<int>(program.variables.size());
  model.num_vars = n;
  model.init_covered = init_covered(program);
  for (int i = 0; i < n; ++i) {
    const auto& r = program.variables[static_cast<std::size_t>(i)].range;
    if (!r) continue;
    LinExpr lo = lin_const(to_rational(r->lo));
    lo.add_term(static_cast<std::size_t>(i), -1);
    LinExpr hi = lin_const(-to_rational(r->hi));
    hi.add_term(static_cast<std::size_t>(i), 1);
    model.ranges.push_back({std::move(lo), Rel::Le});
    model.ranges.push_back({std::move(hi), Rel::Le});
  }

  // Per node: the predicates in DNF, flows and resets in exact affine form.
  model.nodes.resize(program.nodes.size());
  for (std::size_t k = 0; k < program.nodes.size(); ++k) {
    const ir::Node& node = program.nodes[k];
    NodeModel& nm = model.nodes[k];
    nm.space = Space{n, static_cast<int>(node.inputs.size())};
    nm.has_invariant = node.invariant.has_value();
    const ir::Expr inv = node.invariant ? *node.invariant : ir::make_bool(true);
    nm.invariant = to_dnf(inv, nm.space, false, options.max_cells);
    nm.not_invariant = to_dnf(inv, nm.space, true, options.max_cells);
    nm.events.resize(node.events.size());
    for (std::size_t e = 0; e < node.events.size(); ++e) {
      EventModel& em = nm.events[e];
      em.guarded = node.events[e].guard.has_value();
      const ir::Expr g = em.guarded ? *node.events[e].guard : ir::make_bool(true);
      em.guard = to_dnf(g, nm.space, false, options.max_cells);
      em.not_guard = to_dnf(g, nm.space, true, options.max_cells);
    }
    for (std::size_t t = 0; t < node.transitions.size(); ++t) {
      const ir::Transition& tr = node.transitions[t];
      if (tr.event < 0 || tr.event >= static_cast<int>(nm.events.size())) continue;
      nm.events[static_cast<std::size_t>(tr.event)].transition = static_cast<int>(t);
      nm.events[static_cast<std::size_t>(tr.event)].target = tr.target;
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
  }

  // Entry sets.
  auto entry_map = [&](DomainCell& c, const NodeModel& target, const std::vector<LinExpr>& z) {
    c.pre = z;
    c.x.assign(static_cast<std::size_t>(n), LinExpr{});
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      if (target.reset[i]) {
        c.x[i] = substitute(*target.reset[i], z);
      } else if (target.reset_nonlinear[i]) {
        c.x[i] = lin_var(static_cast<std::size_t>(c.add_base(std::nullopt)));
        c.exact = false;
      } else {
        c.x[i] = z[i];
      }
    }
  };
  auto fresh_state = [&](DomainCell& c) {
    std::vector<LinExpr> z;
    for (int i = 0; i < n; ++i) z.push_back(lin_var(static_cast<std::size_t>(c.add_base({}))));
    add_atoms(c.constraints, model.ranges, z);
    return z;
  };

  for (std::size_t k = 0; k < program.nodes.size(); ++k) {
    NodeModel& nm = model.nodes[k];
    std::vector<DomainCell> entry;
    if (static_cast<int>(k) == program.initial_node) {
      DomainCell c;
      const std::vector<LinExpr> z = fresh_state(c);
      if (program.verify)
        for (const ir::InitRange& init : program.verify->init) {
          if (init.var < 0 || init.var >= n) continue;
          const auto v = static_cast<std::size_t>(init.var);
          LinExpr lo = z[v] * Rational(-1);  // lo - z <= 0
          lo.constant += to_rational(init.range.lo);
          LinExpr hi = z[v];  // z - hi <= 0
          hi.constant -= to_rational(init.range.hi);
          c.constraints.push_back({std::move(lo), Rel::Le});
          c.constraints.push_back({std::move(hi), Rel::Le});
        }
      // A variable without an INIT range starts anywhere in its range; the entry resets are
      // applied; if the initial node's invariant reads such a variable, the run is assumed to
      // start inside the invariant (after the resets: a run is inside it once entered).
      const bool covered = node_invariant_covered(program, static_cast<int>(k), model.init_covered);
      entry_map(c, nm, z);
      nm.initial.push_back(c);
      prune(nm.initial);
      if (covered) {
        entry.push_back(std::move(c));
      } else {
        nm.initial_assumed = true;
        c.assumed_invariant = true;
        const ir::Node& init_node = program.nodes[k];
        std::vector<DomainCell> start;
        start.push_back(std::move(c));
        for (DomainCell& d : multiply(
                 std::move(start), nm.invariant,
                 [&](DomainCell& cell) {
                   std::vector<LinExpr> map = cell.x;
                   for (const ir::Input& in : init_node.inputs)
                     map.push_back(lin_var(static_cast<std::size_t>(cell.add_base(in.range))));
                   return map;
                 },
                 options.max_domain_cells))
          entry.push_back(std::move(d));
      }
    }
    for (std::size_t m = 0; m < program.nodes.size(); ++m) {
      const ir::Node& src = program.nodes[m];
      const NodeModel& sm = model.nodes[m];
      for (const ir::Transition& tr : src.transitions) {
        if (tr.target != static_cast<int>(k) || tr.event < 0 ||
            tr.event >= static_cast<int>(sm.events.size()))
          continue;
        DomainCell c;
        c.source_node = static_cast<int>(m);
        c.source_event = tr.event;
        const std::vector<LinExpr> z = fresh_state(c);
        std::vector<DomainCell> cells;
        cells.push_back(std::move(c));
        auto bind_src = [&](DomainCell& d) {
          std::vector<LinExpr> map = z;
          for (const ir::Input& in : src.inputs)
            map.push_back(lin_var(static_cast<std::size_t>(d.add_base(in.range))));
          return map;
        };
        cells = multiply(std::move(cells), sm.invariant, bind_src, options.max_domain_cells);
        cells = multiply(std::move(cells), sm.events[static_cast<std::size_t>(tr.event)].guard,
                         bind_src, options.max_domain_cells);
        for (DomainCell& d : cells) {
          entry_map(d, nm, z);
          entry.push_back(std::move(d));
        }
      }
    }
    prune(entry);
    nm.entered = !entry.empty();

    // Domain: free the flowing variables, intersect with ranges and the invariant.
    std::vector<DomainCell> domain;
    for (const DomainCell& e : entry) {
      DomainCell d = e;
      for (int i = 0; i < n; ++i) {
        const auto v = static_cast<std::size_t>(i);
        // a variable that flows is free (within its range); one that kept its pre-state value
        // already carries the range on the pre-state: only new values get the range again
        const bool moved = nm.flowing[v] || nm.reset[v] || nm.reset_nonlinear[v];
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
    const ir::Node& node = program.nodes[k];
    domain = multiply(
        std::move(domain), nm.invariant, [&](DomainCell& d) { return d.bind_space(node); },
        options.max_domain_cells);
    prune(domain);
    nm.entry = std::move(entry);
    nm.domain = std::move(domain);
  }
  return model;
}

}  // namespace mmca::analysis
