// The questions of the guard pass over a node's sets: exact LPs over the product of the DNFs'
// cells, the nonlinear procedures beyond them, and the helpers that turn answers into findings.
#include <algorithm>
#include <cmath>
#include <limits>

#include "guards_internal.hpp"
#include "mmca/analysis/nonlinear.hpp"

namespace mmca::analysis::guard_detail {

BoundDnf bind_dnf(const Dnf& dnf, std::span<const LinExpr> map) {
  BoundDnf out(dnf.cells.size());
  for (std::size_t k = 0; k < dnf.cells.size(); ++k) add_atoms(out[k], dnf.cells[k], map);
  return out;
}

void mark_used(const Expr& e, std::vector<bool>& used_x, std::vector<bool>& used_u) {
  if (e.op == ir::Op::Var && e.index >= 0 && e.index < static_cast<int>(used_x.size()))
    used_x[static_cast<std::size_t>(e.index)] = true;
  if (e.op == ir::Op::Input && e.index >= 0 && e.index < static_cast<int>(used_u.size()))
    used_u[static_cast<std::size_t>(e.index)] = true;
  for (const Expr& a : e.args) mark_used(a, used_x, used_u);
}

// "x + 2*y" (rationals exact) for messages.
std::string lin_text(const LinExpr& e, const ir::Program& program) {
  std::string s;
  for (const LinTerm& t : e.terms()) {
    if (t.var >= program.variables.size()) break;
    const std::size_t i = t.var;
    const Rational& c = t.c;
    if (!s.empty())
      s += c > 0 ? " + " : " - ";
    else if (c < 0)
      s += "-";
    const Rational a = abs(c);
    if (a != 1) s += to_string(a) + "*";
    s += program.variables[i].name;
  }
  return s.empty() ? "0" : s;
}

bool predicate_holds(const Expr& p, std::span<const double> x, std::span<const double> u) {
  return ir::CompiledExpr(p).holds(ir::EvalPoint{x, u, -1});
}

namespace {

// Membership of a double point (only the coordinates `fixed` are pinned) in a cell: an exact LP.
std::optional<std::vector<Rational>> member(const DomainCell& cell, const ir::Node& node,
                                            std::span<const std::optional<double>> fixed) {
  DomainCell c = cell;
  const std::vector<LinExpr> map = c.bind_space(node);
  for (std::size_t i = 0; i < fixed.size() && i < map.size(); ++i) {
    if (!fixed[i]) continue;
    LinExpr e = map[i];
    e.constant -= to_rational(*fixed[i]);
    c.constraints.push_back({std::move(e), Rel::Eq});
  }
  FeasibleResult r = find_point(c.num_base, c.constraints);
  if (!r.feasible) return std::nullopt;
  return r.point;
}

// The bounding box of a union of cells over the node's space (x, then the node's inputs), or
// nullopt when a used coordinate is unbounded.
std::optional<std::vector<ir::Interval>> bounding_box(const NodeView& v,
                                                      std::span<const DomainCell> cells,
                                                      const std::vector<bool>& used) {
  const int n = v.model.num_vars;
  const int m = static_cast<int>(v.node.inputs.size());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<ir::Interval> box(static_cast<std::size_t>(n + m), ir::Interval{inf, -inf});
  for (const DomainCell& cell : cells) {
    DomainCell c = cell;
    const std::vector<LinExpr> map = c.bind_space(v.node);
    for (int i = 0; i < n + m; ++i) {
      if (!used[static_cast<std::size_t>(i)]) continue;
      ir::Interval& b = box[static_cast<std::size_t>(i)];
      const MaxResult hi = maximize(c.num_base, c.constraints, map[static_cast<std::size_t>(i)]);
      const MaxResult lo = maximize(c.num_base, c.constraints, -map[static_cast<std::size_t>(i)]);
      if (hi.status == MaxResult::Status::Infeasible) break;  // an empty cell adds nothing
      if (hi.status == MaxResult::Status::Unbounded || lo.status == MaxResult::Status::Unbounded)
        return std::nullopt;
      // outward: the nearest doubles below/above the exact bounds
      double h = to_double(hi.value), l = to_double(Rational(-lo.value));
      if (to_rational(h) < hi.value) h = std::nextafter(h, inf);
      if (to_rational(l) > -lo.value) l = std::nextafter(l, -inf);
      b.lo = std::min(b.lo, l);
      b.hi = std::max(b.hi, h);
    }
  }
  return box;
}

}  // namespace

namespace {

// The cell `ci` of `cells` with the node's inputs bound, and its map (x, then the inputs): the
// cache's when `cells` is the node's domain, else bound here into `tmp`.
struct BoundCell {
  DomainCell tmp;
  std::vector<LinExpr> tmp_map;
  const DomainCell* cell = nullptr;
  const std::vector<LinExpr>* map = nullptr;
};
void bind_cell(const NodeView& v, DomainCache* cache, const DomainCell& cell, std::size_t ci,
               BoundCell& out) {
  if (cache) {
    out.cell = &cache->cell(ci);
    out.map = &cache->map(ci);
    return;
  }
  out.cell = &cell;
  if (v.node.inputs.empty()) {
    out.tmp_map = cell.x;
  } else {
    out.tmp = cell;
    out.tmp_map = out.tmp.bind_space(v.node);
    out.cell = &out.tmp;
  }
  out.map = &out.tmp_map;
}

// The exact answer at a point r of the linear system of `cell` (a witness when the data were
// linear and exact, or when evaluating the predicates confirms it); nullopt: the point does not
// settle the question (a nonlinear atom fails there).
std::optional<Answer> answer_at(const NodeView& v, const DomainCell& cell,
                                const std::vector<LinExpr>& map, FeasibleResult& r, bool linear,
                                Preds checks) {
  Answer a;
  a.cell = &cell;
  a.w = r.point;
  const int n = v.model.num_vars;
  const std::size_t nx = std::min(map.size(), static_cast<std::size_t>(n));
  a.xq.reserve(nx);
  a.x.reserve(nx);
  a.uq.reserve(map.size() - nx);
  a.u.reserve(map.size() - nx);
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Rational q = map[i].eval(r.point);
    (static_cast<int>(i) < n ? a.xq : a.uq).push_back(q);
    (static_cast<int>(i) < n ? a.x : a.u).push_back(to_double(q));
  }
  if (linear && cell.exact) {
    a.status = Status::Witness;
    a.exact = true;
    a.method = "exact LP";
    return a;
  }
  for (const Expr* p : checks)
    if (!predicate_holds(*p, a.x, a.u)) return std::nullopt;
  a.status = Status::Witness;
  a.method = "exact LP on the linear part, checked by evaluation";
  return a;
}

// The linear part: one exact LP per cell and per product of the DNFs' cells. A witness when one
// is found and confirmed; else Empty, with `need_nonlinear` set when an incomplete DNF or a
// nonlinear atom leaves the emptiness unproved.
Answer ask_linear(const NodeView& v, std::span<const DomainCell> cells,
                  std::span<const Dnf* const> dnfs, Preds checks, PointKind kind,
                  bool& need_nonlinear) {
  for (const Dnf* d : dnfs)
    if (!d->complete || d->cells.empty()) return Answer{};  // nothing to walk
  // the domain: bound once per node (the cache); other sets: bound here, once per cell
  DomainCache* cache =
      cells.data() == v.nm.domain.data() && cells.size() == v.nm.domain.size() ? v.cache : nullptr;
  // per question, reused across its cells
  std::vector<BoundDnf> local(dnfs.size());
  std::vector<const BoundDnf*> subs(dnfs.size());
  std::vector<std::span<const LinAtom>> parts(dnfs.size() + 1);
  std::vector<std::size_t> idx(dnfs.size(), 0);
  for (std::size_t ci = 0; ci < cells.size(); ++ci) {
    BoundCell b;
    bind_cell(v, cache, cells[ci], ci, b);
    for (std::size_t j = 0; j < dnfs.size(); ++j) {
      if (cache && cache->owns(dnfs[j])) {
        subs[j] = &cache->bound(dnfs[j], ci);
      } else {
        local[j] = bind_dnf(*dnfs[j], *b.map);
        subs[j] = &local[j];
      }
    }
    parts[0] = b.cell->constraints;
    // walk the product of the DNFs' cells (idx is all zeros again after a full walk)
    while (true) {
      bool linear = true;
      for (std::size_t j = 0; j < dnfs.size(); ++j) {
        linear &= dnfs[j]->cells[idx[j]].linear();
        parts[j + 1] = (*subs[j])[idx[j]];
      }
      FeasibleResult r = find_point(b.cell->num_base, parts, kind);
      if (r.feasible) {
        if (auto a = answer_at(v, cells[ci], *b.map, r, linear, checks)) return *a;
        need_nonlinear = true;
      }
      // next combination
      std::size_t j = 0;
      while (j < idx.size() && ++idx[j] == dnfs[j]->cells.size()) idx[j++] = 0;
      if (j == idx.size()) break;
    }
  }
  return Answer{};
}

// Nonlinear: the bounding box of the cells, then branch-and-prune and Ipopt.
Answer ask_nonlinear(const NodeView& v, std::span<const DomainCell> cells,
                     std::span<const Dnf* const> dnfs, Preds checks, bool domain_question) {
  Answer a;
  a.status = Status::Unknown;
  const int n = v.model.num_vars;
  const int m = static_cast<int>(v.node.inputs.size());
  std::vector<bool> used_x(static_cast<std::size_t>(n), false),
      used_u(static_cast<std::size_t>(m), false);
  for (const Expr* p : checks) mark_used(*p, used_x, used_u);
  std::vector<bool> used(used_x);
  used.insert(used.end(), used_u.begin(), used_u.end());
  const auto box = bounding_box(v, cells, used);
  if (!box) {
    a.method = "the domain is unbounded in a variable of the predicates";
    return a;
  }
  NonlinearQuery q;
  q.num_vars = n;
  q.num_inputs = m;
  q.box = *box;
  for (std::size_t i = 0; i < q.box.size(); ++i)
    if (!used[i] || q.box[i].lo > q.box[i].hi) q.box[i] = ir::Interval{0.0, 0.0};
  bool empty_box = false;
  for (std::size_t i = 0; i < q.box.size(); ++i)
    empty_box |= used[i] && (*box)[i].lo > (*box)[i].hi;
  if (empty_box) return Answer{};  // every cell is empty
  q.predicates.reserve(checks.size());
  for (const Expr* p : checks) q.predicates.push_back(*p);
  // Ipopt's cells: the first complete product of the DNFs (with the invariant's cells).
  {
    Dnf all{{Cell{}}, true};
    for (const Dnf* d : dnfs) all = conjoin(all, *d);
    if (domain_question) all = conjoin(all, v.nm.invariant);
    if (all.complete) q.cells = all.cells;
  }
  std::vector<Rational> base;
  const DomainCell* base_cell = nullptr;
  q.accept = [&](std::span<const double> x, std::span<const double> u) {
    std::vector<std::optional<double>> fixed;
    fixed.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      fixed.push_back(used_x[static_cast<std::size_t>(i)] ? std::optional<double>(x[i])
                                                          : std::nullopt);
    for (int j = 0; j < m; ++j)
      fixed.push_back(used_u[static_cast<std::size_t>(j)] ? std::optional<double>(u[j])
                                                          : std::nullopt);
    for (const DomainCell& c : cells)
      if (auto w = member(c, v.node, fixed)) {
        base = *w;
        base_cell = &c;
        return true;
      }
    return false;
  };
  const NonlinearResult r =
      solve_nonlinear(q, NonlinearOptions{v.options.max_boxes, v.options.ipopt_starts});
  a.method = r.method;
  if (r.status == NonlinearStatus::Empty) {
    a.status = Status::Empty;
    return a;
  }
  if (r.status == NonlinearStatus::Unknown) return a;
  // A witness: the used coordinates from the search, the others from the cell's base point.
  a.status = Status::Witness;
  a.cell = base_cell;
  a.w = base;
  DomainCell c = *base_cell;
  const std::vector<LinExpr> map = c.bind_space(v.node);
  for (int i = 0; i < n + m; ++i) {
    const bool is_x = i < n;
    const double val = used[static_cast<std::size_t>(i)]
                           ? r.point[static_cast<std::size_t>(i)]
                           : to_double(map[static_cast<std::size_t>(i)].eval(base));
    (is_x ? a.x : a.u).push_back(val);
  }
  return a;
}

}  // namespace

