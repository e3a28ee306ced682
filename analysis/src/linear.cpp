// Exact linear arithmetic and the presolve in front of CGAL (no CGAL header here: see
// exact_lp.cpp).
//
// find_point() decides a conjunction of linear constraints over the rationals:
//   1. constraints on one variable become bounds (b/a, with their strictness);
//   2. an empty box, or a constraint whose range over the box excludes it, proves emptiness;
//      a constraint that holds on the whole box is dropped (the range's signs are first taken
//      in double precision with a rigorous error bound, and in rationals only when too close
//      to call: range_signs);
//   3. with nothing left the box's centre is a point; else the centre is tried exactly;
//   4. a floating-point simplex (float_filter.cpp) proposes a point or an emptiness certificate,
//      and either is VERIFIED in rationals (the point against every constraint; the certificate
//      by the Neumaier–Shcherbina bound over the box), so a wrong float answer costs time only;
//   5. what is left goes to CGAL's exact LP. Strict constraints get a slack t (a.w + t <= b,
//      0 <= t <= 1) that is maximized: the set is nonempty iff t* > 0.
// Equalities on several variables are first substituted away (exactly). Every decision is
// exact, so the answer is exact; the filter only saves CGAL calls (touching sets, where t* = 0,
// always reach CGAL).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <stdexcept>

#include "mmca/analysis/linear.hpp"

#include "fast_lp.hpp"
#include "float_filter.hpp"
#include "float_signs.hpp"
#include "gmp_pool.hpp"
#include "presolve.hpp"

