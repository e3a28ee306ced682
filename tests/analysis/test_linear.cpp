// The exact LP layer against independent oracles: hand-solved systems, and a brute-force
// vertex enumeration in exact rationals for random 2-D programs.
#include <catch2/catch.hpp>

#include <array>
#include <random>

#include "mmca/analysis/linear.hpp"

using namespace mmca::analysis;

namespace {

LinAtom le(const std::vector<Rational>& a, const Rational& b) {  // a.w <= b
  LinExpr e;
  e = LinExpr::dense(a);
  e.constant = -b;
  return {e, Rel::Le};
}
LinAtom lt(const std::vector<Rational>& a, const Rational& b) {
  LinAtom x = le(a, b);
  x.rel = Rel::Lt;
  return x;
}
LinAtom eq(const std::vector<Rational>& a, const Rational& b) {
  LinAtom x = le(a, b);
  x.rel = Rel::Eq;
  return x;
}

}  // namespace

TEST_CASE("doubles convert to rationals exactly and back", "[linear]") {
  CHECK(to_rational(0.5) == Rational(1, 2));
  // 0.1 is the dyadic 3602879701896397 / 2^55
  CHECK(to_rational(0.1) == Rational("3602879701896397/36028797018963968"));
  CHECK(to_double(to_rational(0.1)) == 0.1);
  CHECK(to_double(Rational(1, 3)) == 1.0 / 3.0);  // nearest double
  CHECK(to_double(Rational(2, 3)) == 2.0 / 3.0);
  CHECK_THROWS(to_rational(std::numeric_limits<double>::infinity()));
}

TEST_CASE("touching half-lines meet in exactly one point", "[linear]") {
  // x <= 1 and x >= 1: the point 1; x < 1 and x >= 1: empty
  const LinAtom a = le({1}, 1), b = le({-1}, -1);
  const FeasibleResult r = find_point(1, std::vector<LinAtom>{a, b});
  REQUIRE(r.feasible);
  CHECK(r.point[0] == 1);
  CHECK_FALSE(find_point(1, std::vector<LinAtom>{lt({1}, 1), b}).feasible);
}

TEST_CASE("multi-variable touching and strict systems go through CGAL exactly", "[linear]") {
  // x + y <= 1, x - y >= 1/3 (i.e. -x + y <= -1/3), x + 2y >= 1  -> one point? solve by hand:
  // with x + y = 1 and x + 2y = 1: y = 0, x = 1; x - y = 1 >= 1/3 holds -> feasible
  std::vector<LinAtom> s{le({1, 1}, 1), le({-1, 1}, Rational(-1, 3)), le({-1, -2}, -1)};
  const FeasibleResult r = find_point(2, s);
  REQUIRE(r.feasible);
  for (const LinAtom& a : s) CHECK(a.holds(r.point));
  // x + y < 1 and x + y >= 1: empty although the closure is not
  CHECK_FALSE(find_point(2, std::vector<LinAtom>{lt({1, 1}, 1), le({-1, -1}, -1)}).feasible);
  // x + y <= 1 and x + y >= 1 and x - y == 1/3: the single point (2/3, 1/3)
  std::vector<LinAtom> p{le({1, 1}, 1), le({-1, -1}, -1), eq({1, -1}, Rational(1, 3))};
  const FeasibleResult q = find_point(2, p);
  REQUIRE(q.feasible);
  CHECK(q.point[0] == Rational(2, 3));
  CHECK(q.point[1] == Rational(1, 3));
  // three half-planes around an empty triangle: x >= 0, y >= 0, x + y <= -1/1000
  CHECK_FALSE(find_point(2, std::vector<LinAtom>{le({-1, 0}, 0), le({0, -1}, 0),
                                                 le({1, 1}, Rational(-1, 1000))})
                  .feasible);
}

TEST_CASE("a central point keeps a margin from every inequality", "[linear]") {
  // 0 <= x <= 4, 0 <= y <= 4, x + y <= 6: maximal common slack 1 (capped) -> every slack >= 1
  std::vector<LinAtom> s{le({-1, 0}, 0), le({1, 0}, 4), le({0, -1}, 0), le({0, 1}, 4),
                         le({1, 1}, 6)};
  const FeasibleResult r = find_point(2, s, PointKind::Central);
  REQUIRE(r.feasible);
  for (const LinAtom& a : s) CHECK(-a.e.eval(r.point) >= 1);
}

