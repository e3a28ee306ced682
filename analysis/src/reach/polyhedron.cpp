// Polyhedra and zonotope/polyhedron questions by the exact LP (polyhedron.hpp).
#include "mmca/analysis/reach/polyhedron.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mmca/analysis/reach/rounding.hpp"

namespace mmca::analysis::reach {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

LinExpr direction(const Eigen::VectorXd& d) {
  LinExpr e;
  for (Eigen::Index i = 0; i < d.size(); ++i)
    if (d[i] != 0) e.add_term(static_cast<std::size_t>(i), to_rational(d[i]));
  return e;
}

// Nearest double of q moved one ulp outward (to_double rounds to nearest: within half an ulp).
double up_of(const Rational& q) {
  return round_up(to_double(q));
}
double down_of(const Rational& q) {
  return round_down(to_double(q));
}

// The affine form e(c + G b) over b.
LinExpr in_generators(const LinExpr& e, const Zonotope& z) {
  LinExpr out;
  out.constant = e.constant;
  const Eigen::Index n = z.dim(), p = z.num_generators();
  std::vector<Rational> a(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    a[static_cast<std::size_t>(i)] = e.at(static_cast<std::size_t>(i));
  for (Eigen::Index i = 0; i < n; ++i)
    if (a[static_cast<std::size_t>(i)] != 0)
      out.constant += a[static_cast<std::size_t>(i)] * to_rational(z.center()[i]);
  for (Eigen::Index j = 0; j < p; ++j) {
    Rational s = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Rational& ai = a[static_cast<std::size_t>(i)];
      const double g = z.generators()(i, j);
      if (ai != 0 && g != 0) s += ai * to_rational(g);
    }
    if (s != 0) out.add_term(static_cast<std::size_t>(j), s);
  }
  return out;
}

std::vector<LinAtom> unit_box(Eigen::Index p) {
  std::vector<LinAtom> box;
  for (Eigen::Index j = 0; j < p; ++j) {
    LinExpr hi = lin_var(static_cast<std::size_t>(j)), lo = -lin_var(static_cast<std::size_t>(j));
    hi.constant = -1;
    lo.constant = -1;
    box.push_back({std::move(hi), Rel::Le});
    box.push_back({std::move(lo), Rel::Le});
  }
  return box;
}

enum class Side { Inside, Outside, Straddle };

// A sound floating-point classification of Z against `e rel 0` when e's coefficients are
// doubles (the IR's usually are): the support bounds of zonotope.hpp are outward rounded, so
// Inside / Outside are proofs; Straddle (or inexact coefficients) leaves it to the exact path.
Side quick_side(const LinAtom& atom, const Zonotope& z) {
  const Eigen::Index n = z.dim();
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
  for (const LinTerm& t : atom.e.terms()) {
    if (static_cast<Eigen::Index>(t.var) >= n) return Side::Straddle;
    const double d = t.c.get_d();
    if (to_rational(d) != t.c) return Side::Straddle;
    a[static_cast<Eigen::Index>(t.var)] = d;
  }
  const double c = atom.e.constant.get_d();
  if (to_rational(c) != atom.e.constant) return Side::Straddle;
  const double hi = round_up(z.support(a) + c), lo = round_down(z.support_min(a) + c);
  switch (atom.rel) {
    case Rel::Le:
      return hi <= 0 ? Side::Inside : lo > 0 ? Side::Outside : Side::Straddle;
    case Rel::Lt:
      return hi < 0 ? Side::Inside : lo >= 0 ? Side::Outside : Side::Straddle;
    case Rel::Eq:
      return (lo > 0 || hi < 0)     ? Side::Outside
             : (lo == 0 && hi == 0) ? Side::Inside
                                    : Side::Straddle;
  }
  return Side::Straddle;
}

}  // namespace

Polyhedron::Polyhedron(Eigen::Index n, std::vector<LinAtom> atoms)
    : n_(n), atoms_(std::move(atoms)) {}

Polyhedron Polyhedron::from_box(const Box& box) {
  std::vector<LinAtom> atoms;
  for (Eigen::Index i = 0; i < box.dim(); ++i) {
    LinExpr hi = lin_var(static_cast<std::size_t>(i)), lo = -lin_var(static_cast<std::size_t>(i));
    hi.constant = -to_rational(box.hi()[i]);
    lo.constant = to_rational(box.lo()[i]);
    atoms.push_back({std::move(hi), Rel::Le});
    atoms.push_back({std::move(lo), Rel::Le});
  }
  return Polyhedron(box.dim(), std::move(atoms));
}

