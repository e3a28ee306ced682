// Per-node dynamics of the reachability: affine flows as matrices, nonlinear flows by
// conservative linearisation with a Lagrange remainder, guards in set coordinates, resets.
#include <cmath>
#include <stdexcept>

#include "internal.hpp"
#include "mmca/analysis/reach/rounding.hpp"

namespace mmca::analysis::reach::detail {

namespace {

// The double of an exact rational, if it is one.
std::optional<double> exact_double(const Rational& q) {
  const double d = to_double(q);
  if (to_rational(d) != q) return std::nullopt;
  return d;
}

}  // namespace

std::vector<LinCell> cells_of(const Dnf& dnf, int n, int m) {
  std::vector<LinCell> out;
  if (!dnf.complete) {
    out.push_back(LinCell{{}, {}, false});  // unknown shape: TRUE over-approximates it
    return out;
  }
  for (const Cell& c : dnf.cells) {
    LinCell lc;
    for (const Atom& a : c.atoms) {
      if (a.linear()) {
        lc.atoms.push_back({to_joint(*a.lin, n, m), a.rel});
      } else {
        lc.nonlinear.push_back(a);
        lc.exact = false;
      }
    }
    out.push_back(std::move(lc));
  }
  return out;
}

namespace {

bool build_affine(const NodeModel& nm, NodeDyn& d) {
  for (int i = 0; i < d.n; ++i) {
    const auto& fl = nm.flow[static_cast<std::size_t>(i)];
    if (!fl) return false;
    for (int j = 0; j < d.n + d.m; ++j) {
      const auto v = exact_double(fl->at(static_cast<std::size_t>(j)));
      if (!v) return false;
      if (j < d.n)
        d.a(i, j) = *v;
      else
        d.b(i, j - d.n) = *v;
    }
    const auto c = exact_double(fl->constant);
    if (!c) return false;
    d.a(i, d.n + 1) = *c;
  }
  // B (u_c + w) = B u_c + B w: the constant part of the inputs goes into the constant column,
  // computed with its rounding bounded: if it is not exact, the node takes the nonlinear path.
  for (int i = 0; i < d.n; ++i) {
    double s = d.a(i, d.n + 1);
    for (int k = 0; k < d.m; ++k) {
      const double p = d.b(i, k) * d.u_center[k];
      if (std::fma(d.b(i, k), d.u_center[k], -p) != 0) return false;
      const double t = s + p;
      if ((t - s) - p != 0) return false;  // inexact sum (a simple but sufficient test)
      s = t;
    }
    d.a(i, d.n + 1) = s;
  }
  return true;
}

void build_nonlinear(const ir::Node& node, NodeDyn& d) {
  d.f.assign(static_cast<std::size_t>(d.n), ir::make_const(0.0));
  for (const ir::Flow& fl : node.flows) d.f[static_cast<std::size_t>(fl.var)] = fl.rhs;
  const int k = d.n + d.m;
  auto deriv = [&](const ir::Expr& e, int j) {
    return j < d.n ? ir::derivative(e, ir::LeafKind::Var, j)
                   : ir::derivative(e, ir::LeafKind::Input, j - d.n);
  };
  d.jac.assign(static_cast<std::size_t>(d.n), {});
  d.hess.assign(static_cast<std::size_t>(d.n), {});
  for (int i = 0; i < d.n; ++i) {
    auto& row = d.jac[static_cast<std::size_t>(i)];
    auto& h = d.hess[static_cast<std::size_t>(i)];
    for (int j = 0; j < k; ++j) row.push_back(deriv(d.f[static_cast<std::size_t>(i)], j));
    h.assign(static_cast<std::size_t>(k), {});
    for (int j = 0; j < k; ++j)
      for (int l = 0; l < k; ++l)
        h[static_cast<std::size_t>(j)].push_back(deriv(row[static_cast<std::size_t>(j)], l));
  }
}

void build_resets(const ir::Node& node, const NodeModel& nm, NodeDyn& d) {
  d.reset = IntervalMatrix::point(Eigen::MatrixXd::Identity(d.dim, d.dim));
  for (std::size_t e = 0; e < node.entry.size(); ++e) {
    const int i = node.entry[e].var;
    const auto& r = nm.reset[static_cast<std::size_t>(i)];
    bool exact = r.has_value();
    if (exact)
      for (int j = 0; j <= d.n && exact; ++j)
        exact =
            exact_double(j < d.n ? r->at(static_cast<std::size_t>(j)) : r->constant).has_value();
    if (!exact) {
      d.nonlinear_resets.push_back(static_cast<int>(e));
      continue;
    }
    d.reset.mid.row(i).setZero();
    for (int j = 0; j < d.n; ++j)
      d.reset.mid(i, j) = *exact_double(r->at(static_cast<std::size_t>(j)));
    d.reset.mid(i, d.n + 1) = *exact_double(r->constant);
  }
}

}  // namespace

LinExpr to_joint(const LinExpr& e, int n, int m) {
  LinExpr out;
  out.constant = e.constant;
  for (int j = 0; j < n + m; ++j) {
    const Rational& c = e.at(static_cast<std::size_t>(j));
    if (c == 0) continue;
    out.add_term(static_cast<std::size_t>(j < n ? j : j + 2), c);
  }
  return out;
}

std::vector<NodeDyn> build_dynamics(const ir::Program& program, const ProgramModel& model) {
  std::vector<NodeDyn> out;
  const int n = static_cast<int>(program.variables.size());
  for (std::size_t ni = 0; ni < program.nodes.size(); ++ni) {
    const ir::Node& node = program.nodes[ni];
    const NodeModel& nm = model.nodes[ni];
    NodeDyn d;
    d.n = n;
    d.m = static_cast<int>(node.inputs.size());
    d.dim = n + 2;
    d.a = Eigen::MatrixXd::Zero(d.dim, d.dim);
    d.a(n, n + 1) = 1.0;  // t' = 1
    d.b = Eigen::MatrixXd::Zero(d.dim, d.m);
    d.u_center.resize(d.m);
    d.u_radius.resize(d.m);
    for (int k = 0; k < d.m; ++k) {
      const ir::Range& r = node.inputs[static_cast<std::size_t>(k)].range;
      const Box b(Eigen::VectorXd::Constant(1, r.lo), Eigen::VectorXd::Constant(1, r.hi));
      d.u_center[k] = b.center()[0];
      d.u_radius[k] = b.radius()[0];
    }
    d.affine = build_affine(nm, d);
    if (!d.affine) build_nonlinear(node, d);
    for (std::size_t e = 0; e < node.events.size(); ++e) {
      EventDyn ed;
      ed.event = static_cast<int>(e);
      const EventModel& em = nm.events[e];
      ed.guarded = em.guarded;
      if (em.transition >= 0)
        ed.target = em.target;
      else if (node.events[e].fault)
        ed.target = kFaultStopTarget;  // a terminal, not ignored
      if (em.guarded) ed.guard = cells_of(em.guard, n, d.m);
      if (node.events[e].guard) ed.guard_expr = *node.events[e].guard;
      d.events.push_back(std::move(ed));
    }
    Dnf stay;
    stay.cells.emplace_back();  // TRUE
    for (std::size_t e = 0; e < node.events.size(); ++e)
      if (d.events[e].guarded && d.events[e].target != -2)
        stay = conjoin(stay, nm.events[e].not_guard);
    d.stay_known = stay.complete;
    if (stay.complete) d.stay = cells_of(stay, n, d.m);
    build_resets(node, nm, d);
    d.still.assign(static_cast<std::size_t>(n), false);
    d.kept.assign(static_cast<std::size_t>(n), true);
    for (int i = 0; i < n; ++i) {
      d.still[static_cast<std::size_t>(i)] =
          d.affine && d.a.row(i).isZero(0) && (d.m == 0 || d.b.row(i).isZero(0));
      bool unit = d.reset.rad.row(i).isZero(0);
      for (int j = 0; j < d.dim && unit; ++j) unit = d.reset.mid(i, j) == (i == j ? 1.0 : 0.0);
      d.kept[static_cast<std::size_t>(i)] = unit;
    }
    for (int e : d.nonlinear_resets)
      d.kept[static_cast<std::size_t>(node.entry[static_cast<std::size_t>(e)].var)] = false;
    for (const ir::RangeReset& r : node.entry_ranges)
      d.kept[static_cast<std::size_t>(r.var)] = false;
    out.push_back(std::move(d));
  }
  return out;
}

Zonotope joint(const Zonotope& z, const NodeDyn& d) {
  if (d.m == 0) return z;
  Eigen::VectorXd c(d.dim + d.m);
  c << z.center(), d.u_center;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(d.dim + d.m, z.num_generators() + d.m);
  g.topLeftCorner(d.dim, z.num_generators()) = z.generators();
  for (int k = 0; k < d.m; ++k) g(d.dim + k, z.num_generators() + k) = d.u_radius[k];
  return Zonotope(c, g);
}

IBox interval_box(const Box& jb, const NodeDyn& d) {
  IBox b;
  for (int i = 0; i < d.n; ++i) b.x.push_back({jb.lo()[i], jb.hi()[i]});
  for (int k = 0; k < d.m; ++k) {
    const double lo = d.u_center[k] - d.u_radius[k], hi = d.u_center[k] + d.u_radius[k];
    b.u.push_back({round_down(lo), round_up(hi)});
  }
  return b;
}

namespace {

struct Linearised {
  Eigen::MatrixXd a;     // dim x dim: J(c) and the constant f(c) - J x_c in column n + 1
  Eigen::MatrixXd b;     // dim x (m + n): inputs, then the linearisation error (identity rows)
  Eigen::VectorXd r;     // radii of those inputs
  Eigen::MatrixXd jrad;  // n x k: radius of the interval evaluation of J(c)
  Eigen::VectorXd crad;  // n: rounding of f(c) and of the constant
};

// The linear model at c = (x_c, u_c): f(z) = f(c) + J(c) (z - c) + err(z), every rounding of the
// model itself bounded in jrad / crad (added to the error bound).
Linearised linear_model(const NodeDyn& d, const Eigen::VectorXd& xc) {
  const int n = d.n, m = d.m, k = n + m;
  std::vector<ir::Interval> px, pu;
  for (int i = 0; i < n; ++i) px.push_back({xc[i], xc[i]});
  for (int j = 0; j < m; ++j) pu.push_back({d.u_center[j], d.u_center[j]});
  const ir::IntervalBox at_c{px, pu};
  Linearised lin;
  lin.a = Eigen::MatrixXd::Zero(d.dim, d.dim);
  lin.a(n, n + 1) = 1.0;
  lin.b = Eigen::MatrixXd::Zero(d.dim, m + n);
  lin.r = Eigen::VectorXd::Zero(m + n);
  lin.jrad = Eigen::MatrixXd::Zero(n, k);
  lin.crad = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    const ir::Interval fc = ir::eval_interval(d.f[static_cast<std::size_t>(i)], at_c);
    if (fc.empty() || !std::isfinite(fc.lo) || !std::isfinite(fc.hi))
      throw std::domain_error("flow undefined at the linearisation point");
    double rem = round_up(fc.hi - fc.mid()) + round_up(fc.mid() - fc.lo);
    double cst = fc.mid(), mag = std::fabs(fc.mid());
    for (int j = 0; j < k; ++j) {
      const ir::Interval jv =
          ir::eval_interval(d.jac[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)], at_c);
      if (jv.empty() || !std::isfinite(jv.lo) || !std::isfinite(jv.hi))
        throw std::domain_error("Jacobian undefined at the linearisation point");
      const double mid = jv.mid();
      lin.jrad(i, j) = round_up(std::max(jv.hi - mid, mid - jv.lo));
      if (j < n) {
        lin.a(i, j) = mid;
        cst -= mid * xc[j];  // f(c) - J x_c
        mag += std::fabs(mid * xc[j]);
      } else {
        lin.b(i, j - n) = mid;
      }
    }
    lin.crad[i] = inflate(rem + gamma(2 * k + 2) * mag, 4);
    lin.a(i, n + 1) = cst;
    lin.b(i, m + i) = 1.0;
  }
  for (int j = 0; j < m; ++j) lin.r[j] = d.u_radius[j];
  return lin;
}