TEST_CASE("maximize matches a hand-solved LP", "[linear]") {
  // max x + y  s.t. x + 2y <= 4, 3x + y <= 6, x, y >= 0: optimum (8/5, 6/5), value 14/5
  std::vector<LinAtom> s{le({1, 2}, 4), le({3, 1}, 6), le({-1, 0}, 0), le({0, -1}, 0)};
  LinExpr obj;
  obj = LinExpr::dense(std::vector<Rational>{1, 1});
  const MaxResult m = maximize(2, s, obj);
  REQUIRE(m.status == MaxResult::Status::Optimal);
  CHECK(m.value == Rational(14, 5));
  CHECK(m.point[0] == Rational(8, 5));
  CHECK(m.point[1] == Rational(6, 5));
  // max x - y over x, y >= 0 is unbounded (x grows); max -x - y is 0 at the origin
  obj = LinExpr::dense(std::vector<Rational>{1, -1});
  CHECK(maximize(2, std::vector<LinAtom>{le({-1, 0}, 0), le({0, -1}, 0)}, obj).status ==
        MaxResult::Status::Unbounded);
  obj = LinExpr::dense(std::vector<Rational>{-1, -1});
  const MaxResult z =
      maximize(2, std::vector<LinAtom>{le({-1, 0}, 0), le({0, -1}, 0), le({1, 1}, 5)}, obj);
  REQUIRE(z.status == MaxResult::Status::Optimal);
  CHECK(z.value == 0);
  obj = LinExpr::dense(std::vector<Rational>{1, 0});
  CHECK(maximize(2, std::vector<LinAtom>{le({-1, 0}, 0)}, obj).status ==
        MaxResult::Status::Unbounded);
}

// Brute force: the maximum of a bounded 2-D LP is attained at a vertex, an intersection of two
// constraint lines; enumerate all of them in exact rationals.
TEST_CASE("random 2-D programs agree with exact vertex enumeration", "[linear]") {
  std::mt19937 rng(20240601);
  std::uniform_int_distribution<int> coef(-6, 6);
  int feasible_count = 0;
  for (int trial = 0; trial < 150; ++trial) {
    std::vector<LinAtom> s{le({1, 0}, 10), le({-1, 0}, 10), le({0, 1}, 10), le({0, -1}, 10)};
    const int m = 2 + trial % 4;
    for (int i = 0; i < m; ++i) {
      Rational rhs(coef(rng), 1 + trial % 3);
      rhs.canonicalize();  // mpq_class(num, den) does not reduce
      s.push_back(le({Rational(coef(rng)), Rational(coef(rng))}, rhs));
    }
    LinExpr obj;
    obj = LinExpr::dense(std::vector<Rational>{Rational(coef(rng)), Rational(coef(rng))});

    bool any = false;
    Rational best = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t j = i + 1; j < s.size(); ++j) {
        const Rational a = s[i].e.at(0), b = s[i].e.at(1), c = -s[i].e.constant;
        const Rational d = s[j].e.at(0), e = s[j].e.at(1), f = -s[j].e.constant;
        const Rational det = a * e - b * d;
        if (det == 0) continue;
        const std::vector<Rational> v{(c * e - b * f) / det, (a * f - c * d) / det};
        bool ok = true;
        for (const LinAtom& k : s) ok = ok && k.holds(v);
        if (!ok) continue;
        const Rational val = obj.eval(v);
        if (!any || val > best) best = val;
        any = true;
      }
    const FeasibleResult fr = find_point(2, s);
    CHECK(fr.feasible == any);
    if (fr.feasible)
      for (const LinAtom& k : s) CHECK(k.holds(fr.point));
    const MaxResult mr = maximize(2, s, obj);
    if (!any) {
      CHECK(mr.status == MaxResult::Status::Infeasible);
      continue;
    }
    ++feasible_count;
    REQUIRE(mr.status == MaxResult::Status::Optimal);
    CHECK(mr.value == best);
  }
  CHECK(feasible_count > 20);  // the oracle was exercised on both sides
}

