// The guard pass's checks that follow the flow: blocking (the flow leaves the invariant where no
// exit is taken) and sample_skip (a guard thinner than one sample's step).
#include <algorithm>
#include <functional>
#include <set>

#include "guards_internal.hpp"

namespace mmca::analysis::guard_detail {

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

namespace {

// Guards that take the automaton out: the modeled events with a TRANSITION and the unmapped fault
// events (their fault stop ends the node too; a sensor event is not relied on; an unmapped
// ordinary event is ignored and the node stays). By priority (language.md 5.6)
// a mapped event is not taken where an earlier unmapped one holds: its exit is
// g AND NOT (earlier unmapped guards), and a point blocks where every exit fails. Returned
// negated (the DNFs of "this exit is not taken"); nullopt when one is not linear.
std::optional<std::vector<Dnf>> negated_exits(const NodeView& v) {
  std::vector<Dnf> exits;
  Dnf earlier_unmapped{{}, true};  // FALSE
  for (const EventModel& em : v.nm.events) {
    if (!em.guarded) continue;
    if (em.transition < 0 && !em.fault_stop) {
      earlier_unmapped = disjoin(earlier_unmapped, em.guard);
      continue;
    }
    exits.push_back(disjoin(em.not_guard, earlier_unmapped));
    if (!exits.back().linear()) return std::nullopt;
  }
  return exits;
}

// The face h = 0 of domain cell ci where the flow points outward (lie > 0), in its coordinates.
std::vector<LinAtom> outward_face(const NodeView& v, std::size_t ci, const LinExpr& h,
                                  const LinExpr& lie) {
  const std::vector<LinExpr>& map = v.cache->map(ci);
  return {{substitute(h, map), Rel::Eq}, {-substitute(lie, map), Rel::Lt}};
}

// Whether every atom holds at w, exactly.
bool all_hold_at(std::span<const LinAtom> atoms, std::span<const Rational> w) {
  return std::all_of(atoms.begin(), atoms.end(), [&](const LinAtom& a) { return a.holds(w); });
}

// A point of domain cell ci on the face h = 0 where the flow points outward (lie > 0) and no exit
// is taken (one cell of each negated exit holds: depth first), central in that set; the exits
// are bound into the cell once, in `subs`.
std::optional<std::vector<Rational>> blocking_point(const NodeView& v, std::size_t ci,
                                                    const LinExpr& h, const LinExpr& lie,
                                                    const std::vector<Dnf>& negated,
                                                    std::vector<BoundDnf>& subs) {
  const DomainCell& bound = v.cache->cell(ci);
  const std::vector<LinAtom> face = outward_face(v, ci, h, lie);
  std::vector<std::span<const LinAtom>> parts{bound.constraints, face};
  FeasibleResult on_face = find_point(bound.num_base, parts);
  if (!on_face.feasible) return std::nullopt;
  if (subs.empty())
    for (const Dnf& d : negated) subs.push_back(bind_dnf(d, v.cache->map(ci)));
  // w: an exact point of the conjunction of `parts` (and so of every shorter prefix of it). A
  // cell that holds at w keeps the conjunction non-empty, which is all the search asks of the
  // decision: the same cells are chosen in the same order, with one LP fewer each time.
  std::vector<Rational> w = std::move(on_face.point);
  std::function<bool(std::size_t)> dfs = [&](std::size_t k) -> bool {
    if (k == negated.size()) return true;
    for (const std::vector<LinAtom>& chosen : subs[k]) {
      parts.emplace_back(chosen);
      bool feasible = all_hold_at(chosen, w);
      if (!feasible) {
        FeasibleResult r = find_point(bound.num_base, parts);
        feasible = r.feasible;
        if (feasible) w = std::move(r.point);
      }
      if (feasible && dfs(k + 1)) return true;
      parts.pop_back();
    }
    return false;
  };
  if (!dfs(0)) return std::nullopt;
  DomainCell c = bound;
  for (std::size_t k = 2; k < parts.size(); ++k)
    c.constraints.insert(c.constraints.end(), parts[k].begin(), parts[k].end());
  c.constraints.insert(c.constraints.end(), face.begin(), face.end());
  return find_point(c.num_base, c.constraints, PointKind::Central).point;
}

void report_blocking(const NodeView& v, Reporter& rep, std::size_t ci, const LinExpr& h,
                     const std::vector<Rational>& point) {
  const std::vector<LinExpr>& map = v.cache->map(ci);
  Answer a;
  a.exact = v.nm.domain[ci].exact;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Rational q = map[i].eval(point);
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
  Finding& f = rep.add(FindingKind::Blocking, message, node_site(v));
  f.witness = witness_of(v, a, !a.u.empty());
  f.notes.push_back({"invariant", v.node.invariant->loc});
  for (std::size_t e = 0; e < v.node.events.size(); ++e)
    if (v.nm.events[e].guarded) rep.guard_note(f, static_cast<int>(e));
}

}  // namespace

// blocking; returns whether a blocking point (or an undecided check) was reported. Decided for
// a single convex linear invariant: per face (per side of an equality), the first domain cell
// with a blocking point is reported.
bool check_blocking(const NodeView& v, Reporter& rep) {
  if (!v.node.invariant) return false;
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
  const auto negated = negated_exits(v);
  if (!negated) {
    rep.unknown("blocking", "a guard is not linear", node_site(v), "");
    return true;
  }
  bool reported = false;
  // the exits bound into each domain cell, once (lazily: most faces are empty in most cells)
  std::vector<std::vector<BoundDnf>> exit_subs(v.cache->size());
  for (const Atom& atom : inv.cells[0].atoms) {
    const LinExpr& h = *atom.lin;
    bool on_state = false;
    for (int i = 0; i < v.model.num_vars; ++i) on_state |= h.at(static_cast<std::size_t>(i)) != 0;
    if (!on_state) continue;
    // Eq: the invariant is a hyperplane; leaving it in either direction blocks.
    std::vector<int> directions =
        atom.rel == Rel::Eq ? std::vector<int>{1, -1} : std::vector<int>{1};
    for (int sign : directions) {
      const auto lie = lie_derivative(v, h * Rational(sign));
      if (!lie) {
        rep.unknown("blocking",
                    "the flow is not affine in the variables of '" +
                        ir::to_string(*v.node.invariant, v.names()) + "'",
                    v.node.invariant->loc, "");
        return true;
      }
      for (std::size_t ci = 0; ci < v.cache->size(); ++ci)
        if (const auto p = blocking_point(v, ci, h, *lie, *negated, exit_subs[ci])) {
          report_blocking(v, rep, ci, h, *p);
          reported = true;
          break;
        }
    }
  }
  return reported;
}

// Sampled cycle (language.md 5.6): guards are seen only at the cycle instants, so wherever the
// flow points outward on the invariant's boundary the state leaves the invariant before a guard
// can take the node out (by up to one period's motion), whatever the guards. True when such a
// point exists in the domain, or cannot be excluded (a nonlinear or non-convex invariant, a
// flow that is not affine in its variables).
bool leaves_between_instants(const NodeView& v) {
  if (!v.node.invariant) return false;
  const Dnf& inv = v.nm.invariant;
  if (inv.cells.empty()) return false;  // FALSE: the node has no domain
  if (!inv.linear() || inv.cells.size() != 1) return true;
  for (const Atom& atom : inv.cells[0].atoms) {
    const LinExpr& h = *atom.lin;
    bool on_state = false;
    for (int i = 0; i < v.model.num_vars; ++i) on_state |= h.at(static_cast<std::size_t>(i)) != 0;
    if (!on_state) continue;
    for (int sign : atom.rel == Rel::Eq ? std::vector<int>{1, -1} : std::vector<int>{1}) {
      const auto lie = lie_derivative(v, h * Rational(sign));
      if (!lie) return true;
      for (std::size_t ci = 0; ci < v.cache->size(); ++ci) {
        const std::vector<LinAtom> face = outward_face(v, ci, h, *lie);
        const std::span<const LinAtom> parts[] = {v.cache->cell(ci).constraints, face};
        if (find_point(v.cache->cell(ci).num_base, parts).feasible) return true;
      }
    }
  }
  return false;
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

namespace {

// One event's guard as regions: each DNF cell alone over (x, u), inputs within their ranges,
// grouped into connected pieces (pairs of cells whose closures meet: abs(x - c) <= w splits into
// two half-bands that touch, one band).
struct GuardRegions {
  std::vector<DomainCell> cells;
  std::vector<std::vector<LinExpr>> maps;
  std::vector<std::vector<std::size_t>> pieces;  // the member cells of each piece
};

GuardRegions guard_regions(const NodeView& v, const Dnf& guard) {
  GuardRegions g;
  const int n = v.model.num_vars;
  for (const Cell& gc : guard.cells) {
    DomainCell region;
    for (int i = 0; i < n; ++i)
      region.x.push_back(lin_var(static_cast<std::size_t>(region.add_base({}))));
    g.maps.push_back(region.bind_space(v.node));
    add_atoms(region.constraints, gc, g.maps.back());
    g.cells.push_back(std::move(region));
  }
  // union-find
  const std::size_t nc = g.cells.size();
  std::vector<std::size_t> parent(nc);
  for (std::size_t i = 0; i < nc; ++i) parent[i] = i;
  std::function<std::size_t(std::size_t)> root = [&](std::size_t i) {
    return parent[i] == i ? i : parent[i] = root(parent[i]);
  };
  for (std::size_t i = 0; i < nc; ++i)
    for (std::size_t j = i + 1; j < nc; ++j) {
      if (root(i) == root(j)) continue;
      std::vector<LinAtom> both = g.cells[i].constraints;
      add_atoms(both, guard.cells[j], g.maps[i]);
      for (LinAtom& a : both)
        if (a.rel == Rel::Lt) a.rel = Rel::Le;  // closures
      if (find_point(g.cells[i].num_base, both).feasible) parent[root(j)] = root(i);
    }
  for (std::size_t piece = 0; piece < nc; ++piece) {
    if (root(piece) != piece) continue;
    g.pieces.emplace_back();
    for (std::size_t i = 0; i < nc; ++i)
      if (root(i) == piece) g.pieces.back().push_back(i);
  }
  return g;
}

// The atom's state coefficients normalized by the first nonzero one (nullopt: it reads no state).
std::optional<std::vector<Rational>> normal_of(const Atom& atom, int n) {
  std::vector<Rational> d(static_cast<std::size_t>(n));
  Rational first = 0;
  for (int i = 0; i < n; ++i) {
    d[static_cast<std::size_t>(i)] = atom.lin->at(static_cast<std::size_t>(i));
    if (first == 0 && d[static_cast<std::size_t>(i)] != 0)
      first = abs(d[static_cast<std::size_t>(i)]);
  }
  if (first == 0) return std::nullopt;
  for (auto& c : d) c /= first;
  return d;
}

// sup d.x - inf d.x over the piece alone: analytic when every constraint of a cell is parallel
// to d (bands, half-spaces, thresholds), else two LPs per cell. nullopt: unbounded or empty.
std::optional<Rational> piece_width(const Dnf& guard, const GuardRegions& g,
                                    const std::vector<std::size_t>& members,
                                    const std::vector<Rational>& d, const LinExpr& dx, int n) {
  bool any_cell = false;
  Rational hi = 0, lo = 0;
  for (std::size_t m : members) {
    const auto ext = parallel_extent(guard.cells[m], d, n);
    if (ext.known) {
      if (ext.empty) continue;
      if (!ext.lo || !ext.hi) return std::nullopt;
      if (!any_cell || *ext.hi > hi) hi = *ext.hi;
      if (!any_cell || *ext.lo < lo) lo = *ext.lo;
      any_cell = true;
      continue;
    }
    const MaxResult h =
        maximize(g.cells[m].num_base, g.cells[m].constraints, substitute(dx, g.maps[m]));
    const MaxResult l =
        maximize(g.cells[m].num_base, g.cells[m].constraints, -substitute(dx, g.maps[m]));
    if (h.status == MaxResult::Status::Infeasible) continue;
    if (h.status != MaxResult::Status::Optimal || l.status != MaxResult::Status::Optimal)
      return std::nullopt;
    if (!any_cell || h.value > hi) hi = h.value;
    if (!any_cell || -l.value < lo) lo = -l.value;
    any_cell = true;
  }
  if (!any_cell) return std::nullopt;
  return Rational(hi - lo);
}

// What a visitor of for_each_signed_lie wants next.
enum class Visit { Next, SkipPiece, Stop };

// Calls f(cell, parts, ±lie) for every cell of the domain, piece of the guard (members) and
// sign: `parts` are the cell's constraints and the piece's bounds, `lie` is substituted into the
// cell's coordinates. SkipPiece skips the other sign of that piece; Stop ends the walk.
template <typename F>
void for_each_signed_lie(DomainCache& cache, const Dnf& guard,
                         const std::vector<std::size_t>& members, const LinExpr& lie, F&& f) {
  for (std::size_t ci = 0; ci < cache.size(); ++ci)
    for (std::size_t m : members) {
      const std::span<const LinAtom> parts[] = {cache.cell(ci).constraints,
                                                cache.bound(&guard, ci)[m]};
      const LinExpr l = substitute(lie, cache.map(ci));
      for (int sign : {1, -1}) {
        const Visit next =
            f(ci, std::span<const std::span<const LinAtom>>(parts), l * Rational(sign));
        if (next == Visit::Stop) return;
        if (next == Visit::SkipPiece) break;
      }
    }
}

// A cheap exact upper bound of |lie| over the domain ∩ the piece, from the boxes: true when even
// that cannot cross `width` in one period.
bool surely_slower(DomainCache& cache, const Dnf& guard, const std::vector<std::size_t>& members,
                   const LinExpr& lie, const Rational& period, const Rational& width) {
  bool slower = true;
  for_each_signed_lie(cache, guard, members, lie,
                      [&](std::size_t ci, auto parts, const LinExpr& l) {
                        const BoundResult b = box_upper_bound(cache.cell(ci).num_base, parts, l);
                        if (b.empty) return Visit::SkipPiece;
                        if (!b.upper || *b.upper * period > width) {
                          slower = false;
                          return Visit::Stop;
                        }
                        return Visit::Next;
                      });
  return slower;
}

// sup |lie| over the domain ∩ the piece (exact LPs), with the state where it is reached.
struct Speed {
  Rational value = 0;
  bool unbounded = false, any = false;
  Answer at;
};

Speed max_speed(const NodeView& v, const Dnf& guard, const std::vector<std::size_t>& members,
                const LinExpr& lie) {
  DomainCache& cache = *v.cache;
  const int n = v.model.num_vars;
  Speed s;
  for_each_signed_lie(cache, guard, members, lie,
                      [&](std::size_t ci, auto parts, const LinExpr& l) {
                        const MaxResult sp = maximize(cache.cell(ci).num_base, parts, l);
                        if (sp.status == MaxResult::Status::Infeasible) return Visit::SkipPiece;
                        if (sp.status == MaxResult::Status::Unbounded) {
                          s.unbounded = true;
                          return Visit::Stop;
                        }
                        if (!s.any || sp.value > s.value) {
                          s.value = sp.value;
                          s.at = Answer{};
                          s.at.exact = cache.cell(ci).exact;
                          for (std::size_t i = 0; i < cache.map(ci).size(); ++i) {
                            const Rational q = cache.map(ci)[i].eval(sp.point);
                            (static_cast<int>(i) < n ? s.at.xq : s.at.uq).push_back(q);
                            (static_cast<int>(i) < n ? s.at.x : s.at.u).push_back(to_double(q));
                          }
                        }
                        s.any = true;
                        return Visit::Next;
                      });
  return s;
}

// The sample_skip finding, with the numbers in the variable's unit when d is one variable (then
// |d_i| = 1).
void report_skip(const NodeView& v, Reporter& rep, int ev, const std::vector<Rational>& d,
                 const LinExpr& dx, const Rational& width, const Speed& speed, double rate_hz,
                 const Rational& period) {
  const int n = v.model.num_vars;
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
      speed.unbounded ? std::string("unbounded values")
                      : format_quantity(to_double(speed.value), dim / ir::Dim::time());
  const std::string step_text =
      speed.unbounded ? std::string("any distance")
                      : format_quantity(to_double(Rational(speed.value * period)), dim);
  const std::string message =
      "guard of event '" + event_name(v, ev) + "' (" + guard_text(v, ev) + ") in node '" +
      v.node.name + "' is " + format_quantity(to_double(width), dim) + " wide along " + along +
      " and the speed across it reaches " + speed_text + ": at " + format_number(rate_hz) +
      " Hz (a sample every " + format_quantity(to_double(period), ir::Dim::time()) +
      ") one step covers " + step_text + ", so a sampled runtime can step over the guard";
  Finding& f = rep.add(FindingKind::SampleSkip, message, event_site(v, ev));
  f.events.push_back(event_name(v, ev));
  rep.guard_note(f, ev);
  if (!speed.at.x.empty()) f.witness = witness_of(v, speed.at, !speed.at.u.empty());
}

// One direction d of a piece of event ev's guard: reports (and returns true) when one sample's
// step can cover the piece's width along d, or when the flow across it is not affine.
bool check_direction(const NodeView& v, Reporter& rep, int ev, const GuardRegions& g,
                     const std::vector<std::size_t>& members, const std::vector<Rational>& d,
                     double rate_hz, const Rational& period) {
  const int n = v.model.num_vars;
  const Dnf& guard = v.nm.events[static_cast<std::size_t>(ev)].guard;
  LinExpr dx;
  for (int i = 0; i < n; ++i)
    dx.add_term(static_cast<std::size_t>(i), d[static_cast<std::size_t>(i)]);
  const auto width = piece_width(guard, g, members, d, dx, n);
  if (!width) return false;
  const auto lie = lie_derivative(v, dx);
  if (!lie) {
    Finding& f = rep.unknown(
        "sample_skip", "the flow across the guard of '" + event_name(v, ev) + "' is not affine",
        event_site(v, ev), "");
    f.events.push_back(event_name(v, ev));
    return true;
  }
  if (lie->is_constant() && lie->constant == 0) return false;  // nothing moves across
  if (surely_slower(*v.cache, guard, members, *lie, period, *width)) return false;
  const Speed speed = max_speed(v, guard, members, *lie);
  if (!speed.any && !speed.unbounded) return false;
  if (!speed.unbounded && !(speed.value * period > *width)) return false;
  report_skip(v, rep, ev, d, dx, *width, speed, rate_hz, period);
  return true;
}

}  // namespace

// sample_skip. For each connected piece of a guard and each constraint normal d of its cells:
// width = sup d.x - inf d.x over the piece alone (an unbounded side: not a band), speed =
// sup |d . f(x, u)| over the piece ∩ the node's domain, inputs in their ranges. The guard can be
// stepped over when speed * period > width (exact rationals). One finding per event at most.
void check_sample_skip(const NodeView& v, Reporter& rep, const std::vector<bool>& live,
                       double rate_hz) {
  if (!(rate_hz > 0)) return;
  if (std::none_of(v.nm.flowing.begin(), v.nm.flowing.end(), [](bool b) { return b; }))
    return;  // nothing moves in this node: nothing can be stepped over
  const Rational period = Rational(1) / to_rational(rate_hz);
  const int n = v.model.num_vars;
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
    const GuardRegions g = guard_regions(v, em.guard);
    bool reported = false;
    for (const std::vector<std::size_t>& members : g.pieces) {
      std::set<std::vector<Rational>> seen;
      for (std::size_t mi : members) {
        for (const Atom& atom : em.guard.cells[mi].atoms) {
          const auto d = normal_of(atom, n);
          if (!d || !seen.insert(*d).second) continue;
          reported = check_direction(v, rep, ev, g, members, *d, rate_hz, period);
          if (reported) break;
        }
        if (reported) break;
      }
      if (reported) break;
    }
  }
}

}  // namespace mmca::analysis::guard_detail