Answer ask(const NodeView& v, std::span<const DomainCell> cells, std::span<const Dnf* const> dnfs,
           Preds predicates, bool domain_question, PointKind kind) {
  bool need_nonlinear = false;
  std::vector<const Expr*> checks(predicates.begin(), predicates.end());
  if (domain_question && v.node.invariant) checks.push_back(&*v.node.invariant);
  for (const Dnf* d : dnfs)
    if (!d->complete) need_nonlinear = true;
  Answer a = ask_linear(v, cells, dnfs, checks, kind, need_nonlinear);
  if (a.status == Status::Witness || !need_nonlinear) return a;
  return ask_nonlinear(v, cells, dnfs, checks, domain_question);
}

// ---- reporting helpers ------------------------------------------------------------------------

std::vector<WitnessValue> witness_of(const NodeView& v, const Answer& a, bool with_inputs) {
  std::vector<WitnessValue> w;
  for (std::size_t i = 0; i < a.x.size(); ++i)
    w.push_back({v.program.variables[i].name, a.x[i],
                 a.exact && i < a.xq.size() ? to_string(a.xq[i]) : ""});
  if (with_inputs)
    for (std::size_t j = 0; j < a.u.size(); ++j)
      w.push_back(
          {v.node.inputs[j].name, a.u[j], a.exact && j < a.uq.size() ? to_string(a.uq[j]) : ""});
  return w;
}