// Bounds of err(z) over the set `s` (a zonotope of states that contains c): the Lagrange form
// 1/2 (z - c)^T H(xi) (z - c), H over the interval hull of s, evaluated on the zonotope itself
// (z - c = G e, e in [-1, 1]^p: 1/2 e^T Q e with Q = G^T H G, e_j^2 in [0, 1], e_j e_l in
// [-1, 1]), which is much tighter than the box bound when the set is thin and slanted.
Box error_bound(const NodeDyn& d, const Eigen::VectorXd& xc, const Linearised& lin,
                const Zonotope& s) {
  const int n = d.n, m = d.m, k = n + m;
  const Zonotope sr = s.reduce(2);
  const Box hull = s.interval_hull();
  const IBox eb = interval_box(hull, d);
  const ir::IntervalBox over{eb.x, eb.u};
  const Eigen::Index p = sr.num_generators();
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(k, p + 1 + m);
  g.topLeftCorner(n, p) = sr.generators().topRows(n);
  g.block(0, p, n, 1) = sr.center().head(n) - xc;  // the offset of the centres, as e_0 in [-1, 1]
  for (int j = 0; j < m; ++j) g(n + j, p + 1 + j) = d.u_radius[j];
  // the rounding of the offset column is covered by widening its entries by one ulp each way
  for (int i = 0; i < n; ++i)
    g(i, p) = std::fabs(g(i, p)) == 0 ? 0 : inflate(std::fabs(g(i, p)), 2);
  Eigen::VectorXd dev(k);
  for (int j = 0; j < n; ++j)
    dev[j] = round_up(std::max(round_up(hull.hi()[j] - xc[j]), round_up(xc[j] - hull.lo()[j])));
  for (int j = 0; j < m; ++j) dev[n + j] = d.u_radius[j];
  const IntervalMatrix gt = IntervalMatrix::point(g.transpose()), gm = IntervalMatrix::point(g);
  const Eigen::Index q = g.cols();
  Box e(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
  for (int i = 0; i < n; ++i) {
    IntervalMatrix h{Eigen::MatrixXd::Zero(k, k), Eigen::MatrixXd::Zero(k, k)};
    for (int j = 0; j < k; ++j)
      for (int l = 0; l < k; ++l) {
        const ir::Interval v =
            ir::eval_interval(d.hess[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]
                                    [static_cast<std::size_t>(l)],
                              over);
        if (v.empty() || !std::isfinite(v.lo) || !std::isfinite(v.hi))
          throw std::domain_error("second derivative unbounded over the enclosure");
        h.mid(j, l) = v.mid();
        h.rad(j, l) = round_up(std::max(v.hi - v.mid(), v.mid() - v.lo));
      }
    const IntervalMatrix qm = gt * h * gm;
    double bias = 0, rad = 0, mag = 0;
    for (Eigen::Index j = 0; j < q; ++j) {
      bias += 0.25 * qm.mid(j, j);
      mag += std::fabs(qm.mid(j, j));
      rad += 0.25 * std::fabs(qm.mid(j, j)) + 0.5 * qm.rad(j, j);
      for (Eigen::Index l = j + 1; l < q; ++l)
        rad += 0.5 * (std::fabs(qm.mid(j, l) + qm.mid(l, j)) + qm.rad(j, l) + qm.rad(l, j));
    }
    const int terms = static_cast<int>(q * q + 2 * q + 4);
    rad = inflate(rad + gamma(terms) * (mag + rad), terms);
    for (int j = 0; j < k; ++j) rad += lin.jrad(i, j) * dev[j];
    rad = inflate(rad + lin.crad[i], k + 2);
    e.lo()[i] = round_down(bias - rad);
    e.hi()[i] = round_up(bias + rad);
  }
  return e;
}

}  // namespace