TEST_CASE("the presolve and CGAL are both exercised", "[linear]") {
  const LpStats before = lp_stats();
  find_point(1, std::vector<LinAtom>{le({1}, 1)});
  // a general position system: the verified floating-point filter settles it
  std::vector<LinAtom> s{le({1, 1}, 1), le({-1, 1}, Rational(-1, 3)), le({-1, -2}, -1)};
  CHECK(find_point(2, s).feasible);
  // a single point (1/2, 1/2) cut out by four inequalities: no slack, so CGAL decides it
  std::vector<LinAtom> point{le({1, 1}, 1), le({-1, -1}, -1), le({1, -1}, 0), le({-1, 1}, 0)};
  const FeasibleResult r = find_point(2, point);
  REQUIRE(r.feasible);
  CHECK(r.point[0] == Rational(1, 2));
  CHECK(r.point[1] == Rational(1, 2));
  const LpStats after = lp_stats();
  CHECK(after.presolved > before.presolved);
  CHECK(after.filtered > before.filtered);
  CHECK(after.cgal_calls > before.cgal_calls);
}

namespace {

// det of the 3x3 matrix with rows r[0..2]
Rational det3(const std::array<std::array<Rational, 3>, 3>& r) {
  return r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) -
         r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
         r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
}

// The vertices of the closure of a bounded 3-D system (strict rows as <=), by Cramer's rule
// over every triple of constraint planes, in exact rationals.
std::vector<std::vector<Rational>> vertices3(const std::vector<LinAtom>& s) {
  std::vector<std::vector<Rational>> out;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j)
      for (std::size_t k = j + 1; k < s.size(); ++k) {
        const LinAtom* rows[] = {&s[i], &s[j], &s[k]};
        std::array<std::array<Rational, 3>, 3> a;
        std::array<Rational, 3> b;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) a[r][c] = rows[r]->e.at(static_cast<std::size_t>(c));
          b[r] = -rows[r]->e.constant;
        }
        const Rational d = det3(a);
        if (d == 0) continue;
        std::vector<Rational> v(3);
        for (int c = 0; c < 3; ++c) {
          auto m = a;
          for (int r = 0; r < 3; ++r) m[r][c] = b[r];
          v[c] = det3(m) / d;
        }
        bool ok = true;
        for (const LinAtom& atom : s) {
          const Rational val = atom.e.eval(v);
          ok = ok && (atom.rel == Rel::Eq ? val == 0 : val <= 0);
        }
        if (ok) out.push_back(std::move(v));
      }
  return out;
}

}  // namespace

// The whole decision procedure (presolve, equality substitution, the verified float filter,
// CGAL with a slack for strict rows) against an independent oracle: vertex enumeration of the
// closure, and for strict rows the centroid of the vertices, which lies in the relative interior
// (a strict row that holds somewhere in the closed polytope holds there).
TEST_CASE("random 3-D systems with strict rows and equalities agree with vertex enumeration",
          "[linear]") {
  std::mt19937 rng(8012);
  std::uniform_int_distribution<int> coef(-4, 4), pick(0, 9);
  std::uniform_real_distribution<double> real(-3, 3);
  int empty = 0, strict_only_empty = 0, nonempty = 0, with_eq = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<LinAtom> s;
    for (int j = 0; j < 3; ++j) {
      std::vector<Rational> e(3, 0);
      e[static_cast<std::size_t>(j)] = 1;
      s.push_back(le(e, 4));
      e[static_cast<std::size_t>(j)] = -1;
      s.push_back(le(e, 4));
    }
    const int m = 2 + trial % 5;
    for (int i = 0; i < m; ++i) {
      std::vector<Rational> a{Rational(coef(rng)), Rational(coef(rng)), Rational(coef(rng))};
      // a dyadic right-hand side from a double now and then (the IR's numbers are doubles)
      Rational b = pick(rng) < 3 ? to_rational(real(rng)) : Rational(coef(rng));
      const int kind = pick(rng);
      if (kind < 2) {
        s.push_back(lt(a, b));
      } else if (kind == 2) {
        s.push_back(eq(a, b));
        ++with_eq;
      } else if (kind == 3 && s.size() > 6) {
        // the reverse of an earlier row: a face (closed) or nothing (strict)
        LinAtom r = s[6 + static_cast<std::size_t>(pick(rng)) % (s.size() - 6)];
        r.e *= Rational(-1);
        r.rel = pick(rng) < 5 ? Rel::Le : Rel::Lt;
        s.push_back(std::move(r));
      } else {
        s.push_back(le(a, b));
      }
    }
    const auto verts = vertices3(s);
    bool oracle = !verts.empty();
    if (oracle) {
      std::vector<Rational> c(3, 0);
      for (const auto& v : verts)
        for (int j = 0; j < 3; ++j) c[j] += v[j];
      for (auto& x : c) x /= static_cast<int>(verts.size());
      for (const LinAtom& atom : s)
        if (atom.rel == Rel::Lt && !(atom.e.eval(c) < 0)) {
          oracle = false;
          ++strict_only_empty;
          break;
        }
    }
    INFO("trial " << trial);
    const FeasibleResult any = find_point(3, s);
    REQUIRE(any.feasible == oracle);
    const FeasibleResult central = find_point(3, s, PointKind::Central);
    REQUIRE(central.feasible == oracle);
    if (!oracle) {
      ++empty;
      continue;
    }
    ++nonempty;
    for (const LinAtom& atom : s) {
      CHECK(atom.holds(any.point));
      CHECK(atom.holds(central.point));
    }
  }
  // both verdicts, the strict-only emptiness and the equalities were exercised
  CHECK(empty > 40);
  CHECK(nonempty > 40);
  CHECK(strict_only_empty > 5);
  CHECK(with_eq > 40);
}

