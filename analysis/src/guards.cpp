// The guard-consistency pass (see guards.hpp for what is checked, model.hpp for the sets).
#include "mmca/analysis/guards.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "mmca/analysis/discrete.hpp"
#include "mmca/analysis/nonlinear.hpp"

namespace mmca::analysis {

namespace {

using ir::Expr;

// ---- questions over a node's sets ----------------------------------------------------------

enum class Status : std::uint8_t { Empty, Witness, Unknown };

struct Answer {
  Status status = Status::Empty;
  std::vector<double> x, u;      // the witness (SI)
  std::vector<Rational> xq, uq;  // exact, when it came from the exact LP
  bool exact = false;
  const DomainCell* cell = nullptr;  // the cell the witness lies in
  std::vector<Rational> w;           // its base point (exact)
  std::string method;
};

// A DNF's cells with their linear atoms bound into one domain cell: [dnf cell] -> atoms.
using BoundDnf = std::vector<std::vector<LinAtom>>;

BoundDnf bind_dnf(const Dnf& dnf, std::span<const LinExpr> map) {
  BoundDnf out(dnf.cells.size());
  for (std::size_t k = 0; k < dnf.cells.size(); ++k) add_atoms(out[k], dnf.cells[k], map);
  return out;
}

// The node's domain with its inputs bound (one base variable per input) and the node's own
// DNFs (guards, their negations, the invariant) bound into every cell: built once per node and
// shared by its checks, which ask about the same guards again and again.
class DomainCache {
 public:
  DomainCache(const ir::Node& node, const NodeModel& nm) : nm_(nm) {
    for (const DomainCell& c : nm.domain) {
      if (node.inputs.empty()) {
        cells_.push_back(&c);
        maps_.push_back(c.x);
      } else {
        bound_.push_back(c);
        maps_.push_back(bound_.back().bind_space(node));
      }
    }
    if (!node.inputs.empty())
      for (const DomainCell& c : bound_) cells_.push_back(&c);
  }
  std::size_t size() const { return cells_.size(); }
  const DomainCell& cell(std::size_t i) const { return *cells_[i]; }
  const std::vector<LinExpr>& map(std::size_t i) const { return maps_[i]; }
  /// Whether `dnf` is one of the node model's own (only those are cached: a caller's local DNF
  /// may reuse an address).
  bool owns(const Dnf* dnf) const {
    if (dnf == &nm_.invariant || dnf == &nm_.not_invariant) return true;
    for (const EventModel& em : nm_.events)
      if (dnf == &em.guard || dnf == &em.not_guard) return true;
    return false;
  }
  /// `dnf` (owned) bound into domain cell i.
  const BoundDnf& bound(const Dnf* dnf, std::size_t i) {
    auto& per_cell = subs_[dnf];
    if (per_cell.empty()) {
      per_cell.resize(size());
      for (std::size_t c = 0; c < size(); ++c) per_cell[c] = bind_dnf(*dnf, maps_[c]);
    }
    return per_cell[i];
  }