// Only the coordinates that matter to the finding, for the message: the variables the
// expressions read (all of them when none).
std::string witness_text(const NodeView& v, const Answer& a, const std::vector<Expr>& about) {
  std::vector<bool> ux(a.x.size(), false), uu(a.u.size(), false);
  for (const Expr& e : about) mark_used(e, ux, uu);
  const bool none = std::none_of(ux.begin(), ux.end(), [](bool b) { return b; }) &&
                    std::none_of(uu.begin(), uu.end(), [](bool b) { return b; });
  std::string s;
  for (std::size_t i = 0; i < a.x.size(); ++i)
    if (none || ux[i]) {
      if (!s.empty()) s += ", ";
      s +=
          v.program.variables[i].name + " = " + format_quantity(a.x[i], v.program.variables[i].dim);
    }
  for (std::size_t j = 0; j < a.u.size(); ++j)
    if (uu[j]) {
      if (!s.empty()) s += ", ";
      s += v.node.inputs[j].name + " = " + format_quantity(a.u[j], v.node.inputs[j].dim);
    }
  return s;
}

ir::SourceLoc event_site(const NodeView& v, int event) {
  for (const ir::Transition& t : v.node.transitions)
    if (t.event == event) return t.loc;
  return v.node.name_loc.valid() ? v.node.name_loc : v.node.loc;
}

ir::SourceLoc node_site(const NodeView& v) {
  return v.node.name_loc.valid() ? v.node.name_loc : v.node.loc;
}

const std::string& event_name(const NodeView& v, int e) {
  return v.node.events[static_cast<std::size_t>(e)].name;
}

std::string guard_text(const NodeView& v, int e) {
  if (v.guard_texts.size() != v.node.events.size()) v.guard_texts.resize(v.node.events.size());
  std::optional<std::string>& text = v.guard_texts[static_cast<std::size_t>(e)];
  if (!text) {
    const auto& g = v.node.events[static_cast<std::size_t>(e)].guard;
    text = g ? ir::to_string(*g, v.names()) : "TRUE";
  }
  return *text;
}

}  // namespace mmca::analysis::guard_detail