namespace mmca::analysis {

namespace {
// Every program that decides linear systems gets GMP's pooled allocation (gmp_pool.cpp) before
// main; rationals created earlier by other static initializers are compatible with it.
[[maybe_unused]] const bool kGmpPoolInstalled = (detail::install_gmp_pool(), true);
}  // namespace

// ---- the decision after the presolve (presolve.cpp) -------------------------------------------

namespace {

using detail::certain_sign;
using detail::down;
using detail::near;
using detail::range_signs;
using detail::row_fate;
using detail::RowFate;
using detail::sign_at;
using detail::SpanSigns;
using detail::up;

using detail::atoms_of;
using detail::Bound;
using detail::box_point;
using detail::closed_bounds;
using detail::Parts;
using detail::presolve;
using detail::Presolve;
using detail::Presolved;
using detail::range_over_box;
using detail::Row;
using detail::Span;

// The point's coordinates as doubles within one ulp (for sign_at), in a per-thread buffer.
std::span<const double> near_point(std::span<const Rational> w) {
  thread_local std::vector<double> w_d;
  w_d.resize(w.size());
  for (std::size_t j = 0; j < w.size(); ++j) w_d[j] = near(w[j]);
  return w_d;
}

// Whether atom `a` holds at w (strictly, for an inequality, when `strict`): decided by sign_at
// where that is certain, exactly otherwise.
bool holds_at(const Row& a, std::span<const Rational> w, std::span<const double> w_d, bool strict) {
  const int s = sign_at(*a.e, w_d);
  if (a.rel == Rel::Eq) return s == 0 && a.e->eval(w) == 0;
  if (s != 0) return s < 0;
  const Rational v = a.e->eval(w);
  return strict || a.rel == Rel::Lt ? v < 0 : v <= 0;
}

// Slack of every inequality at w is positive (the point is interior to all of them).
bool strictly_inside(std::span<const Row> atoms, std::span<const Rational> w) {
  const std::span<const double> w_d = near_point(w);
  for (const Row& a : atoms)
    if (!holds_at(a, w, w_d, true)) return false;
  return true;
}

bool all_hold(std::span<const Row> atoms, std::span<const Rational> w) {
  const std::span<const double> w_d = near_point(w);
  for (const Row& a : atoms)
    if (!holds_at(a, w, w_d, false)) return false;
  return true;
}

// Maximizes a slack t in [0, 1] added to the chosen inequalities (`all`: every inequality and
// every finite bound; else only the strict ones). Returns the CGAL result over (w, t).
MaxResult max_slack(int num_vars, const Presolved& p, bool all) {
  const auto t = static_cast<std::size_t>(num_vars);
  std::vector<VarBound> bounds = closed_bounds(p.box, 1);
  bounds[t].has_lo = bounds[t].has_hi = true;
  bounds[t].lo = 0;
  bounds[t].hi = 1;
  std::vector<LinAtom> atoms;
  for (const Row& a : p.rest) {
    LinAtom c{*a.e, a.rel == Rel::Eq ? Rel::Eq : Rel::Le};
    if (a.rel == Rel::Lt || (all && a.rel == Rel::Le)) c.e.add_term(t, 1);
    atoms.push_back(std::move(c));
  }
  for (std::size_t j = 0; j < p.box.size(); ++j) {
    const Bound& b = p.box[j];
    if (b.has_lo && b.has_hi && b.lo == b.hi) continue;  // a fixed variable: no slack there
    if (b.has_lo && (b.lo_strict || all)) {              // lo - w + t <= 0
      LinExpr e = lin_const(b.lo);
      e.add_term(j, -1);
      e.add_term(t, 1);
      atoms.push_back({std::move(e), Rel::Le});
    }
    if (b.has_hi && (b.hi_strict || all)) {  // w - hi + t <= 0
      LinExpr e = lin_const(-b.hi);
      e.add_term(j, 1);
      e.add_term(t, 1);
      atoms.push_back({std::move(e), Rel::Le});
    }
  }
  const LinExpr objective = lin_var(t);
  ++lp_stats().cgal_calls;
  return cgal_solve(num_vars + 1, bounds, atoms, &objective);
}

bool has_strict(const Presolved& p) {
  for (const Row& a : p.rest)
    if (a.rel == Rel::Lt) return true;
  for (const Bound& b : p.box)
    if (b.lo_strict || b.hi_strict) return true;
  return false;
}

// The floating-point filter, verified exactly: a point (every constraint checked in rationals)
// or an emptiness certificate (Neumaier–Shcherbina bound over the box, in rationals).
enum class Filtered : std::uint8_t { Unsure, Feasible, Empty };

Filtered float_filter(int num_vars, const Presolved& p, std::vector<Rational>& point) {
  // fixed variables are constants for the filter (a zero-width box leaves no slack)
  std::vector<int> index(static_cast<std::size_t>(num_vars), -1);
  std::vector<detail::FloatBound> box;
  int n = 0;
  for (int j = 0; j < num_vars; ++j) {
    const Bound& b = p.box[static_cast<std::size_t>(j)];
    if (b.has_lo && b.has_hi && b.lo == b.hi) continue;
    index[static_cast<std::size_t>(j)] = n++;
    box.push_back(
        {b.has_lo, b.has_hi, b.has_lo ? b.lo.get_d() : 0.0, b.has_hi ? b.hi.get_d() : 0.0});
  }
  std::vector<detail::FloatRow> rows;
  for (const Row& atom : p.rest) {
    if (atom.rel == Rel::Eq) return Filtered::Unsure;
    detail::FloatRow r;
    r.a.assign(static_cast<std::size_t>(n), 0.0);
    Rational c = atom.e->constant;
    for (const LinTerm& t : atom.e->terms()) {
      if (index[t.var] < 0)
        c += t.c * p.box[t.var].lo;
      else
        r.a[static_cast<std::size_t>(index[t.var])] = t.c.get_d();
    }
    r.b = Rational(-c).get_d();
    rows.push_back(std::move(r));
  }
  const detail::FilterResult f = detail::float_slack_lp(n, box, rows);
  if (f.kind == detail::FilterResult::Kind::Point) {
    std::vector<Rational> w = box_point(p.box);
    for (int j = 0; j < num_vars; ++j)
      if (index[static_cast<std::size_t>(j)] >= 0) {
        const double v = f.w[static_cast<std::size_t>(index[static_cast<std::size_t>(j)])];
        if (!std::isfinite(v)) return Filtered::Unsure;
        w[static_cast<std::size_t>(j)] = to_rational(v);
      }
    for (std::size_t j = 0; j < p.box.size(); ++j) {
      const Bound& b = p.box[j];
      if (b.has_lo && (b.lo_strict ? !(w[j] > b.lo) : !(w[j] >= b.lo))) return Filtered::Unsure;
      if (b.has_hi && (b.hi_strict ? !(w[j] < b.hi) : !(w[j] <= b.hi))) return Filtered::Unsure;
    }
    if (!all_hold(p.rest, w)) return Filtered::Unsure;
    point = std::move(w);
    return Filtered::Feasible;
  }
  if (f.kind == detail::FilterResult::Kind::Certificate) {
    // sum_i y_i e_i(w) <= 0 (< 0 if a strict row has y_i > 0) for every point of the set
    LinExpr combo;
    bool strict = false, any = false;
    for (std::size_t i = 0; i < p.rest.size(); ++i) {
      const double y = f.y[i];
      if (!(y > 0) || !std::isfinite(y)) continue;
      LinExpr t = *p.rest[i].e;
      t *= to_rational(y);
      combo += t;
      strict |= p.rest[i].rel == Rel::Lt;
      any = true;
    }
    if (!any) return Filtered::Unsure;
    Span s;
    range_over_box(combo, p.box, s);
    if (s.has_lo && (s.lo > 0 || (strict && s.lo >= 0))) return Filtered::Empty;
  }
  return Filtered::Unsure;
}

FeasibleResult decide(int num_vars, Presolved p, PointKind kind);
FeasibleResult find_point_eq(int num_vars, Parts parts, const LinAtom& eq, PointKind kind);

// MMCA_LP_MODE=exact|check in the environment sets the mode at startup (a whole test suite can
// then run with every fast decision checked against the exact path).
LpMode mode_from_environment() {
  const char* m = std::getenv("MMCA_LP_MODE");
  if (!m) return LpMode::Fast;
  const std::string v = m;
  return v == "exact" ? LpMode::Exact : v == "check" ? LpMode::Check : LpMode::Fast;
}
std::atomic<LpMode> g_lp_mode{mode_from_environment()};

// LpMode::Check: the exact path's answer on the same system must be the mirror's (the counters
// are left as the mirror set them).
void check_fast(int num_vars, Parts parts, PointKind kind, const FeasibleResult& fast) {
  const LpStats saved = lp_stats();
  const FeasibleResult exact = decide(num_vars, presolve(num_vars, parts, false), kind);
  lp_stats() = saved;
  if (exact.feasible != fast.feasible || exact.point != fast.point)
    throw std::logic_error(std::string("find_point: the double mirror answered ") +
                           (fast.feasible ? "feasible" : "empty") + " where the exact path says " +
                           (exact.feasible ? "feasible" : "empty") +
                           (exact.feasible == fast.feasible ? " at another point" : ""));
}

}  // namespace

void set_lp_mode(LpMode mode) {
  g_lp_mode.store(mode, std::memory_order_relaxed);
}
LpMode lp_mode() {
  return g_lp_mode.load(std::memory_order_relaxed);
}

FeasibleResult find_point(int num_vars, std::span<const LinAtom> atoms, PointKind kind) {
  const std::span<const LinAtom> one[] = {atoms};
  return find_point(num_vars, std::span<const std::span<const LinAtom>>(one), kind);
}

FeasibleResult find_point(int num_vars, std::span<const std::span<const LinAtom>> parts,
                          PointKind kind) {
  for (const auto& part : parts)
    for (const LinAtom& a : part)
      if (a.rel == Rel::Eq && a.e.support_size() >= 2)
        return find_point_eq(num_vars, parts, a, kind);
  const LpMode mode = lp_mode();
  if (mode != LpMode::Exact)
    if (auto fast = detail::fast_find_point(num_vars, parts, kind)) {
      if (mode == LpMode::Check) check_fast(num_vars, parts, kind, *fast);
      return std::move(*fast);
    }
  ++lp_stats().systems;
  Presolved p = presolve(num_vars, parts, false);
  return decide(num_vars, std::move(p), kind);
}

namespace {

// An equality on two or more variables: a_k w_k + rest = 0 gives w_k = -rest / a_k (k its
// first variable); w_k is substituted away in the atoms that read it (the others stay views of
// the caller's atoms, in their order), the rest is solved, and w_k is recovered.
FeasibleResult find_point_eq(int num_vars, Parts parts, const LinAtom& eq, PointKind kind) {
  const std::size_t k = eq.e.terms().front().var;
  LinExpr expr = eq.e;
  const Rational ak = expr.terms().front().c;
  expr.add_term(k, Rational(-ak));  // the rest: a_k w_k removed
  expr *= Rational(-1 / ak);
  std::vector<LinAtom> rewritten;
  for (const auto& part : parts)
    for (const LinAtom& a : part) {
      const Rational& c = a.e.at(k);
      if (c == 0) continue;
      LinAtom r{a.e, a.rel};
      LinExpr add = expr * c;
      r.e.add_term(k, Rational(-c));
      r.e += add;
      rewritten.push_back(std::move(r));
    }
  std::vector<std::span<const LinAtom>> runs;
  std::size_t next = 0;
  for (const auto& part : parts) {
    std::size_t start = 0;
    for (std::size_t i = 0; i < part.size(); ++i) {
      if (part[i].e.at(k) == 0) continue;
      if (i > start) runs.push_back(part.subspan(start, i - start));
      runs.emplace_back(&rewritten[next++], 1);
      start = i + 1;
    }
    if (start < part.size()) runs.push_back(part.subspan(start));
  }
  FeasibleResult r = find_point(num_vars, runs, kind);
  if (r.feasible) r.point[k] = expr.eval(r.point);
  return r;
}

FeasibleResult decide(int num_vars, Presolved p, PointKind kind) {
  if (p.status == Presolve::Empty) {
    ++lp_stats().presolved;
    return {};
  }
  std::vector<Rational> w = box_point(p.box);
  if (p.rest.empty() ||
      (kind == PointKind::Any ? all_hold(p.rest, w) : strictly_inside(p.rest, w))) {
    ++lp_stats().presolved;
    return {true, std::move(w)};
  }

  {
    std::vector<Rational> point;
    const Filtered f = float_filter(num_vars, p, point);
    if (f == Filtered::Empty) {
      ++lp_stats().filtered;
      return {};
    }
    if (f == Filtered::Feasible) {
      ++lp_stats().filtered;
      return {true, std::move(point)};
    }
  }

  FeasibleResult result;
  if (has_strict(p)) {
    MaxResult r = max_slack(num_vars, p, false);
    if (r.status != MaxResult::Status::Optimal || !(r.value > 0)) return {};
    r.point.resize(static_cast<std::size_t>(num_vars));
    result = {true, std::move(r.point)};
  } else {
    ++lp_stats().cgal_calls;
    MaxResult r = cgal_solve(num_vars, closed_bounds(p.box, 0), atoms_of(p.rest), nullptr);
    if (r.status == MaxResult::Status::Infeasible) return {};
    result = {true, std::move(r.point)};
  }
  if (kind == PointKind::Central) {
    MaxResult c = max_slack(num_vars, p, true);
    if (c.status == MaxResult::Status::Optimal && c.value > 0) {
      c.point.resize(static_cast<std::size_t>(num_vars));
      result.point = std::move(c.point);
    }
  }
  return result;
}

}  // namespace

BoundResult box_upper_bound(int num_vars, std::span<const LinAtom> atoms,
                            const LinExpr& objective) {
  const std::span<const LinAtom> one[] = {atoms};
  return box_upper_bound(num_vars, std::span<const std::span<const LinAtom>>(one), objective);
}

BoundResult box_upper_bound(int num_vars, std::span<const std::span<const LinAtom>> parts,
                            const LinExpr& objective) {
  const Presolved p = presolve(num_vars, parts, true);
  BoundResult r;
  if (p.status == Presolve::Empty) {
    r.empty = true;
    return r;
  }
  Span s;
  range_over_box(objective, p.box, s);
  if (s.has_hi) r.upper = s.hi;
  return r;
}

MaxResult maximize(int num_vars, std::span<const LinAtom> atoms, const LinExpr& objective) {
  const std::span<const LinAtom> one[] = {atoms};
  return maximize(num_vars, std::span<const std::span<const LinAtom>>(one), objective);
}

MaxResult maximize(int num_vars, std::span<const std::span<const LinAtom>> parts,
                   const LinExpr& objective) {
  ++lp_stats().systems;
  Presolved p = presolve(num_vars, parts, true);
  if (p.status == Presolve::Empty) {
    ++lp_stats().presolved;
    return {};
  }
  if (p.rest.empty()) {
    // Separable: each variable at the bound its coefficient points to.
    ++lp_stats().presolved;
    MaxResult r;
    r.status = MaxResult::Status::Optimal;
    r.point = box_point(p.box);
    r.value = objective.constant;
    for (std::size_t j = 0; j < p.box.size(); ++j) {
      const Rational& c = objective.at(j);
      if (c == 0) continue;
      const Bound& b = p.box[j];
      if (c > 0 ? !b.has_hi : !b.has_lo) return {MaxResult::Status::Unbounded, 0, {}};
      r.point[j] = c > 0 ? b.hi : b.lo;
      r.value += c * r.point[j];
    }
    return r;
  }
  ++lp_stats().cgal_calls;
  MaxResult r = cgal_solve(num_vars, closed_bounds(p.box, 0), atoms_of(p.rest), &objective);
  return r;
}

}  // namespace mmca::analysis