namespace {
Rational pow10(unsigned k) {  // 10^k exactly
  mpz_class p;
  mpz_ui_pow_ui(p.get_mpz_t(), 10, k);
  return Rational(p);
}
}  // namespace

TEST_CASE("exact_double converts dyadic rationals and declines the rest", "[linear]") {
  CHECK(exact_double(to_rational(0.1)) == 0.1);
  CHECK(exact_double(to_rational(-2.75)) == -2.75);
  CHECK(exact_double(Rational(0)) == 0.0);
  CHECK_FALSE(exact_double(Rational(1, 3)).has_value());
  CHECK_FALSE(exact_double(Rational("9007199254740993")).has_value());  // 2^53 + 1
  CHECK_FALSE(exact_double(to_rational(1e300)).has_value());            // a many-limb numerator
  CHECK(to_double(to_rational(1e300)) == 1e300);  // still converted (the slow way)
}

// The presolve decides most rows by a double-precision range with an error bound; these rows
// sit exactly on (or one rational hair from) the box's corner, where a double sum is wrong
// (0.1 + 0.2 rounds to 0.30000000000000004, above the exact sum of the two dyadics), and the
// answers are the hand-derived exact ones.
TEST_CASE("the presolve's double-precision range filter decides only what is certain", "[linear]") {
  const Rational a = to_rational(0.1), b = to_rational(0.2), sum = a + b;
  REQUIRE(to_rational(0.1 + 0.2) != sum);
  // the centre of a box is exact whether or not the double sum of its ends is
  CHECK(find_point(1, std::vector<LinAtom>{le({1}, b), le({-1}, -a)}).point[0] == sum / 2);
  const Rational q = to_rational(0.25), h = to_rational(0.5);
  CHECK(find_point(1, std::vector<LinAtom>{le({1}, h), le({-1}, -q)}).point[0] == (q + h) / 2);
  // box 0 <= x <= 0.1, 0 <= y <= 0.2
  const std::vector<LinAtom> box{le({1, 0}, a), le({0, 1}, b), le({-1, 0}, 0), le({0, -1}, 0)};
  const auto with = [&](std::vector<LinAtom> rows) {
    std::vector<LinAtom> s = box;
    s.insert(s.end(), rows.begin(), rows.end());
    return find_point(2, s);
  };
  // x + y >= sum touches the box at its corner only: feasible at (0.1, 0.2); > sum is empty
  const FeasibleResult corner = with({le({-1, -1}, -sum)});
  REQUIRE(corner.feasible);
  CHECK(corner.point[0] == a);
  CHECK(corner.point[1] == b);
  CHECK_FALSE(with({lt({-1, -1}, -sum)}).feasible);
  // one part in 10^30 beyond the corner: empty
  CHECK_FALSE(with({le({-1, -1}, -(sum + 1 / pow10(30)))}).feasible);
  // x + y < sum (the open corner cut away) and x + y <= sum (implied) are both feasible
  for (const LinAtom& r : {lt({1, 1}, sum), le({1, 1}, sum)}) {
    const FeasibleResult p = with({r});
    REQUIRE(p.feasible);
    CHECK(r.holds(p.point));
  }
  // a coefficient below the normal double range: the filter abstains, the exact answer stands
  // (1e-320 x >= y with 10^-30 <= y, x <= 10^300: feasible only for x >= 10^290)
  const Rational tiny = to_rational(1e-320), big = to_rational(1e300);
  const std::vector<LinAtom> s{le({-tiny, 1}, 0), le({0, -1}, -1 / pow10(30)), le({1, 0}, big),
                               le({0, 1}, 1)};
  const FeasibleResult t = find_point(2, s);
  REQUIRE(t.feasible);
  for (const LinAtom& r : s) CHECK(r.holds(t.point));
  CHECK(t.point[0] >= 1 / (pow10(30) * tiny));
  // A row whose range over the box ends 10^-30 below zero, where the plain double sum of its
  // terms (constant first, as the filter adds them) is +5.6e-17: without the error bound the
  // filter would call the row empty. 2 x + 0.1 y + 0.1 z + k <= 0 over the box [v, v + 1]^3
  // (v the corner below), k = -(2 v_x + 0.1 v_y + 0.1 v_z) - 10^-30: the corner is a solution.
  const Rational vx = to_rational(0.6356649940707744), vy = to_rational(0.6408104018450276),
                 vz = to_rational(0.48722410267201877), c1 = to_rational(0.1);
  const Rational k = -(2 * vx + c1 * vy + c1 * vz) - 1 / pow10(30);
  const std::vector<Rational> coefs{Rational(2), c1, c1};
  LinExpr row = LinExpr::dense(coefs);
  row.constant = k;
  std::vector<LinAtom> cube{{row, Rel::Le}};
  const Rational lows[] = {vx, vy, vz};
  for (std::size_t j = 0; j < 3; ++j) {
    std::vector<Rational> unit(3, Rational(0));
    unit[j] = 1;
    cube.push_back(le(unit, lows[j] + 1));
    unit[j] = -1;
    cube.push_back(le(unit, -lows[j]));
  }
  const FeasibleResult near_zero = find_point(3, cube);
  REQUIRE(near_zero.feasible);
  for (const LinAtom& r : cube) CHECK(r.holds(near_zero.point));
}

