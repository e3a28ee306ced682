// The hybrid exploration (reach.hpp): a worklist of entry sets, one zonotope flowpipe per entry,
// the jump sets of each event clustered into one box, a fixpoint test by containment.
#include "explore.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "mmca/analysis/reach/polyhedron.hpp"

namespace mmca::analysis::reach::detail {

namespace {

bool refuted_by_intervals(const Atom& a, const IBox& b) {
  const ir::Interval v = ir::eval_interval(a.f, ir::IntervalBox{b.x, b.u});
  if (v.empty()) return true;
  switch (a.rel) {
    case Rel::Le:
      return v.lo > 0;
    case Rel::Lt:
      return v.lo >= 0;
    case Rel::Eq:
      return v.lo > 0 || v.hi < 0;
  }
  return false;
}

double down(const Rational& q) {
  double v = to_double(q);
  if (to_rational(v) > q) v = std::nextafter(v, -std::numeric_limits<double>::infinity());
  return v;
}

double up(const Rational& q) {
  double v = to_double(q);
  if (to_rational(v) < q) v = std::nextafter(v, std::numeric_limits<double>::infinity());
  return v;
}

// The atoms `a`, and those of the one-variable bounds `b` on a variable that `a` mentions (the
// others cannot make the LP infeasible; leaving them out keeps the LPs small).
std::vector<LinAtom> concat(std::span<const LinAtom> a, std::span<const LinAtom> b) {
  std::vector<LinAtom> out(a.begin(), a.end());
  for (const LinAtom& x : b) {
    if (x.e.terms().empty()) continue;
    const std::size_t j = x.e.terms().front().var;  // the first variable it mentions
    if (std::any_of(a.begin(), a.end(), [&](const LinAtom& y) { return y.e.at(j) != 0; }))
      out.push_back(x);
  }
  return out;
}

}  // namespace

std::vector<LinAtom> still_atoms(const NodeDyn& d, const Box& exact) {
  std::vector<LinAtom> out;
  if (exact.dim() != d.dim) return out;
  for (int i = 0; i < d.n; ++i) {
    if (!d.still[static_cast<std::size_t>(i)]) continue;
    const double lo = exact.lo()[i], hi = exact.hi()[i];
    if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
    LinAtom a, b;  // lo - x_i <= 0, x_i - hi <= 0
    a.e = lin_const(to_rational(lo)) - lin_var(static_cast<std::size_t>(i));
    b.e = lin_var(static_cast<std::size_t>(i)) - lin_const(to_rational(hi));
    out.push_back(std::move(a));
    out.push_back(std::move(b));
  }
  return out;
}

void clamp(Box& box, std::span<const LinAtom> atoms, int n) {
  for (const LinAtom& a : atoms) {
    if (a.rel == Rel::Eq || a.e.support_size() != 1) continue;
    const int i = static_cast<int>(a.e.terms().front().var);  // the one variable
    if (i < 0 || i >= n) continue;
    // c x_i + k <= 0 (or < 0): x_i <= -k / c for c > 0, x_i >= -k / c for c < 0
    const Rational c = a.e.terms().front().c;
    const Rational bound = -a.e.constant / c;
    if (c > 0)
      box.hi()[i] = std::min(box.hi()[i], up(bound));
    else
      box.lo()[i] = std::max(box.lo()[i], down(bound));
  }
}

bool cell_meets(const Zonotope& js, const Box& jbox, const LinCell& cell, const NodeDyn& d,
                std::span<const LinAtom> extra) {
  if (!cell.nonlinear.empty()) {
    const IBox ib = interval_box(jbox, d);
    for (const Atom& a : cell.nonlinear)
      if (refuted_by_intervals(a, ib)) return false;
  }
  return intersects(js, extra.empty() ? cell.atoms : concat(cell.atoms, extra));
}

bool cell_holds(const Zonotope& js, const LinCell& cell) {
  if (!cell.exact) return false;
  for (const LinAtom& a : cell.atoms)
    if (!holds_on(a, js)) return false;
  return true;
}

Explorer::Explorer(const ir::Program& program, const ReachSettings& settings,
                   const std::vector<NodeDyn>& dyn, const Frame& frame, ReachResult& out)
    : p_(program), s_(settings), dyn_(dyn), f_(frame), out_(out) {
  seen_.resize(program.nodes.size());
}

bool Explorer::cycle_instant(double tau, double h) const {
  if (f_.period <= 0) return true;
  const double eps = 1e-9 * f_.period;
  const double first = std::max(1.0, std::ceil((tau + eps) / f_.period));
  return first * f_.period <= tau + h - eps;
}

void Explorer::run(const Zonotope& x0) {
  std::deque<Branch> work;
  work.push_back({p_.initial_node, x0, 0, x0.interval_hull()});
  while (!work.empty()) {
    Branch b = std::move(work.front());
    work.pop_front();
    flow(b, work);
  }
}

void Explorer::flow(const Branch& b, std::deque<Branch>& work) {
  const NodeDyn& d = dyn_[static_cast<std::size_t>(b.node)];
  const int n = d.n;
  Zonotope x = b.x0;
  double tau = 0, inside_since = 0;
  std::vector<Box> pre(d.events.size(), Box::empty(d.dim));
  const std::vector<LinAtom> still = still_atoms(d, b.exact);
  Box err_hint{Eigen::VectorXd(), Eigen::VectorXd()};  // nonlinear nodes: the last error bound
  bool stopped = false;
  double last_t = -std::numeric_limits<double>::infinity();
  for (;;) {
    if (out_.total_segments >= s_.max_segments) {
      cut("the segment budget (" + std::to_string(s_.max_segments) + ") ran out");
      break;
    }
    StepResult r;
    double h = f_.step;
    if (d.affine) {
      r = advance(*d.ops, x, s_.order);
    } else {
      auto o = nonlinear_step(d, x, f_.step, s_.order, s_.taylor_terms, h, err_hint);
      if (!o) {
        cut("node " + p_.nodes[static_cast<std::size_t>(b.node)].name +
            ": the linearisation remainder does not close (the set grows too fast)");
        break;
      }
      r = std::move(*o);
    }
    const Box hull = r.segment.interval_hull();
    if (hull.lo()[n] > f_.horizon + time_slack()) {
      horizon_cut_ = true;
      break;
    }
    ++out_.total_segments;
    last_t = std::max(last_t, hull.hi()[n]);
    if (s_.progress && out_.total_segments % 2000 == 0)
      s_.progress(out_.total_segments, hull.lo()[n]);
    // the questions to the exact LP on a reduced copy (a superset: sound, and small LPs)
    const Zonotope js = joint(r.segment.reduce(s_.check_order), d);
    const Box jbox = js.interval_hull();
    on_segment(b.node, r.segment, hull, js, jbox, still);
    // a cycle instant strictly inside the run of segments that lie inside some mapped guard
    const double window_start = inside_since;
    const bool instant = cycle_instant(window_start, tau + h - window_start);
    const GuardHits g = guard_hits(b, d, js, jbox, hull, still, pre);
    const bool inside_any = g.inside_any;
    const bool must = inside_any && instant && !g.blocked;
    x = std::move(r.next);
    tau += h;
    if (!inside_any) inside_since = tau;
    if (must) {
      stopped = true;
      break;
    }
  }
  if (!stopped) all_must_ = false;
  if (std::isfinite(last_t)) latest_ = std::max(latest_, last_t);
  for (std::size_t e = 0; e < d.events.size(); ++e)
    if (!pre[e].is_empty()) jump(b, e, pre[e], work);
}

// The events' guards against one segment: each mapped event's jump set grows by the part of the
// segment inside its guard (pre), clamped by the variables that stay constant.
Explorer::GuardHits Explorer::guard_hits(const Branch& b, const NodeDyn& d, const Zonotope& js,
                                         const Box& jbox, const Box& hull,
                                         std::span<const LinAtom> still, std::vector<Box>& pre) {
  const int n = d.n;
  bool blocked = false, inside_any = false;
  for (std::size_t e = 0; e < d.events.size(); ++e) {
    const EventDyn& ev = d.events[e];
    if (!ev.guarded) {
      if (ev.target != -2) {
        Box hb = hull;
        clamp(hb, still, n);
        pre[e] = pre[e].hull(hb);
      }
      // an injected event without a transition is ignored: the node stays on that cycle
      if (ev.target == -2) blocked = true;
      continue;
    }
    // the whole segment inside the guard, for every input: by intervals (a union of cells)
    if (ev.target != -2 && !blocked) {
      const IBox ib = interval_box(jbox, d);
      if (ir::eval_truth(ev.guard_expr, ir::IntervalBox{ib.x, ib.u, b.node}) == ir::Truth::True)
        inside_any = true;
    }
    for (const LinCell& cell : ev.guard) {
      if (!cell_meets(js, jbox, cell, d, still)) continue;
      if (ev.target == -2) {
        blocked = true;  // an unmapped earlier event may win: the node may stay
        continue;
      }
      const std::vector<LinAtom> atoms = concat(cell.atoms, still);
      if (auto hb = intersection_hull(js, atoms)) {
        Box cut(hb->lo().head(d.dim), hb->hi().head(d.dim));
        clamp(cut, atoms, n);  // exact where the guard bounds one variable (g >= 1)
        pre[e] = pre[e].hull(cut);
      }
      if (!blocked && cell_holds(js, cell)) inside_any = true;
    }
  }
  // inside the union of the mapped guards (no cell of "none holds" meets the segment)
  if (!inside_any && !blocked && d.stay_known) {
    inside_any = true;
    for (const LinCell& cell : d.stay)
      if (cell_meets(js, jbox, cell, d, still)) {
        inside_any = false;
        break;
      }
  }
  return {blocked, inside_any};
}

// The jump set of event e from branch b: counted, then a terminal (the sink, a fault stop, End)
// or a new entry set of the target, unless the jump bound is reached or an explored entry set
// covers it (a fixpoint); widened when the target was entered before.
void Explorer::jump(const Branch& b, std::size_t e, const Box& pre, std::deque<Branch>& work) {
  const NodeDyn& d = dyn_[static_cast<std::size_t>(b.node)];
  const int n = d.n;
  const int target = d.events[e].target;
  ++out_.nodes[static_cast<std::size_t>(b.node)].jumps;
  ++out_.total_jumps;
  if (target == f_.sink) return;
  if (target == kFaultStopTarget) {  // the fault stop: a terminal that is not End
    const std::string& name =
        p_.nodes[static_cast<std::size_t>(b.node)].events[static_cast<std::size_t>(e)].name;
    add_fault(p_.nodes[static_cast<std::size_t>(b.node)].name + "." + name);
    return;
  }
  if (target == ir::kEndNode) {
    end_entered_ = true;
    return;
  }
  if (b.jumps + 1 > s_.max_jumps) {
    jump_bound_hit_ = true;
    cut("the jump bound (--max-jumps " + std::to_string(s_.max_jumps) + ") was reached");
    return;
  }
  const NodeDyn& td = dyn_[static_cast<std::size_t>(target)];
  bool may_fault = false;
  Zonotope z0 = apply_reset(p_, td, target, pre, &may_fault).reduce(s_.order);
  if (may_fault)
    add_fault(p_.nodes[static_cast<std::size_t>(target)].name + "." + kEmptyEntryRange);
  const Box zb = z0.interval_hull();
  Box exact = zb;  // the pre-state's bounds where the target keeps the variable
  for (int i = 0; i < n; ++i)
    if (td.kept[static_cast<std::size_t>(i)]) {
      exact.lo()[i] = pre.lo()[i];
      exact.hi()[i] = pre.hi()[i];
    }
  if (covered_by_seen(target, zb)) {
    fixpoint_ = true;
    return;
  }
  auto& seen = seen_[static_cast<std::size_t>(target)];
  if (!seen.empty() && f_.widen) {
    const Box w = widen(target, zb);
    z0 = Zonotope::from_box(w);
    exact = w;
    seen.push_back(w);
  } else {
    seen.push_back(zb);
  }
  work.push_back({target, std::move(z0), b.jumps + 1, std::move(exact)});
}

void Explorer::add_fault(const std::string& stop) {
  if (std::find(faults_.begin(), faults_.end(), stop) == faults_.end()) faults_.push_back(stop);
}

bool Explorer::covered_by_seen(int target, const Box& zb) const {
  const int n = dyn_[static_cast<std::size_t>(target)].n;
  for (const Box& old : seen_[static_cast<std::size_t>(target)]) {
    // Same states entered no earlier: their future is a time shift of one already explored.
    // The constant coordinate is 1 in every true state; only its rounding error differs.
    Box o = old, c = zb;
    for (int i : {n, n + 1}) o.lo()[i] = c.lo()[i] = o.hi()[i] = c.hi()[i] = 0;
    if (o.contains(c) && zb.lo()[n] >= old.lo()[n] - time_slack()) return true;
  }
  return false;
}

// A node entered again explores a little more than the hull of its entry states (a superset,
// so sound); a later entry inside it is then closed by covered_by_seen. The margin absorbs the
// rounding a turn of a contracting loop adds.
Box Explorer::widen(int target, const Box& zb) const {
  const int n = dyn_[static_cast<std::size_t>(target)].n;
  Box w = zb;
  for (const Box& old : seen_[static_cast<std::size_t>(target)]) w = w.hull(old);
  for (int i = 0; i < n; ++i) {
    const double margin = 1e-9 * std::max({1.0, std::abs(w.lo()[i]), std::abs(w.hi()[i])}) +
                          1e-6 * (w.hi()[i] - w.lo()[i]);
    w.lo()[i] = round_down(w.lo()[i] - margin);
    w.hi()[i] = round_up(w.hi()[i] + margin);
  }
  w.lo()[n] = zb.lo()[n];
  w.hi()[n] = zb.hi()[n];
  w.lo()[n + 1] = w.hi()[n + 1] = 1.0;  // exact in every true state
  return w;
}

void Explorer::cut(const std::string& why) {
  out_.complete = false;
  if (std::find(out_.notes.begin(), out_.notes.end(), why) == out_.notes.end())
    out_.notes.push_back(why);
}

void Explorer::on_segment(int node, const Zonotope& seg, const Box& hull, const Zonotope& js,
                          const Box& jbox, std::span<const LinAtom> still) {
  NodeBounds& nb = out_.nodes[static_cast<std::size_t>(node)];
  nb.box = nb.box.hull(hull);
  ++nb.segments;
  out_.bounds = out_.bounds.hull(hull);
  if (keep_) out_.segments.push_back({node, hull, seg.reduce(4)});
  for (SafeCheck& sc : safe_) {
    if (sc.possibly_violated) continue;
    const auto& bp = sc.per_node[static_cast<std::size_t>(node)];
    const IBox ib = interval_box(jbox, dyn_[static_cast<std::size_t>(node)]);
    if (ir::eval_truth(bp.predicate, ir::IntervalBox{ib.x, ib.u, node}) == ir::Truth::True)
      continue;
    for (const LinCell& cell : bp.bad) {
      if (!cell_meets(js, jbox, cell, dyn_[static_cast<std::size_t>(node)], still)) continue;
      sc.possibly_violated = true;
      sc.node = node;
      sc.time = hull.lo()[dyn_[static_cast<std::size_t>(node)].n];
      break;
    }
  }
}

}  // namespace mmca::analysis::reach::detail
