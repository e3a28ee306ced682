// Set representations against independent oracles: the support function of small zonotopes
// against the enumeration of their vertices, reductions, hulls, maps and intersections against
// sampled points, boxes and polyhedra against direct evaluation.
#include <catch2/catch.hpp>

#include <random>

#include "mmca/analysis/reach/polyhedron.hpp"
#include "mmca/analysis/reach/zonotope.hpp"

using namespace mmca::analysis;
using namespace mmca::analysis::reach;

namespace {

Zonotope random_zonotope(std::mt19937& rng, int n, int p) {
  std::normal_distribution<double> N(0, 1);
  Eigen::VectorXd c(n);
  Eigen::MatrixXd g(n, p);
  for (int i = 0; i < n; ++i) c[i] = N(rng);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < p; ++j) g(i, j) = N(rng);
  return Zonotope(c, g);
}

// max over the 2^p corner points c + G s, s in {-1, 1}^p (the vertices are among them)
double support_by_vertices(const Zonotope& z, const Eigen::VectorXd& d) {
  const int p = static_cast<int>(z.num_generators());
  double best = -1e300;
  for (int mask = 0; mask < (1 << p); ++mask) {
    Eigen::VectorXd x = z.center();
    for (int j = 0; j < p; ++j) x += ((mask >> j) & 1 ? 1.0 : -1.0) * z.generators().col(j);
    best = std::max(best, d.dot(x));
  }
  return best;
}

Eigen::VectorXd random_point(std::mt19937& rng, const Zonotope& z) {
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::VectorXd b(z.num_generators());
  for (int j = 0; j < b.size(); ++j) b[j] = U(rng);
  return z.center() + z.generators() * b;
}

Eigen::VectorXd random_direction(std::mt19937& rng, int n) {
  std::normal_distribution<double> N(0, 1);
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d[i] = N(rng);
  return d;
}

}  // namespace

TEST_CASE("zonotope support function equals vertex enumeration", "[sets]") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 4, p = 1 + trial % 8;
    const Zonotope z = random_zonotope(rng, n, p);
    const Eigen::VectorXd d = random_direction(rng, n);
    const double exact = support_by_vertices(z, d);
    const double h = z.support(d);
    CHECK(h >= exact);                                   // sound
    CHECK(h <= exact + 1e-12 * (1 + std::fabs(exact)));  // and tight
    CHECK(z.support_min(d) <= -support_by_vertices(z, -d));
  }
}

TEST_CASE("order reduction, convex hull, linear map and Minkowski sum contain the exact sets",
          "[sets]") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + trial % 3;
    const Zonotope z = random_zonotope(rng, n, 3 * n + 2), w = random_zonotope(rng, n, 2);
    const Zonotope red = z.reduce(2);
    CHECK(red.num_generators() <= 2 * n);
    Eigen::MatrixXd m = Eigen::MatrixXd::Random(n, n);
    const Zonotope mz = z.linear_map(m), hull = z.convex_hull(w), sum = z.minkowski_sum(w);
    const Box box = z.interval_hull();
    for (int k = 0; k < 200; ++k) {
      const Eigen::VectorXd x = random_point(rng, z), y = random_point(rng, w);
      const Eigen::VectorXd d = random_direction(rng, n);
      const double lam = std::uniform_real_distribution<double>(0, 1)(rng);
      CHECK(d.dot(x) <= red.support(d));
      CHECK(d.dot(m * x) <= mz.support(d));
      CHECK(d.dot(lam * x + (1 - lam) * y) <= hull.support(d));
      CHECK(d.dot(x + y) <= sum.support(d));
      CHECK(box.contains(x));
    }
  }
}

TEST_CASE("zonotope ∩ halfspace contains every point of the intersection", "[sets]") {
  std::mt19937 rng(13);
  int cut = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 2 + trial % 2;
    const Zonotope z = random_zonotope(rng, n, 4);
    const Eigen::VectorXd a = random_direction(rng, n);
    const double b = a.dot(z.center()) + std::normal_distribution<double>(0, 1)(rng);
    const auto r = z.intersect_halfspace(a, b);
    if (r && r->support(a) < z.support(a) - 1e-9) ++cut;
    for (int k = 0; k < 300; ++k) {
      const Eigen::VectorXd x = random_point(rng, z);
      if (a.dot(x) > b) continue;
      REQUIRE(r.has_value());
      const Eigen::VectorXd d = random_direction(rng, n);
      CHECK(d.dot(x) <= r->support(d));
    }
  }
  CHECK(cut > 0);  // the tightening happens
}

TEST_CASE("polyhedra: exact emptiness, support and the hull of a zonotope ∩ polyhedron", "[sets]") {
  // x + y <= 1, x >= 0, y >= 0 (a triangle)
  auto atom = [](double a, double b, double c) {
    LinExpr e;
    e.add_term(0, to_rational(a));
    e.add_term(1, to_rational(b));
    e.constant = to_rational(c);
    return LinAtom{e, Rel::Le};
  };
  const Polyhedron tri(2, {atom(1, 1, -1), atom(-1, 0, 0), atom(0, -1, 0)});
  CHECK_FALSE(tri.is_empty());
  CHECK_THAT(tri.support(Eigen::Vector2d(1, 2)), Catch::Matchers::WithinRel(2.0, 1e-12));
  const Box hb = tri.interval_hull();
  CHECK_THAT(hb.hi()[0], Catch::Matchers::WithinAbs(1.0, 1e-12));
  CHECK(Polyhedron(2, {atom(1, 0, -1), atom(-1, 0, 2)}).is_empty());  // x <= 1 and x >= 2

  // the square [-1, 1]^2 cut by x = 0.5 (two atoms): y stays in [-1, 1], x is pinned
  const Zonotope sq(Eigen::Vector2d(0, 0), Eigen::Matrix2d::Identity());
  const std::vector<LinAtom> line = {atom(1, 0, -0.5), atom(-1, 0, 0.5)};
  const auto h = intersection_hull(sq, line);
  REQUIRE(h);
  CHECK_THAT(h->lo()[0], Catch::Matchers::WithinAbs(0.5, 1e-12));
  CHECK_THAT(h->hi()[0], Catch::Matchers::WithinAbs(0.5, 1e-12));
  CHECK_THAT(h->hi()[1], Catch::Matchers::WithinAbs(1.0, 1e-12));
  // a rotated square (a diamond) cut by x = 0.5: |y| <= 0.5 exactly
  Eigen::Matrix2d g;
  g << 0.5, 0.5, -0.5, 0.5;
  const Zonotope dia(Eigen::Vector2d(0, 0), g);
  const auto hd = intersection_hull(dia, line);
  REQUIRE(hd);
  CHECK_THAT(hd->hi()[1], Catch::Matchers::WithinAbs(0.5, 1e-9));
  CHECK_THAT(hd->lo()[1], Catch::Matchers::WithinAbs(-0.5, 1e-9));
  CHECK_FALSE(
      intersection_hull(dia, std::vector<LinAtom>{atom(-1, 0, 1.5)}).has_value());  // x >= 1.5
}