TEST_CASE("a one-variable row whose coefficient is zero is its constant row", "[linear]") {
  // 0/4 is gmpxx's (num, den) constructor without canonicalize: a zero whose `== 0` depends on
  // whether the compiler folded the literal (the -O0 SIGFPE of round 9, a presolve division by
  // it). add_term tests the numerator's sign, so the row is 0*w + c = c at every -O level, and
  // find_point reads it as the constant row c rel 0.
  const Rational odd_zero(0, 4);
  REQUIRE(mpz_cmp_ui(mpq_denref(odd_zero.get_mpq_t()), 4) == 0);  // really not canonical
  const auto zero_row = [&](const Rational& c, Rel rel) {
    LinAtom a;
    a.e.add_term(0, odd_zero);
    a.e.constant = c;
    a.rel = rel;
    return a;
  };
  CHECK(zero_row(1, Rel::Le).e.support_size() == 0);
  LinExpr d = LinExpr::dense(std::vector<Rational>{odd_zero, Rational(3)});
  CHECK(d.support_size() == 1);
  CHECK(d.terms().front().var == 1);
  d *= odd_zero;  // scaling by zero clears the terms
  CHECK(d.is_constant());
  for (const LpMode mode : {LpMode::Exact, LpMode::Fast}) {
    set_lp_mode(mode);
    INFO("mode " << static_cast<int>(mode));
    // 0*w + 1 <= 0 is false: empty whatever w's bounds
    CHECK_FALSE(find_point(1, std::vector<LinAtom>{zero_row(1, Rel::Le), le({1}, 2)}).feasible);
    // 0*w - 1 < 0 holds: the set is w <= 2 and w >= 2, the point 2
    const FeasibleResult r =
        find_point(1, std::vector<LinAtom>{zero_row(-1, Rel::Lt), le({1}, 2), le({-1}, -2)});
    REQUIRE(r.feasible);
    CHECK(r.point[0] == 2);
    // 0*w = 0 holds, 0*w + 3 = 0 does not
    CHECK(find_point(1, std::vector<LinAtom>{zero_row(0, Rel::Eq)}).feasible);
    CHECK_FALSE(find_point(1, std::vector<LinAtom>{zero_row(3, Rel::Eq)}).feasible);
  }
  set_lp_mode(LpMode::Fast);
}