 private:
  const NodeModel& nm_;
  std::vector<DomainCell> bound_;  // copies, only when the node has inputs
  std::vector<const DomainCell*> cells_;
  std::vector<std::vector<LinExpr>> maps_;
  std::map<const Dnf*, std::vector<BoundDnf>> subs_;
};

struct NodeView {
  const ir::Program& program;
  const ProgramModel& model;
  const AnalysisOptions& options;
  int index;
  const ir::Node& node;
  const NodeModel& nm;
  DomainCache* cache = nullptr;                     // the node's domain, bound (set by the pass)
  ir::ExprNames node_names = program.names(index);  // looked up once: names() is not free
  const ir::ExprNames& names() const { return node_names; }
};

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
  for (const LinTerm& t : e.terms) {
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

// Is there a point of `cells` (x and the node's inputs) where a cell of each DNF holds (and,
// for a domain question, the node's invariant)? Exact for linear data; the nonlinear procedure
// otherwise. `predicates` are the DNFs' source expressions, evaluated to check a witness that
// did not come from an exact linear system.
Answer ask(const NodeView& v, std::span<const DomainCell> cells, std::span<const Dnf* const> dnfs,
           const std::vector<Expr>& predicates, bool domain_question, PointKind kind) {
  bool need_nonlinear = false;
  std::vector<Expr> checks = predicates;
  if (domain_question && v.node.invariant) checks.push_back(*v.node.invariant);
  for (const Dnf* d : dnfs)
    if (!d->complete) need_nonlinear = true;

  bool any_incomplete = false;
  for (const Dnf* d : dnfs) any_incomplete |= !d->complete || d->cells.empty();
  // the domain: bound once per node (the cache); other sets: bound here, once per cell
  DomainCache* cache =
      cells.data() == v.nm.domain.data() && cells.size() == v.nm.domain.size() ? v.cache : nullptr;
  for (std::size_t ci = 0; ci < cells.size(); ++ci) {
    if (any_incomplete) break;
    const DomainCell& cell = cells[ci];
    DomainCell tmp;
    const DomainCell* use = &cell;
    std::vector<LinExpr> local_map;
    if (cache) {
      use = &cache->cell(ci);
    } else if (v.node.inputs.empty()) {
      local_map = cell.x;
    } else {
      tmp = cell;
      local_map = tmp.bind_space(v.node);
      use = &tmp;
    }
    const std::vector<LinExpr>& map = cache ? cache->map(ci) : local_map;
    std::vector<BoundDnf> local(dnfs.size());
    std::vector<const BoundDnf*> subs(dnfs.size());
    for (std::size_t j = 0; j < dnfs.size(); ++j) {
      if (cache && cache->owns(dnfs[j])) {
        subs[j] = &cache->bound(dnfs[j], ci);
      } else {
        local[j] = bind_dnf(*dnfs[j], map);
        subs[j] = &local[j];
      }
    }
    std::vector<std::span<const LinAtom>> parts(dnfs.size() + 1);
    parts[0] = use->constraints;
    // walk the product of the DNFs' cells
    std::vector<std::size_t> idx(dnfs.size(), 0);
    while (true) {
      bool linear = true;
      for (std::size_t j = 0; j < dnfs.size(); ++j) {
        linear &= dnfs[j]->cells[idx[j]].linear();
        parts[j + 1] = (*subs[j])[idx[j]];
      }
      FeasibleResult r = find_point(use->num_base, parts, kind);
      if (r.feasible) {
        Answer a;
        a.cell = &cell;
        a.w = r.point;
        const int n = v.model.num_vars;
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
        bool ok = true;
        for (const Expr& p : checks) ok = ok && predicate_holds(p, a.x, a.u);
        if (ok) {
          a.status = Status::Witness;
          a.method = "exact LP on the linear part, checked by evaluation";
          return a;
        }
        need_nonlinear = true;
      }
      // next combination
      std::size_t j = 0;
      while (j < idx.size() && ++idx[j] == dnfs[j]->cells.size()) idx[j++] = 0;
      if (j == idx.size()) break;
    }
  }
  if (!need_nonlinear) return Answer{};

  // Nonlinear: the bounding box of the cells, then branch-and-prune and Ipopt.
  Answer a;
  a.status = Status::Unknown;
  const int n = v.model.num_vars;
  const int m = static_cast<int>(v.node.inputs.size());
  std::vector<bool> used_x(static_cast<std::size_t>(n), false),
      used_u(static_cast<std::size_t>(m), false);
  for (const Expr& p : checks) mark_used(p, used_x, used_u);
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
  q.predicates = checks;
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
  const auto& g = v.node.events[static_cast<std::size_t>(e)].guard;
  return g ? ir::to_string(*g, v.names()) : "TRUE";
}

class Reporter {
 public:
  Reporter(PassResult& out, const NodeView& v) : out_(out), v_(v) {}
  Finding& add(FindingKind kind, std::string message, ir::SourceLoc loc) {
    Finding f;
    f.kind = kind;
    f.severity = default_severity(kind);
    f.message = std::move(message);
    f.loc = loc;
    f.node = v_.node.name;
    f.pass = out_.pass;
    out_.findings.push_back(std::move(f));
    return out_.findings.back();
  }
  Finding& unknown(std::string check, std::string message, ir::SourceLoc loc,
                   const std::string& method) {
    Finding& f = add(FindingKind::Unknown,
                     check + " not decided in node '" + v_.node.name + "': " + message +
                         (method.empty() ? "" : " (" + method + ")"),
                     loc);
    f.check = std::move(check);
    return f;
  }
  void guard_note(Finding& f, int e) {
    const ir::Event& ev = v_.node.events[static_cast<std::size_t>(e)];
    f.notes.push_back(
        {"guard of '" + ev.name + "': " + guard_text(v_, e), ev.guard ? ev.guard->loc : ev.loc});
  }

 private:
  PassResult& out_;
  const NodeView& v_;
};

// ---- the checks -------------------------------------------------------------------------------

// dead_guard; returns per event whether the guard is live (true for unknown and sensor events).
std::vector<bool> check_dead(const NodeView& v, Reporter& rep) {
  std::vector<bool> live(v.node.events.size(), true);
  for (std::size_t e = 0; e < v.node.events.size(); ++e) {
    const EventModel& em = v.nm.events[e];
    if (!em.guarded) continue;
    const Dnf* dnfs[] = {&em.guard};
    const Answer a = ask(v, v.nm.domain, dnfs, {*v.node.events[e].guard}, true, PointKind::Any);
    const int ev = static_cast<int>(e);
    if (a.status == Status::Empty) {
      live[e] = false;
      Finding& f =
          rep.add(FindingKind::DeadGuard,
                  "guard of event '" + event_name(v, ev) + "' (" + guard_text(v, ev) +
                      ") never holds in node '" + v.node.name +
                      "' (within the declared ranges, the invariant and the states it "
                      "is entered in)" +
                      (a.method.empty() || a.method == "exact LP" ? "" : "; proved by " + a.method),
                  event_site(v, ev));
      f.events.push_back(event_name(v, ev));
      rep.guard_note(f, ev);
      if (v.node.invariant)
        f.notes.push_back(
            {"invariant: " + ir::to_string(*v.node.invariant, v.names()), v.node.invariant->loc});
    } else if (a.status == Status::Unknown) {
      Finding& f =
          rep.unknown("dead_guard", "whether the guard of '" + event_name(v, ev) + "' can hold",
                      event_site(v, ev), a.method);
      f.events.push_back(event_name(v, ev));
    }
  }
  return live;
}

// overlap (a note: the runtime takes the first enabled event in declaration order, language.md
// 5.6); returns per event whether its guard overlaps an earlier event's.
std::vector<bool> check_overlap(const NodeView& v, Reporter& rep, const std::vector<bool>& live) {
  const std::size_t ne = v.node.events.size();
  std::vector<bool> overlapped(ne, false);
  for (std::size_t e1 = 0; e1 < ne; ++e1)
    for (std::size_t e2 = e1 + 1; e2 < ne; ++e2) {
      const EventModel& a1 = v.nm.events[e1];
      const EventModel& a2 = v.nm.events[e2];
      if (!a1.guarded || !a2.guarded || !live[e1] || !live[e2]) continue;
      const Expr& g1 = *v.node.events[e1].guard;
      const Expr& g2 = *v.node.events[e2].guard;
      const Dnf* dnfs[] = {&a1.guard, &a2.guard};
      const Answer a = ask(v, v.nm.domain, dnfs, {g1, g2}, true, PointKind::Central);
      const int i1 = static_cast<int>(e1), i2 = static_cast<int>(e2);
      if (a.status == Status::Witness) {
        overlapped[e2] = true;
        // The witness is checked by evaluating both guards at the reported (double) point.
        const bool b1 = predicate_holds(g1, a.x, a.u), b2 = predicate_holds(g2, a.x, a.u);
        std::string message = "guards of events '" + event_name(v, i1) + "' and '" +
                              event_name(v, i2) + "' overlap in node '" + v.node.name +
                              "': both hold at " + witness_text(v, a, {g1, g2}) + "; '" +
                              event_name(v, i1) + "' is taken there (declared first)";
        if (!(b1 && b2))
          message +=
              "; the exact rational witness is in the JSON output (rounded to double, "
              "a guard evaluates false)";
        Finding& f = rep.add(FindingKind::Overlap, message, event_site(v, i1));
        f.events = {event_name(v, i1), event_name(v, i2)};
        f.witness = witness_of(v, a, !a.u.empty());
        rep.guard_note(f, i1);
        rep.guard_note(f, i2);
      } else if (a.status == Status::Unknown) {
        overlapped[e2] = true;
        Finding& f = rep.unknown("overlap",
                                 "whether the guards of '" + event_name(v, i1) + "' and '" +
                                     event_name(v, i2) + "' overlap",
                                 event_site(v, i1), a.method);
        f.events = {event_name(v, i1), event_name(v, i2)};
      }
    }
  return overlapped;
}

// shadowed: an event whose guard overlaps an earlier one's is taken only where no earlier
// guard holds (g_j AND NOT g_1 ... AND NOT g_(j-1)); where that is empty it is never taken.
// Clears `live` for such an event.
void check_shadowed(const NodeView& v, Reporter& rep, std::vector<bool>& live,
                    const std::vector<bool>& overlapped) {
  for (std::size_t e = 0; e < v.node.events.size(); ++e) {
    if (!overlapped[e] || !live[e]) continue;
    std::vector<const Dnf*> dnfs{&v.nm.events[e].guard};
    std::vector<Expr> checks{*v.node.events[e].guard};
    std::vector<int> earlier;
    for (std::size_t k = 0; k < e; ++k) {
      if (!v.nm.events[k].guarded || !live[k]) continue;
      dnfs.push_back(&v.nm.events[k].not_guard);
      checks.push_back(ir::make_op(ir::Op::Not, {*v.node.events[k].guard}, v.node.events[k].loc));
      earlier.push_back(static_cast<int>(k));
    }
    const Answer a = ask(v, v.nm.domain, dnfs, checks, true, PointKind::Any);
    const int ev = static_cast<int>(e);
    if (a.status == Status::Empty) {
      live[e] = false;
      std::string names;
      for (int k : earlier) names += (names.empty() ? "'" : ", '") + event_name(v, k) + "'";
      Finding& f =
          rep.add(FindingKind::Shadowed,
                  "event '" + event_name(v, ev) + "' is never taken in node '" + v.node.name +
                      "': wherever its guard (" + guard_text(v, ev) + ") holds, the guard of " +
                      names + ", declared earlier, holds too (the first enabled event is taken)",
                  event_site(v, ev));
      f.events.push_back(event_name(v, ev));
      rep.guard_note(f, ev);
      for (int k : earlier) rep.guard_note(f, k);
    } else if (a.status == Status::Unknown) {
      Finding& f = rep.unknown("shadowed",
                               "whether event '" + event_name(v, ev) +
                                   "' is taken anywhere outside the earlier events' guards",
                               event_site(v, ev), a.method);
      f.events.push_back(event_name(v, ev));
    }
  }
}

// The initial node whose invariant reads a variable without VERIFY INIT: its entry set from the
// initial set is assumed inside the invariant, and that assumption must not hide a violation.
// Every initial state (after the entry resets) violates the invariant when the assumed set is
// empty; otherwise a violated atom of a conjunctive invariant that reads only variables with an
// INIT range (after the resets) is violated whatever the others start at. Returns whether an
// error or unknown was reported.
bool check_initial_assumed(const NodeView& v, Reporter& rep) {
  if (!v.nm.initial_assumed || v.nm.initial.empty() || !v.node.invariant) return false;
  const Expr not_inv = ir::make_op(ir::Op::Not, {*v.node.invariant}, v.node.invariant->loc);
  const ir::SourceLoc site = v.program.verify && !v.program.verify->init.empty()
                                 ? v.program.verify->init[0].loc
                                 : v.program.initial_loc;
  const std::string inv_text = ir::to_string(*v.node.invariant, v.names());
  const bool any_entry = std::any_of(v.nm.entry.begin(), v.nm.entry.end(),
                                     [](const DomainCell& c) { return c.source_node < 0; });
  Dnf negated{{}, true};  // the negation of the assumption-free atoms
  std::string how;
  if (!any_entry) {
    negated = v.nm.not_invariant;
    how = "every state in which node '" + v.node.name +
          "' can be entered from the VERIFY initial set (after its entry resets) violates its "
          "invariant (" +
          inv_text + "), e.g. ";
  } else if (v.nm.invariant.complete && v.nm.invariant.cells.size() == 1) {
    DomainCell c = v.nm.initial.front();
    const std::vector<LinExpr> map = c.bind_space(v.node);
    const int n = v.model.num_vars;
    for (const Atom& atom : v.nm.invariant.cells[0].atoms) {
      if (!atom.lin) continue;
      const LinExpr e = substitute(*atom.lin, map);
      bool free_of_assumption = true;
      for (const LinTerm& t : e.terms)
        if (static_cast<int>(t.var) >= n || !v.model.init_covered[t.var])
          free_of_assumption = false;
      if (!free_of_assumption) continue;
      // NOT (f <= 0) is -f < 0, NOT (f < 0) is -f <= 0, NOT (f == 0) is f < 0 or -f < 0
      const LinExpr minus = *atom.lin * Rational(-1);
      auto cell_of = [&](const LinExpr& f, Rel rel) {
        Cell cell;
        cell.atoms.push_back(Atom{rel, f, {}});
        return cell;
      };
      if (atom.rel == Rel::Eq) negated.cells.push_back(cell_of(*atom.lin, Rel::Lt));
      negated.cells.push_back(cell_of(minus, atom.rel == Rel::Lt ? Rel::Le : Rel::Lt));
    }
    if (negated.cells.empty()) return false;
    how = "node '" + v.node.name +
          "' can be entered from the VERIFY initial set in a state that violates its invariant (" +
          inv_text + "), whatever the variables without INIT start at: ";
  } else {
    return false;  // a union of pieces: the assumption stands (analysis.md)
  }
  const Dnf* dnfs[] = {&negated};
  const Answer a = ask(v, v.nm.initial, dnfs, {not_inv}, false, PointKind::Any);
  if (a.status == Status::Witness) {
    Finding& f =
        rep.add(FindingKind::EntryInvariant, how + witness_text(v, a, {*v.node.invariant}), site);
    f.witness = witness_of(v, a, false);
    f.notes.push_back({"invariant of '" + v.node.name + "'", v.node.invariant->loc});
    for (const ir::Reset& r : v.node.entry)
      f.notes.push_back({"entry reset " +
                             v.program.variables[static_cast<std::size_t>(r.var)].name + " = " +
                             ir::to_string(r.value, v.names()),
                         r.loc});
    return true;
  }
  if (a.status == Status::Unknown || !any_entry) {
    rep.unknown("entry_invariant",
                "whether the states entered from the VERIFY initial set satisfy the invariant",
                site, a.method);
    return true;
  }
  return false;
}

// entry_invariant; returns whether a violation (or an undecided one) was reported.
bool check_entry(const NodeView& v, Reporter& rep) {
  if (!v.node.invariant) return false;
  bool flagged = check_initial_assumed(v, rep);
  const Expr not_inv = ir::make_op(ir::Op::Not, {*v.node.invariant}, v.node.invariant->loc);
  // one question per source (INIT or a transition): group the entry cells
  std::set<std::pair<int, int>> done;
  for (const DomainCell& cell : v.nm.entry) {
    const std::pair<int, int> source{cell.source_node, cell.source_event};
    if (cell.assumed_invariant) continue;  // the initial set was assumed inside the invariant
    if (done.count(source)) continue;
    done.insert(source);
    std::vector<DomainCell> group;
    for (const DomainCell& c : v.nm.entry)
      if (c.source_node == source.first && c.source_event == source.second) group.push_back(c);
    const Dnf* dnfs[] = {&v.nm.not_invariant};
    const Answer a = ask(v, group, dnfs, {not_inv}, false, PointKind::Any);
    std::string from;
    ir::SourceLoc site;
    if (source.first < 0) {
      from = "from the VERIFY initial set";
      site = v.program.verify && !v.program.verify->init.empty() ? v.program.verify->init[0].loc
                                                                 : v.program.initial_loc;
    } else {
      const ir::Node& src = v.program.nodes[static_cast<std::size_t>(source.first)];
      const std::string& ev = src.events[static_cast<std::size_t>(source.second)].name;
      from = "from '" + src.name + "' by '" + ev + "'";
      site = src.name_loc;
      for (const ir::Transition& t : src.transitions)
        if (t.event == source.second && t.target == v.index) site = t.loc;
    }
    if (a.status == Status::Witness) {
      std::string message = "node '" + v.node.name + "' can be entered " + from +
                            " in a state that violates its invariant (" +
                            ir::to_string(*v.node.invariant, v.names()) +
                            "): " + witness_text(v, a, {*v.node.invariant});
      Finding& f = rep.add(FindingKind::EntryInvariant, message, site);
      f.witness = witness_of(v, a, false);
      if (source.second >= 0)
        f.events.push_back(v.program.nodes[static_cast<std::size_t>(source.first)]
                               .events[static_cast<std::size_t>(source.second)]
                               .name);
      // the pre-state of the jump, for the JSON evidence
      if (a.cell && a.exact)
        for (std::size_t i = 0; i < a.cell->pre.size(); ++i) {
          const Rational q = a.cell->pre[i].eval(a.w);
          f.witness.push_back({"pre." + v.program.variables[i].name, to_double(q), to_string(q)});
        }
      f.notes.push_back({"invariant of '" + v.node.name + "'", v.node.invariant->loc});
      for (const ir::Reset& r : v.node.entry)
        f.notes.push_back({"entry reset " +
                               v.program.variables[static_cast<std::size_t>(r.var)].name + " = " +
                               ir::to_string(r.value, v.names()),
                           r.loc});
      flagged = true;
    } else if (a.status == Status::Unknown) {
      rep.unknown("entry_invariant",
                  "whether the states entered " + from + " satisfy the invariant", site, a.method);
      flagged = true;
    }
  }
  return flagged;
}

// Lie derivative of a linear atom h along the node's flow, over the node's space.
std::optional<LinExpr> lie_derivative(const NodeView& v, const LinExpr& h) {
  LinExpr d;
  for (int i = 0; i < v.model.num_vars; ++i) {
    const Rational& a = h.at(static_cast<std::size_t>(i));
    if (a == 0) continue;
    const auto& f = v.nm.flow[static_cast<std::size_t>(i)];
    if (!f) return std::nullopt;
    d += *f * a;
  }
  return d;
}

// blocking; returns whether a blocking point (or an undecided check) was reported.
bool check_blocking(const NodeView& v, Reporter& rep) {
  if (!v.node.invariant) return false;
  const ir::SourceLoc site = node_site(v);
  const Dnf& inv = v.nm.invariant;
  if (!inv.linear()) {
    rep.unknown("blocking", "the invariant is not linear", v.node.invariant->loc, "");
    return true;
  }
  if (inv.cells.size() != 1) {
    if (inv.cells.empty()) return false;  // FALSE: the node has no domain
    rep.unknown("blocking",
                "the invariant is a union of " + std::to_string(inv.cells.size()) +
                    " linear pieces (only a single convex piece is decided)",
                v.node.invariant->loc, "");
    return true;
  }
  // Guards that take the automaton out: the modeled events with a TRANSITION (a sensor event is
  // not relied on; an unmapped event is ignored and the node stays). By priority (language.md
  // 5.6) a mapped event is not taken where an earlier unmapped one holds: its exit is
  // g AND NOT (earlier unmapped guards), and the point blocks where every exit fails.
  std::vector<Dnf> exits;
  Dnf earlier_unmapped{{}, true};  // FALSE
  for (const EventModel& em : v.nm.events) {
    if (!em.guarded) continue;
    if (em.transition < 0) {
      earlier_unmapped = disjoin(earlier_unmapped, em.guard);
      continue;
    }
    exits.push_back(disjoin(em.not_guard, earlier_unmapped));
    if (!exits.back().linear()) {
      rep.unknown("blocking", "a guard is not linear", site, "");
      return true;
    }
  }
  std::vector<const Dnf*> negated;
  for (const Dnf& d : exits) negated.push_back(&d);
  bool reported = false;
  // the exits bound into each domain cell, once (lazily: most faces are empty in most cells)
  DomainCache& cache = *v.cache;
  std::vector<std::vector<BoundDnf>> exit_subs(cache.size());
  for (const Atom& atom : inv.cells[0].atoms) {
    const LinExpr& h = *atom.lin;
    bool on_state = false;
    for (int i = 0; i < v.model.num_vars; ++i) on_state |= h.at(static_cast<std::size_t>(i)) != 0;
    if (!on_state) continue;
    // Eq: the invariant is a hyperplane; leaving it in either direction blocks.
    std::vector<int> directions =
        atom.rel == Rel::Eq ? std::vector<int>{1, -1} : std::vector<int>{1};
    for (int sign : directions) {
      const LinExpr hs = h * Rational(sign);
      const auto lie = lie_derivative(v, hs);
      if (!lie) {
        rep.unknown("blocking",
                    "the flow is not affine in the variables of '" +
                        ir::to_string(*v.node.invariant, v.names()) + "'",
                    v.node.invariant->loc, "");
        return true;
      }
      bool found = false;
      for (std::size_t ci = 0; ci < cache.size() && !found; ++ci) {
        const DomainCell& cell = v.nm.domain[ci];
        const DomainCell& bound = cache.cell(ci);
        const std::vector<LinExpr>& map = cache.map(ci);
        std::vector<LinAtom> face{{substitute(h, map), Rel::Eq},       // on the face
                                  {-substitute(*lie, map), Rel::Lt}};  // flow outward
        std::vector<std::span<const LinAtom>> parts{bound.constraints, face};
        if (!find_point(bound.num_base, parts).feasible) continue;
        // depth-first over one cell of each negated guard
        std::vector<BoundDnf>& subs = exit_subs[ci];
        if (subs.empty())
          for (const Dnf* d : negated) subs.push_back(bind_dnf(*d, map));
        std::function<bool(std::size_t)> dfs = [&](std::size_t k) -> bool {
          if (k == negated.size()) return true;
          for (const std::vector<LinAtom>& chosen : subs[k]) {
            parts.push_back(chosen);
            if (find_point(bound.num_base, parts).feasible && dfs(k + 1)) return true;
            parts.pop_back();
          }
          return false;
        };
        if (!dfs(0)) continue;
        DomainCell c = bound;
        for (std::size_t k = 2; k < parts.size(); ++k)
          c.constraints.insert(c.constraints.end(), parts[k].begin(), parts[k].end());
        c.constraints.insert(c.constraints.end(), face.begin(), face.end());
        const FeasibleResult p = find_point(c.num_base, c.constraints, PointKind::Central);
        Answer a;
        a.exact = cell.exact;
        for (std::size_t i = 0; i < map.size(); ++i) {
          const Rational q = map[i].eval(p.point);
          (static_cast<int>(i) < v.model.num_vars ? a.xq : a.uq).push_back(q);
          (static_cast<int>(i) < v.model.num_vars ? a.x : a.u).push_back(to_double(q));
        }
        std::string flow_text;
        for (const ir::Flow& fl : v.node.flows)
          if (h.at(static_cast<std::size_t>(fl.var)) != 0)
            flow_text += (flow_text.empty() ? "" : ", ") +
                         v.program.variables[static_cast<std::size_t>(fl.var)].name +
                         "' = " + ir::to_string(fl.rhs, v.names());
        std::string message =
            "node '" + v.node.name + "' can block: at " + witness_text(v, a, {*v.node.invariant}) +
            " on the boundary of its invariant (" + ir::to_string(*v.node.invariant, v.names()) +
            ") the flow (" + flow_text + ") points outward and no guard holds";
        Finding& f = rep.add(FindingKind::Blocking, message, site);
        f.witness = witness_of(v, a, !a.u.empty());
        f.notes.push_back({"invariant", v.node.invariant->loc});
        for (std::size_t e = 0; e < v.node.events.size(); ++e)
          if (v.nm.events[e].guarded) rep.guard_note(f, static_cast<int>(e));
        found = true;
        reported = true;
      }
    }
  }
  return reported;
}

// The extent of a cell along d when every atom's state part is parallel to d (and no atom reads
// an input): a.x = lambda d.x, so each atom bounds d.x on one side (both for ==).
struct Extent {
  bool known = false, empty = false;
  std::optional<Rational> lo, hi;
};
Extent parallel_extent(const Cell& cell, const std::vector<Rational>& d, int n) {
  Extent e;
  std::size_t k = 0;
  while (k < d.size() && d[k] == 0) ++k;
  if (k == d.size()) return e;
  for (const Atom& atom : cell.atoms) {
    const LinExpr& a = *atom.lin;
    if (a.width() > static_cast<std::size_t>(n)) return e;  // reads an input
    const Rational lambda = a.at(k) / d[k];
    for (int i = 0; i < n; ++i)
      if (a.at(static_cast<std::size_t>(i)) != lambda * d[static_cast<std::size_t>(i)]) return e;
    if (lambda == 0) {  // a constant atom
      const Rational& c = a.constant;
      const bool ok = atom.rel == Rel::Le ? c <= 0 : atom.rel == Rel::Lt ? c < 0 : c == 0;
      if (!ok) e.empty = true;
      continue;
    }
    // lambda * (d.x) + c rel 0  =>  d.x rel -c / lambda, flipped for lambda < 0
    const Rational v = -a.constant / lambda;
    if (atom.rel == Rel::Eq || lambda > 0)
      if (!e.hi || v < *e.hi) e.hi = v;
    if (atom.rel == Rel::Eq || lambda < 0)
      if (!e.lo || v > *e.lo) e.lo = v;
  }
  if (e.lo && e.hi && *e.lo > *e.hi) e.empty = true;
  e.known = true;
  return e;
}

// sample_skip. The guard's cells are grouped into connected pieces (abs(x - c) <= w splits into
// two half-bands that touch: one band). For each piece and each constraint normal d of its
// cells: width = sup d.x - inf d.x over the piece alone (an unbounded side: not a band), speed =
// sup |d . f(x, u)| over the piece ∩ the node's domain, inputs in their ranges. The guard can be
// stepped over when speed * period > width (exact rationals).
void check_sample_skip(const NodeView& v, Reporter& rep, const std::vector<bool>& live,
                       double rate_hz) {
  if (!(rate_hz > 0)) return;
  if (std::none_of(v.nm.flowing.begin(), v.nm.flowing.end(), [](bool b) { return b; }))
    return;  // nothing moves in this node: nothing can be stepped over
  const Rational period = Rational(1) / to_rational(rate_hz);
  const int n = v.model.num_vars;
  DomainCache& cache = *v.cache;  // the node's domain cells with the inputs bound
  for (std::size_t e = 0; e < v.node.events.size(); ++e) {
    const EventModel& em = v.nm.events[e];
    if (!em.guarded || !live[e]) continue;
    const int ev = static_cast<int>(e);
    if (!em.guard.linear()) {
      Finding& f =
          rep.unknown("sample_skip", "the guard of '" + event_name(v, ev) + "' is not linear",
                      event_site(v, ev), "");
      f.events.push_back(event_name(v, ev));
      continue;
    }
    // each cell of the guard alone over (x, u), inputs within their ranges
    std::vector<DomainCell> regions;
    std::vector<std::vector<LinExpr>> region_maps;
    for (const Cell& gc : em.guard.cells) {
      DomainCell region;
      for (int i = 0; i < n; ++i)
        region.x.push_back(lin_var(static_cast<std::size_t>(region.add_base({}))));
      region_maps.push_back(region.bind_space(v.node));
      add_atoms(region.constraints, gc, region_maps.back());
      regions.push_back(std::move(region));
    }
    // connected pieces: union-find over pairs of cells whose closures meet
    const std::size_t nc = regions.size();
    std::vector<std::size_t> parent(nc);
    for (std::size_t i = 0; i < nc; ++i) parent[i] = i;
    std::function<std::size_t(std::size_t)> root = [&](std::size_t i) {
      return parent[i] == i ? i : parent[i] = root(parent[i]);
    };
    for (std::size_t i = 0; i < nc; ++i)
      for (std::size_t j = i + 1; j < nc; ++j) {
        if (root(i) == root(j)) continue;
        std::vector<LinAtom> both = regions[i].constraints;
        add_atoms(both, em.guard.cells[j], region_maps[i]);
        for (LinAtom& a : both)
          if (a.rel == Rel::Lt) a.rel = Rel::Le;  // closures
        if (find_point(regions[i].num_base, both).feasible) parent[root(j)] = root(i);
      }
    bool reported = false;
    for (std::size_t piece = 0; piece < nc && !reported; ++piece) {
      if (root(piece) != piece) continue;
      std::vector<std::size_t> members;
      for (std::size_t i = 0; i < nc; ++i)
        if (root(i) == piece) members.push_back(i);
      std::set<std::vector<Rational>> seen;
      for (std::size_t mi : members) {
        if (reported) break;
        for (const Atom& atom : em.guard.cells[mi].atoms) {
          // direction d: the atom's state coefficients, normalized by the first nonzero one
          std::vector<Rational> d(static_cast<std::size_t>(n));
          Rational first = 0;
          for (int i = 0; i < n; ++i) {
            d[static_cast<std::size_t>(i)] = atom.lin->at(static_cast<std::size_t>(i));
            if (first == 0 && d[static_cast<std::size_t>(i)] != 0)
              first = abs(d[static_cast<std::size_t>(i)]);
          }
          if (first == 0) continue;
          for (auto& c : d) c /= first;
          if (!seen.insert(d).second) continue;
          LinExpr dx;
          for (int i = 0; i < n; ++i)
            dx.add_term(static_cast<std::size_t>(i), d[static_cast<std::size_t>(i)]);
          // width of the piece along d: analytic when every constraint of the piece is
          // parallel to d (bands, half-spaces, thresholds), else two LPs per cell
          bool bounded = true, any_cell = false;
          Rational hi = 0, lo = 0;
          for (std::size_t m : members) {
            const auto ext = parallel_extent(em.guard.cells[m], d, n);
            if (ext.known) {
              if (ext.empty) continue;
              if (!ext.lo || !ext.hi) {
                bounded = false;
                break;
              }
              if (!any_cell || *ext.hi > hi) hi = *ext.hi;
              if (!any_cell || *ext.lo < lo) lo = *ext.lo;
              any_cell = true;
              continue;
            }
            const MaxResult h = maximize(regions[m].num_base, regions[m].constraints,
                                         substitute(dx, region_maps[m]));
            const MaxResult l = maximize(regions[m].num_base, regions[m].constraints,
                                         -substitute(dx, region_maps[m]));
            if (h.status == MaxResult::Status::Infeasible) continue;
            if (h.status != MaxResult::Status::Optimal || l.status != MaxResult::Status::Optimal) {
              bounded = false;
              break;
            }
            if (!any_cell || h.value > hi) hi = h.value;
            if (!any_cell || -l.value < lo) lo = -l.value;
            any_cell = true;
          }
          if (!bounded || !any_cell) continue;
          const Rational width = hi - lo;
          const auto lie = lie_derivative(v, dx);
          if (!lie) {
            Finding& f = rep.unknown(
                "sample_skip",
                "the flow across the guard of '" + event_name(v, ev) + "' is not affine",
                event_site(v, ev), "");
            f.events.push_back(event_name(v, ev));
            reported = true;
            break;
          }
          if (lie->is_constant() && lie->constant == 0) continue;  // nothing moves across
          // speed across it: sup |d . f| over the domain ∩ the piece. First a cheap exact upper
          // bound from the boxes: when even that cannot cross the band in one period, done.
          bool below = true;
          for (std::size_t ci = 0; ci < cache.size() && below; ++ci)
            for (std::size_t m : members) {
              const std::span<const LinAtom> parts[] = {cache.cell(ci).constraints,
                                                        cache.bound(&em.guard, ci)[m]};
              const LinExpr l = substitute(*lie, cache.map(ci));
              for (int sign : {1, -1}) {
                const BoundResult b =
                    box_upper_bound(cache.cell(ci).num_base, parts, l * Rational(sign));
                if (b.empty) break;
                if (!b.upper || *b.upper * period > width) below = false;
              }
              if (!below) break;
            }
          if (below) continue;
          Rational speed = 0;
          bool unbounded = false, any = false;
          Answer at;
          for (std::size_t ci = 0; ci < cache.size() && !unbounded; ++ci)
            for (std::size_t m : members) {
              const std::span<const LinAtom> parts[] = {cache.cell(ci).constraints,
                                                        cache.bound(&em.guard, ci)[m]};
              const LinExpr l = substitute(*lie, cache.map(ci));
              for (int sign : {1, -1}) {
                const MaxResult sp = maximize(cache.cell(ci).num_base, parts, l * Rational(sign));
                if (sp.status == MaxResult::Status::Infeasible) break;
                if (sp.status == MaxResult::Status::Unbounded) {
                  unbounded = true;
                  break;
                }
                if (!any || sp.value > speed) {
                  speed = sp.value;
                  at = Answer{};
                  at.exact = cache.cell(ci).exact;
                  for (std::size_t i = 0; i < cache.map(ci).size(); ++i) {
                    const Rational q = cache.map(ci)[i].eval(sp.point);
                    (static_cast<int>(i) < n ? at.xq : at.uq).push_back(q);
                    (static_cast<int>(i) < n ? at.x : at.u).push_back(to_double(q));
                  }
                }
                any = true;
              }
              if (unbounded) break;
            }
          if (!any && !unbounded) continue;
          if (!unbounded && !(speed * period > width)) continue;
          // the numbers, in the variable's unit when d is one variable (then |d_i| = 1)
          int single = -1, support = 0;
          for (int i = 0; i < n; ++i)
            if (d[static_cast<std::size_t>(i)] != 0) {
              ++support;
              single = i;
            }
          const ir::Dim dim =
              support == 1 ? v.program.variables[static_cast<std::size_t>(single)].dim : ir::Dim{};
          const std::string along = support == 1
                                        ? v.program.variables[static_cast<std::size_t>(single)].name
                                        : "the normal of " + lin_text(dx, v.program);
          const std::string speed_text =
              unbounded ? std::string("unbounded values")
                        : format_quantity(to_double(speed), dim / ir::Dim::time());
          const std::string step_text =
              unbounded ? std::string("any distance")
                        : format_quantity(to_double(Rational(speed * period)), dim);
          const std::string message =
              "guard of event '" + event_name(v, ev) + "' (" + guard_text(v, ev) + ") in node '" +
              v.node.name + "' is " + format_quantity(to_double(width), dim) + " wide along " +
              along + " and the speed across it reaches " + speed_text + ": at " +
              format_number(rate_hz) + " Hz (a sample every " +
              format_quantity(to_double(period), ir::Dim::time()) + ") one step covers " +
              step_text + ", so a sampled runtime can step over the guard";
          Finding& f = rep.add(FindingKind::SampleSkip, message, event_site(v, ev));
          f.events.push_back(event_name(v, ev));
          rep.guard_note(f, ev);
          if (!at.x.empty()) f.witness = witness_of(v, at, !at.u.empty());
          reported = true;
          break;
        }
      }
    }
  }
}

// ---- properties -------------------------------------------------------------------------------

// Whether some state of `cells` violates the property (its negation `neg`, bound to the node).
Status violation(const NodeView& v, std::span<const DomainCell> cells, const Dnf& neg,
                 const Expr& negated, bool domain_question, Answer* witness = nullptr) {
  if (cells.empty()) return Status::Empty;
  const Dnf* dnfs[] = {&neg};
  Answer a = ask(v, cells, dnfs, {negated}, domain_question, PointKind::Any);
  const Status st = a.status;
  if (witness) *witness = std::move(a);
  return st;
}

// SAFE p passes only over every state a run can be in: every node's entry states (also those
// outside its invariant), its domain, and the states in which End is entered — and only when
// every entered node is known to stay inside its invariant (no entry_invariant or blocking
// finding, decided or not), since the domains assume it. A violation in the initial set (after
// the entry resets) found by an exact LP is a real counterexample at time 0.
void decide_safe(const ir::Program& program, const ProgramModel& model,
                 const AnalysisOptions& options, const std::vector<bool>& trusted,
                 PassResult& out) {
  if (!program.verify) return;
  std::string untrusted;
  int count = 0;
  for (std::size_t k = 0; k < trusted.size(); ++k)
    if (!trusted[k]) {
      untrusted += (untrusted.empty() ? "'" : ", '") + program.nodes[k].name + "'";
      ++count;
    }
  for (std::size_t p = 0; p < program.verify->safe.size(); ++p) {
    const ir::SafeProperty& prop = program.verify->safe[p];
    bool violated_somewhere = false, undecided = false;
    PropertyVerdict verdict{
        PropertyKind::Safe, static_cast<int>(p), PropertyStatus::Passed, "", {}, ""};
    auto note = [&](Status st) {
      violated_somewhere |= st == Status::Witness;
      undecided |= st == Status::Unknown;
    };
    for (std::size_t k = 0; k < program.nodes.size() && verdict.status != PropertyStatus::Failed;
         ++k) {
      const NodeModel& nm = model.nodes[k];
      const NodeView v{program, model, options, static_cast<int>(k), program.nodes[k], nm};
      const Expr bound = bind_node(prop.predicate, static_cast<int>(k));
      const Expr negated = ir::make_op(ir::Op::Not, {bound}, prop.loc);
      const Dnf neg = to_dnf(bound, nm.space, true);
      if (static_cast<int>(k) == program.initial_node) {
        // the initial states after the entry resets (the assumed ones when the assumption holds)
        std::vector<DomainCell> init;
        for (const DomainCell& c : nm.entry)
          if (c.source_node < 0) init.push_back(c);
        if (init.empty()) init = nm.initial;
        Answer a;
        const Status st = violation(v, init, neg, negated, false, &a);
        if (st == Status::Witness && a.exact) {
          verdict.status = PropertyStatus::Failed;
          verdict.reason = "violated at time 0 in the initial node " + program.nodes[k].name;
          verdict.witness = witness_of(v, a, false);
          verdict.node = program.nodes[k].name;
          break;
        }
        note(st);
      }
      note(violation(v, nm.entry, neg, negated, false));
      note(violation(v, nm.domain, neg, negated, true));
    }
    if (verdict.status == PropertyStatus::Failed) {
      out.properties.push_back(std::move(verdict));
      continue;
    }
    // End: the states in which End is entered (source domain ∩ guard).
    for (std::size_t m = 0; m < program.nodes.size() && !violated_somewhere; ++m) {
      const ir::Node& src = program.nodes[m];
      const NodeModel& sm = model.nodes[m];
      for (const ir::Transition& t : src.transitions) {
        if (t.target != ir::kEndNode || sm.domain.empty()) continue;
        const NodeView v{program, model, options, static_cast<int>(m), src, sm};
        const Expr bound = bind_node(prop.predicate, ir::kEndNode);
        const Dnf neg = to_dnf(bound, sm.space, true);
        const Dnf* dnfs[] = {&neg, &sm.events[static_cast<std::size_t>(t.event)].guard};
        std::vector<Expr> checks{ir::make_op(ir::Op::Not, {bound}, prop.loc)};
        if (src.events[static_cast<std::size_t>(t.event)].guard)
          checks.push_back(*src.events[static_cast<std::size_t>(t.event)].guard);
        note(ask(v, sm.domain, dnfs, checks, true, PointKind::Any).status);
      }
    }
    if (!violated_somewhere && !undecided && untrusted.empty()) {
      verdict.reason =
          "holds in every state of every node's entry set and domain (declared ranges, "
          "invariants, entry states; an over-approximation of the reachable states)";
    } else {
      verdict.status = PropertyStatus::NotChecked;
      verdict.reason =
          !untrusted.empty()
              ? (count == 1 ? "node " + untrusted + " may be outside its invariant"
                            : "nodes " + untrusted + " may be outside their invariants") +
                    " (an entry_invariant, blocking or unknown finding), and the "
                    "over-approximation of the reachable states assumes every invariant holds; "
                    "it needs a reachability analysis"
              : "";  // the generic reason
    }
    out.properties.push_back(std::move(verdict));
  }
}

}  // namespace

PassResult GuardPass::run(const AnalysisContext& ctx) const {
  PassResult out;
  out.pass = std::string(name());
  const ir::Program& program = ctx.program;
  const double rate = ctx.options.rate_hz ? *ctx.options.rate_hz : program.interface.max_rate_hz();
  const Reachability graph = compute_reachability(program);
  std::vector<std::vector<bool>> live(program.nodes.size());
  // trusted[k]: node k is known to stay inside its invariant while active (or is never entered)
  std::vector<bool> trusted(program.nodes.size(), true);
  int checked = 0;
  for (std::size_t k = 0; k < program.nodes.size(); ++k) {
    const NodeModel& nm = ctx.model.nodes[k];
    DomainCache cache(program.nodes[k], nm);
    const NodeView v{program,          ctx.model, ctx.options, static_cast<int>(k),
                     program.nodes[k], nm,        &cache};
    Reporter rep(out, v);
    live[k].assign(program.nodes[k].events.size(), true);
    // an initial set entirely outside the invariant is reported here (the entry set is empty)
    const bool entry_flagged = check_entry(v, rep);
    if (entry_flagged) trusted[k] = false;
    if (nm.domain.empty()) {
      // Not checked: never a silent pass (a finding, counted in the summary).
      if (!entry_flagged) {
        std::string why;
        if (nm.entered)
          why = "it can be entered, but in no state within the declared ranges and its invariant";
        else if (!graph.reachable[k])
          why = "it is not reachable from INITNODE";
        else if (static_cast<int>(k) == program.initial_node)
          why = "the VERIFY initial set is empty within the declared ranges";
        else
          why =
              "no transition into it can fire (every incoming guard is impossible within its "
              "source's ranges and invariant)";
        Finding& f =
            rep.add(FindingKind::Unknown,
                    "node '" + program.nodes[k].name + "' was not checked: " + why, node_site(v));
        f.check = "node";
      }
      if (nm.entered) trusted[k] = false;
      continue;
    }
    ++checked;
    live[k] = check_dead(v, rep);
    check_shadowed(v, rep, live[k], check_overlap(v, rep, live[k]));
    if (check_blocking(v, rep)) trusted[k] = false;
    check_sample_skip(v, rep, live[k], rate);
  }
  const int not_checked = static_cast<int>(program.nodes.size()) - checked;
  out.summary.push_back(
      "guards: " + std::to_string(checked) + " of " + std::to_string(program.nodes.size()) +
      " nodes checked" +
      (not_checked > 0 ? " (" + std::to_string(not_checked) + " not checked: see the findings)"
                       : "") +
      (rate > 0 ? ", sampled at " + format_number(rate) + " Hz"
                : ", no interface rate: sample_skip not checked"));
  out.details = {{"nodes_checked", checked}, {"nodes_not_checked", not_checked}, {"rate_hz", rate}};

  // REACH through live transitions only (a dead guard never fires); the dead guards are decided
  // over domains that assume the invariants, so only when every invariant is known to hold.
  const bool all_trusted = std::all_of(trusted.begin(), trusted.end(), [](bool b) { return b; });
  if (program.verify && !program.verify->reach.empty() && all_trusted) {
    const Reachability r = compute_reachability(program, [&](int m, int t) {
      const ir::Transition& tr =
          program.nodes[static_cast<std::size_t>(m)].transitions[static_cast<std::size_t>(t)];
      return tr.event < 0 || live[static_cast<std::size_t>(m)][static_cast<std::size_t>(tr.event)];
    });
    for (std::size_t i = 0; i < program.verify->reach.size(); ++i) {
      const int target = program.verify->reach[i].node;
      const bool ok =
          target == ir::kEndNode ? r.end_reachable : r.reachable[static_cast<std::size_t>(target)];
      if (!ok)
        out.properties.push_back({PropertyKind::Reach,
                                  static_cast<int>(i),
                                  PropertyStatus::Failed,
                                  "every path from INITNODE to " + program.node_name(target) +
                                      " takes a transition whose guard is dead",
                                  {},
                                  ""});
    }
  }
  decide_safe(program, ctx.model, ctx.options, trusted, out);
  return out;
}

}  // namespace mmca::analysis