// Althoff's conservative linearisation (2008): guess a box E of the linearisation error, take
// it as a bounded input of the linear model, and accept the step when the error over the
// resulting segment lies strictly inside E (then no trajectory can leave the segment: a first
// exit would need an error outside E). `hint` carries the last accepted E to the next step.
std::optional<StepResult> nonlinear_step(const NodeDyn& d, const Zonotope& x, double delta,
                                         int order, int terms, double& taken, Box& hint) {
  const int n = d.n, m = d.m;
  const Eigen::VectorXd xc = x.center().head(n);
  Linearised lin;
  try {
    lin = linear_model(d, xc);
  } catch (const std::domain_error&) {
    return std::nullopt;
  }
  for (int halvings = 0; halvings <= 6; ++halvings, delta *= 0.5) {
    Box guess = hint.dim() == n ? hint : Box(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
    for (int it = 0; it < 8; ++it) {
      Linearised model = lin;
      for (int i = 0; i < n; ++i) {
        // the guess as constant (its centre) + input (its radius); the sum's rounding widens it
        const double c = 0.5 * (guess.lo()[i] + guess.hi()[i]);
        const double sum = model.a(i, n + 1) + c;
        model.a(i, n + 1) = sum;
        const double slack = kUnitRoundoff * (std::fabs(sum) + std::fabs(c)) * 4;
        model.r[m + i] = round_up(std::max(guess.hi()[i] - c, c - guess.lo()[i]) + slack);
      }
      StepOperators ops;
      Box err;
      StepResult r;
      try {
        ops = step_operators(model.a, model.b, model.r, delta, terms);
        r = advance(ops, x, order);
        err = error_bound(d, xc, lin, r.segment);
      } catch (const std::domain_error&) {
        break;
      }
      bool inside = true;
      for (int i = 0; i < n && inside; ++i)
        inside = guess.lo()[i] < err.lo()[i] && err.hi()[i] < guess.hi()[i];
      if (inside) {
        taken = delta;
        // the next step starts from this step's error (not the guess: guesses only grow)
        hint = err.enlarged((0.1 * (err.hi() - err.lo())).array() + 1e-12);
        return r;
      }
      // grow: the hull of both, and a fifth of the error's width (plus a floor) on each side
      guess = guess.hull(err).enlarged((0.2 * (err.hi() - err.lo())).array() + 1e-12);
    }
    hint = Box(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
  }
  return std::nullopt;
}

namespace {
// The pre-state box after the range resets: x_r IN [lo, hi] takes the hull of [lo, hi] over the
// box (an interval evaluation: sound, and exact for constant bounds). Sets `may_be_empty` where
// lo > hi is possible on the box.
Box after_ranges(const ir::Program& program, const ir::Node& node, const Box& pre,
                 bool& may_be_empty) {
  if (node.entry_ranges.empty()) return pre;
  std::vector<ir::Interval> xs;
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(program.variables.size()); ++i)
    xs.push_back({pre.lo()[i], pre.hi()[i]});
  const ir::IntervalBox box{xs, {}};
  Box mid = pre;
  for (const ir::RangeReset& r : node.entry_ranges) {
    const ir::Interval lo = ir::eval_interval(r.lo, box), hi = ir::eval_interval(r.hi, box);
    if (lo.empty() || hi.empty() || !std::isfinite(lo.lo) || !std::isfinite(hi.hi))
      throw std::domain_error("the ENTRY range of " +
                              program.variables[static_cast<std::size_t>(r.var)].name +
                              " is unbounded or undefined on the entry set");
    if (lo.hi > hi.lo) may_be_empty = true;  // some pre-state may have lo > hi
    mid.lo()[r.var] = std::min(lo.lo, hi.hi);
    mid.hi()[r.var] = std::max(lo.lo, hi.hi);
  }
  return mid;
}
}  // namespace

Zonotope apply_reset(const ir::Program& program, const NodeDyn& target, int target_index,
                     const Box& pre_box, bool* range_may_be_empty) {
  const ir::Node& node = program.nodes[static_cast<std::size_t>(target_index)];
  bool may_be_empty = false;
  const Box pre = after_ranges(program, node, pre_box, may_be_empty);
  if (range_may_be_empty) *range_may_be_empty = may_be_empty;
  Zonotope z = Zonotope::from_box(pre).linear_map(target.reset);
  if (target.nonlinear_resets.empty()) return z;
  std::vector<ir::Interval> xs;
  xs.reserve(static_cast<std::size_t>(target.n));
  for (int i = 0; i < target.n; ++i) xs.push_back({pre.lo()[i], pre.hi()[i]});
  Eigen::VectorXd c = z.center();
  Eigen::MatrixXd g = z.generators();
  std::vector<std::pair<int, ir::Interval>> values;
  for (int e : target.nonlinear_resets) {
    const ir::Reset& r = node.entry[static_cast<std::size_t>(e)];
    const ir::Interval v = ir::eval_interval(r.value, ir::IntervalBox{xs, {}});
    if (v.empty() || !std::isfinite(v.lo) || !std::isfinite(v.hi))
      throw std::domain_error("entry reset of " +
                              program.variables[static_cast<std::size_t>(r.var)].name +
                              " is unbounded or undefined on the entry set");
    values.emplace_back(r.var, v);
  }
  Eigen::MatrixXd extra = Eigen::MatrixXd::Zero(z.dim(), static_cast<Eigen::Index>(values.size()));
  for (std::size_t k = 0; k < values.size(); ++k) {
    const auto& [i, v] = values[k];
    const Box b(Eigen::VectorXd::Constant(1, v.lo), Eigen::VectorXd::Constant(1, v.hi));
    g.row(i).setZero();
    c[i] = b.center()[0];
    extra(i, static_cast<Eigen::Index>(k)) = b.radius()[0];
  }
  Eigen::MatrixXd all(z.dim(), g.cols() + extra.cols());
  all << g, extra;
  return Zonotope(c, all);
}

}  // namespace mmca::analysis::reach::detail
