// Zonotopes (zonotope.hpp). Every floating-point result is followed by an error box built from
// the a-priori bounds of rounding.hpp, so that the returned set contains the exact one.
#include "mmca/analysis/reach/zonotope.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mmca::analysis::reach {

namespace {

// Appends the diagonal generators diag(e) for the rows with e_i > 0.
Eigen::MatrixXd with_error_box(const Eigen::MatrixXd& g, const Eigen::VectorXd& e) {
  Eigen::Index extra = 0;
  for (Eigen::Index i = 0; i < e.size(); ++i) extra += e[i] > 0;
  if (extra == 0) return g;
  Eigen::MatrixXd out(g.rows(), g.cols() + extra);
  out.leftCols(g.cols()) = g;
  Eigen::Index k = g.cols();
  for (Eigen::Index i = 0; i < e.size(); ++i)
    if (e[i] > 0) {
      out.col(k).setZero();
      out(i, k++) = e[i];
    }
  return out;
}

// sum_j |g_j| per row, as an upper bound.
Eigen::VectorXd abs_row_sums(const Eigen::MatrixXd& g) {
  Eigen::VectorXd s = g.cwiseAbs().rowwise().sum();
  return inflate(s, static_cast<int>(g.cols()) + 1);
}

}  // namespace

Zonotope::Zonotope(Eigen::VectorXd center, Eigen::MatrixXd generators)
    : c_(std::move(center)), G_(std::move(generators)) {
  if (G_.rows() != c_.size()) G_.resize(c_.size(), 0);
}

Zonotope Zonotope::from_box(const Box& box) {
  const Eigen::VectorXd c = box.center(), r = box.radius();
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) k += r[i] > 0;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(box.dim(), k);
  k = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i)
    if (r[i] > 0) g(i, k++) = r[i];
  return Zonotope(c, g);
}

double Zonotope::order() const {
  return dim() == 0 ? 0.0 : static_cast<double>(num_generators()) / static_cast<double>(dim());
}

// d.c + sum_j |d.g_j|: n + p + 1 terms, each a dot product of length n.
double Zonotope::support(const Eigen::VectorXd& d) const {
  const Eigen::VectorXd dg = G_.transpose() * d;
  const double value = d.dot(c_) + dg.cwiseAbs().sum();
  const Eigen::VectorXd ad = d.cwiseAbs();
  const double mag = ad.dot(c_.cwiseAbs()) + (G_.cwiseAbs().transpose() * ad).sum();
  const int n = static_cast<int>(dim()), p = static_cast<int>(num_generators());
  const double err = inflate(gamma(n + p + 2) * inflate(mag, 2 * n + p + 2), 2);
  return round_up(value + err);
}

Box Zonotope::interval_hull() const {
  const Eigen::VectorXd r = abs_row_sums(G_);
  Box b(c_ - r, c_ + r);
  for (Eigen::Index i = 0; i < dim(); ++i) {
    b.lo()[i] = round_down(b.lo()[i]);
    b.hi()[i] = round_up(b.hi()[i]);
  }
  return b;
}

// |fl(M c) - M c| + sum_j |fl(M g_j) - M g_j| <= gamma(n) |M| (|c| + sum_j |g_j|).
Zonotope Zonotope::linear_map(const Eigen::MatrixXd& m) const {
  const int n = static_cast<int>(m.cols());
  const Eigen::VectorXd mag = m.cwiseAbs() * (c_.cwiseAbs() + abs_row_sums(G_));
  const Eigen::VectorXd err = inflate(gamma(n) * inflate(mag, 2 * n + 2), 2);
  return Zonotope(m * c_, with_error_box(m * G_, err));
}

Zonotope Zonotope::linear_map(const IntervalMatrix& m) const {
  Zonotope z = linear_map(m.mid);
  const int n = static_cast<int>(m.cols());
  const Eigen::VectorXd extra = inflate(m.rad * (c_.cwiseAbs() + abs_row_sums(G_)), 2 * n + 2);
  z.G_ = with_error_box(z.G_, extra);
  return z;
}

Zonotope Zonotope::minkowski_sum(const Zonotope& other) const {
  Eigen::MatrixXd g(dim(), num_generators() + other.num_generators());
  g << G_, other.G_;
  const Eigen::VectorXd c = c_ + other.c_;
  const Eigen::VectorXd err = inflate(kUnitRoundoff * c.cwiseAbs(), 2);
  return Zonotope(c, with_error_box(g, err));
}

Zonotope Zonotope::minkowski_sum(const Box& box) const {
  return minkowski_sum(from_box(box));
}