bool Polyhedron::is_empty() const {
  return !find_point(static_cast<int>(n_), atoms_).feasible;
}

double Polyhedron::support(const Eigen::VectorXd& d) const {
  const MaxResult r = maximize(static_cast<int>(n_), atoms_, direction(d));
  if (r.status == MaxResult::Status::Infeasible) return -kInf;
  if (r.status == MaxResult::Status::Unbounded) return kInf;
  return up_of(r.value);
}

Box Polyhedron::interval_hull() const {
  Box b = Box::empty(n_);
  for (Eigen::Index i = 0; i < n_; ++i) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n_);
    e[i] = 1;
    b.hi()[i] = support(e);
    b.lo()[i] = -support(-e);
  }
  return b;
}

bool Polyhedron::contains(const Eigen::VectorXd& x) const {
  std::vector<Rational> w;
  for (Eigen::Index i = 0; i < x.size(); ++i) w.push_back(to_rational(x[i]));
  for (const LinAtom& a : atoms_)
    if (!a.holds(w)) return false;
  return true;
}

Rational exact_sup(const LinExpr& e, const Zonotope& z) {
  const LinExpr g = in_generators(e, z);
  Rational s = g.constant;
  for (const LinTerm& t : g.terms()) s += abs(t.c);
  return s;
}

bool holds_on(const LinAtom& atom, const Zonotope& z) {
  const Side side = quick_side(atom, z);
  if (side != Side::Straddle) return side == Side::Inside;
  const Rational s = exact_sup(atom.e, z);
  if (atom.rel == Rel::Lt) return s < 0;
  if (atom.rel == Rel::Le) return s <= 0;
  // e == 0 everywhere: sup e <= 0 and sup -e <= 0
  return s <= 0 && exact_sup(-atom.e, z) <= 0;
}

bool meets(const LinAtom& atom, const Zonotope& z) {
  const Side side = quick_side(atom, z);
  if (side != Side::Straddle) return side == Side::Inside;
  const Rational inf = -exact_sup(-atom.e, z);
  if (atom.rel == Rel::Lt) return inf < 0;
  if (atom.rel == Rel::Le) return inf <= 0;
  return inf <= 0 && exact_sup(atom.e, z) >= 0;
}

std::vector<LinAtom> constraints_in_generators(const Zonotope& z, std::span<const LinAtom> atoms) {
  std::vector<LinAtom> out = unit_box(z.num_generators());
  for (const LinAtom& a : atoms) out.push_back({in_generators(a.e, z), a.rel});
  return out;
}

bool intersects(const Zonotope& z, std::span<const LinAtom> atoms) {
  bool inside = true;
  for (const LinAtom& a : atoms) {
    if (!meets(a, z)) return false;  // cheap refutation by one atom
    inside = inside && holds_on(a, z);
  }
  if (inside) return true;
  const std::vector<LinAtom> c = constraints_in_generators(z, atoms);
  return find_point(static_cast<int>(z.num_generators()), c).feasible;
}