// Girard 2005, Prop. 4 (convex hull of Z and Phi Z with matched generators). The halved sums
// and differences are computed in floating point; their rounding is bounded by
// u (|c_z| + |c_w| + sum |g_z| + sum |g_w|) per coordinate, added as a box.
Zonotope Zonotope::convex_hull(const Zonotope& w) const {
  const Eigen::Index p = std::max(num_generators(), w.num_generators());
  Eigen::MatrixXd gz = Eigen::MatrixXd::Zero(dim(), p), gw = Eigen::MatrixXd::Zero(dim(), p);
  gz.leftCols(num_generators()) = G_;
  gw.leftCols(w.num_generators()) = w.G_;
  Eigen::MatrixXd g(dim(), 2 * p + 1);
  g << 0.5 * (gz + gw), 0.5 * (c_ - w.c_), 0.5 * (gz - gw);
  const Eigen::VectorXd mag = c_.cwiseAbs() + w.c_.cwiseAbs() + abs_row_sums(gz) + abs_row_sums(gw);
  const Eigen::VectorXd err = inflate(2.0 * kUnitRoundoff * mag, 4);
  return Zonotope(0.5 * (c_ + w.c_), with_error_box(g, err));
}

Zonotope Zonotope::reduce(int order) const {
  const Eigen::Index n = dim(), p = num_generators();
  if (order < 1) order = 1;
  if (p <= n * order) return *this;
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(p));
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<double> score(static_cast<std::size_t>(p));
  for (Eigen::Index j = 0; j < p; ++j)
    score[static_cast<std::size_t>(j)] =
        G_.col(j).lpNorm<1>() - G_.col(j).lpNorm<Eigen::Infinity>();
  std::sort(idx.begin(), idx.end(), [&](Eigen::Index a, Eigen::Index b) {
    return score[static_cast<std::size_t>(a)] > score[static_cast<std::size_t>(b)];
  });
  const Eigen::Index keep = n * (order - 1);
  Eigen::MatrixXd kept(n, keep), boxed(n, p - keep);
  for (Eigen::Index j = 0; j < keep; ++j) kept.col(j) = G_.col(idx[static_cast<std::size_t>(j)]);
  for (Eigen::Index j = keep; j < p; ++j)
    boxed.col(j - keep) = G_.col(idx[static_cast<std::size_t>(j)]);
  const Eigen::VectorXd r = abs_row_sums(boxed);
  return Zonotope(c_, with_error_box(kept, r));
}

std::optional<Zonotope> Zonotope::intersect_halfspace(const Eigen::VectorXd& a, double b) const {
  if (support_min(a) > b) return std::nullopt;
  if (support(a) <= b) return *this;
  const Eigen::VectorXd s = G_.transpose() * a;
  Eigen::Index k = 0;
  s.cwiseAbs().maxCoeff(&k);
  if (!(std::fabs(s[k]) > 0)) return *this;
  // beta_k sign(s_k) |s_k| <= b - a.c + sum_{j != k} |s_j|  =>  sign(s_k) beta_k <= m.
  Zonotope rest(c_, G_);
  rest.G_.col(k).setZero();
  const double num = b - rest.support_min(a);  // >= b - inf over the other generators
  // upper bound of num / |s_k|: |s_k| is a dot product, take its lower bound
  const int n = static_cast<int>(dim());
  const double sk_lo =
      std::fabs(s[k]) - inflate(gamma(n) * (G_.col(k).cwiseAbs().dot(a.cwiseAbs())), n + 2);
  if (!(sk_lo > 0)) return *this;
  const double m = round_up(round_up(num) / sk_lo);
  if (m >= 1) return *this;
  if (m < -1) return std::nullopt;
  // beta' = sign(s_k) beta_k in [-1, m]: centre c - sign g_k (1 - m)/2, generator g_k (1 + m)/2
  const double sign = s[k] > 0 ? 1.0 : -1.0;
  const double shift = 0.5 * (1.0 - m), width = 0.5 * (1.0 + m);
  Zonotope z(c_ - sign * shift * G_.col(k), G_);
  z.G_.col(k) = width * G_.col(k);
  const Eigen::VectorXd err =
      inflate(4.0 * kUnitRoundoff * (c_.cwiseAbs() + 2.0 * G_.col(k).cwiseAbs()), 6);
  z.G_ = with_error_box(z.G_, err);
  return z;
}

// The projected generators, each turned into the upper half-plane and sorted by angle, walked
// once forwards and once backwards from the lowest point (the classic zonogon construction).
std::vector<Eigen::Vector2d> Zonotope::polygon(Eigen::Index i, Eigen::Index j) const {
  std::vector<Eigen::Vector2d> gens;
  for (Eigen::Index k = 0; k < num_generators(); ++k) {
    Eigen::Vector2d g(G_(i, k), G_(j, k));
    if (g.norm() == 0) continue;
    if (g.y() < 0 || (g.y() == 0 && g.x() < 0)) g = -g;
    gens.push_back(g);
  }
  std::sort(gens.begin(), gens.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return std::atan2(a.y(), a.x()) < std::atan2(b.y(), b.x());
  });
  Eigen::Vector2d p(c_[i], c_[j]);
  for (const auto& g : gens) p -= g;  // the lowest vertex
  std::vector<Eigen::Vector2d> out;
  out.reserve(2 * gens.size() + 1);
  out.push_back(p);
  for (const auto& g : gens) out.push_back(p += 2 * g);
  for (const auto& g : gens) out.push_back(p -= 2 * g);
  out.pop_back();  // back at the start
  return out;
}

}  // namespace mmca::analysis::reach