namespace {

// Weak duality for  max e.b + e0  s.t.  S b <= r  (rows k),  -1 <= b <= 1:  for every y >= 0,
//   max <= e0 + y.r + sum_j |e_j - (S^T y)_j|,
// and the best y closes the gap (LP strong duality). y is searched in floating point by exact
// coordinate-wise minimisation (a weighted median per coordinate); the bound of the chosen y is
// then evaluated exactly in rationals, so it is sound whatever the search did.
struct DualProblem {
  std::vector<std::vector<double>> s;  // K x p (approximations, for the search)
  std::vector<double> r;
  std::vector<std::vector<Rational>> s_exact;
  std::vector<Rational> r_exact;
  int p = 0;
};

DualProblem dual_problem(const std::vector<LinAtom>& rows, int p) {
  DualProblem d;
  d.p = p;
  for (const LinAtom& a : rows) {  // a.e(b) rel 0, i.e. lin.b <= -constant
    std::vector<Rational> se(static_cast<std::size_t>(p));
    std::vector<double> sd(static_cast<std::size_t>(p));
    for (int j = 0; j < p; ++j) {
      se[static_cast<std::size_t>(j)] = a.e.at(static_cast<std::size_t>(j));
      sd[static_cast<std::size_t>(j)] = se[static_cast<std::size_t>(j)].get_d();
    }
    d.s_exact.push_back(std::move(se));
    d.s.push_back(std::move(sd));
    d.r_exact.emplace_back(-a.e.constant);
    d.r.push_back(d.r_exact.back().get_d());
    if (a.rel == Rel::Eq) {  // both directions
      std::vector<Rational> neg = d.s_exact.back();
      for (Rational& q : neg) q = -q;
      std::vector<double> nd = d.s.back();
      for (double& v : nd) v = -v;
      d.s_exact.push_back(std::move(neg));
      d.s.push_back(std::move(nd));
      d.r_exact.push_back(a.e.constant);
      d.r.push_back(-d.r.back());
    }
  }
  return d;
}

Rational dual_bound(const DualProblem& d, const std::vector<Rational>& e, const Rational& e0) {
  const std::size_t kk = d.s.size();
  std::vector<double> y(kk, 0.0);
  std::vector<double> w(static_cast<std::size_t>(d.p));
  std::vector<std::pair<double, double>> br;  // (breakpoint, |S_kj|)
  // (S^T y)_j kept up to date as y changes: each step is O(p), not O(K p) (a guard of K atoms
  // would otherwise cost K^2 p per sweep).
  std::vector<double> sty(static_cast<std::size_t>(d.p), 0.0);
  for (int sweep = 0; sweep < 8; ++sweep) {
    for (std::size_t k = 0; k < kk; ++k) {
      for (int j = 0; j < d.p; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        w[jj] = e[jj].get_d() - (sty[jj] - y[k] * d.s[k][jj]);
      }
      // slope of y_k r_k + sum_j |w_j - y_k s_kj| at 0+, then +2|s_kj| at each breakpoint
      double slope = d.r[k];
      br.clear();
      for (int j = 0; j < d.p; ++j) {
        const double skj = d.s[k][static_cast<std::size_t>(j)], wj = w[static_cast<std::size_t>(j)];
        if (skj == 0) continue;
        const double bp = wj / skj;
        if (bp > 0) {
          slope -= std::fabs(skj);
          br.emplace_back(bp, std::fabs(skj));
        } else {
          slope += std::fabs(skj);
        }
      }
      double best = 0;
      if (slope < 0) {
        std::sort(br.begin(), br.end());
        for (const auto& [bp, mag] : br) {
          best = bp;
          slope += 2 * mag;
          if (slope >= 0) break;
        }
      }
      for (int j = 0; j < d.p; ++j)
        sty[static_cast<std::size_t>(j)] += (best - y[k]) * d.s[k][static_cast<std::size_t>(j)];
      y[k] = best;
    }
  }
  Rational bound = e0;
  std::vector<Rational> yq(kk);
  for (std::size_t k = 0; k < kk; ++k) {
    yq[k] = to_rational(y[k]);
    bound += yq[k] * d.r_exact[k];
  }
  for (int j = 0; j < d.p; ++j) {
    Rational v = e[static_cast<std::size_t>(j)];
    for (std::size_t k = 0; k < kk; ++k)
      if (yq[k] != 0) v -= yq[k] * d.s_exact[k][static_cast<std::size_t>(j)];
    bound += abs(v);
  }
  return bound;
}

}  // namespace

std::optional<Box> intersection_hull(const Zonotope& z, std::span<const LinAtom> atoms) {
  bool inside = true;
  for (const LinAtom& a : atoms) {
    if (!meets(a, z)) return std::nullopt;
    inside = inside && holds_on(a, z);
  }
  if (inside) return z.interval_hull();
  if (!intersects(z, atoms)) return std::nullopt;
  const int p = static_cast<int>(z.num_generators());
  std::vector<LinAtom> rows;
  for (const LinAtom& a : atoms)
    if (!holds_on(a, z)) rows.push_back({in_generators(a.e, z), a.rel});
  const DualProblem dp = dual_problem(rows, p);
  Box b = z.interval_hull();
  for (Eigen::Index i = 0; i < z.dim(); ++i) {
    std::vector<Rational> e(static_cast<std::size_t>(p)), ne(static_cast<std::size_t>(p));
    bool any = false;
    for (Eigen::Index j = 0; j < p; ++j) {
      const double g = z.generators()(i, j);
      if (g == 0) continue;
      any = true;
      e[static_cast<std::size_t>(j)] = to_rational(g);
      ne[static_cast<std::size_t>(j)] = -e[static_cast<std::size_t>(j)];
    }
    if (!any) continue;
    const Rational c = to_rational(z.center()[i]);
    b.hi()[i] = std::min(b.hi()[i], up_of(dual_bound(dp, e, c)));
    b.lo()[i] = std::max(b.lo()[i], down_of(-dual_bound(dp, ne, -c)));
  }
  return b;
}

}  // namespace mmca::analysis::reach
