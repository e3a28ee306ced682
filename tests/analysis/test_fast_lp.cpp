// find_point's double-precision mirror (analysis/src/fast_lp.cpp) against the exact rational
// path (LpMode::Exact, the oracle: presolve in rationals, verified filter, CGAL) on thousands
// of random systems, degenerate ones included: touching and empty boxes, equalities, strict
// rows, rationals that are not doubles, huge and tiny coefficients where doubles round. Every
// system the mirror decides must get the exact path's answer and point; the others must fall
// back (and still be answered exactly).
#include <catch2/catch.hpp>

#include <random>

#include "guard_automaton.hpp"
#include "mmca/analysis/guards.hpp"
#include "mmca/analysis/linear.hpp"
#include "mmca/analysis/model.hpp"

using namespace mmca::analysis;

namespace {

// Restores the default mode when a test ends (or fails).
struct ModeGuard {
  ModeGuard() = default;
  ModeGuard(const ModeGuard&) = delete;
  ModeGuard& operator=(const ModeGuard&) = delete;
  ~ModeGuard() { set_lp_mode(LpMode::Fast); }
};

// Numbers of the kinds the analyses meet: small integers, dyadic doubles, sums of doubles that
// need more than 53 bits, thirds, huge and tiny powers of two.
Rational number(std::mt19937& rng, bool coefficient) {
  std::uniform_int_distribution<int> kind(0, 9), small(-4, 4), big(1, 1 << 20);
  std::uniform_real_distribution<double> real(-10, 10);
  switch (kind(rng)) {
    case 0:
    case 1:
    case 2: {
      const int v = small(rng);
      return coefficient && v == 0 ? Rational(1) : Rational(v);
    }
    case 3:
    case 4:
      return to_rational(real(rng));
    case 5:  // a sum of two doubles (up to ~106 bits)
      return to_rational(real(rng)) + to_rational(real(rng) * 0x1p-30);
    case 6:
      return Rational(small(rng) * 3 + 1, 3);
    case 7:
      return to_rational(std::ldexp(small(rng) + 0.5, 60));  // huge
    case 8:
      return to_rational(std::ldexp(small(rng) + 0.5, -70));  // tiny
    default: {
      // gmpxx's (num, den) constructor does not reduce, and GMP's functions require canonical
      // operands (a non-canonical 0/4 survived as a "nonzero" coefficient): reduce it
      Rational q(big(rng), 1 << 10);
      q.canonicalize();
      return q;
    }
  }
}

LinAtom random_atom(std::mt19937& rng, int n) {
  std::uniform_int_distribution<int> support(0, 3), var(0, n - 1), rel(0, 9);
  LinAtom a;
  const int s = std::min(support(rng), n);
  for (int k = 0; k < s; ++k) a.e.add_term(static_cast<std::size_t>(var(rng)), number(rng, true));
  a.e.constant = number(rng, false);
  const int r = rel(rng);
  a.rel = r < 6 ? Rel::Le : r < 9 ? Rel::Lt : Rel::Eq;
  return a;
}

// A random system over n variables: a box (sometimes touching, sometimes empty), then rows.
std::vector<LinAtom> random_system(std::mt19937& rng, int n) {
  std::uniform_int_distribution<int> rows(0, 6), shape(0, 5);
  std::uniform_real_distribution<double> end(-5, 5);
  std::vector<LinAtom> s;
  for (int j = 0; j < n; ++j) {
    const double lo = end(rng);
    double hi = lo + std::abs(end(rng));
    const int sh = shape(rng);
    if (sh == 0) hi = lo;      // a touching box: a fixed variable
    if (sh == 1) hi = lo - 1;  // an empty box
    LinAtom l, h;
    l.e.add_term(static_cast<std::size_t>(j), -1);  // lo - w <= 0
    l.e.constant = to_rational(lo);
    h.e.add_term(static_cast<std::size_t>(j), 1);  // w - hi <= 0
    h.e.constant = to_rational(-hi);
    if (sh == 2) l.rel = Rel::Lt;
    if (sh != 3) s.push_back(l);
    if (sh != 4) s.push_back(h);
  }
  const int m = rows(rng);
  for (int i = 0; i < m; ++i) s.push_back(random_atom(rng, n));
  return s;
}

}  // namespace

TEST_CASE("the double mirror of find_point answers as the exact path or falls back",
          "[linear][fast]") {
  ModeGuard guard;
  std::mt19937 rng(20261216);
  long long decided = 0, fell_back = 0, feasible = 0, empty = 0;
  for (int it = 0; it < 6000; ++it) {
    const int n = 1 + it % 5;
    const std::vector<LinAtom> s = random_system(rng, n);
    const PointKind kind = it % 7 == 0 ? PointKind::Central : PointKind::Any;
    set_lp_mode(LpMode::Exact);
    const FeasibleResult exact = find_point(n, s, kind);
    set_lp_mode(LpMode::Fast);
    const long long before = lp_stats().fast;
    const FeasibleResult fast = find_point(n, s, kind);
    (lp_stats().fast > before ? decided : fell_back) += 1;
    INFO("system " << it);
    REQUIRE(fast.feasible == exact.feasible);
    REQUIRE(fast.point == exact.point);
    if (exact.feasible) {
      ++feasible;
      for (const LinAtom& a : s) REQUIRE(a.holds(exact.point));  // the point is a point
    } else {
      ++empty;
    }
  }
  // both paths and both answers were exercised
  CHECK(decided > 1000);
  CHECK(fell_back > 500);
  CHECK(feasible > 500);
  CHECK(empty > 500);
}

TEST_CASE("the double mirror on rounding traps", "[linear][fast]") {
  ModeGuard guard;
  const auto le = [](const std::vector<std::pair<std::size_t, Rational>>& terms, Rational c,
                     Rel rel) {
    LinAtom a;
    for (auto& [v, q] : terms) a.e.add_term(v, q);
    a.e.constant = std::move(c);
    a.rel = rel;
    return a;
  };
  const std::vector<std::vector<LinAtom>> cases = {
      // 3 w <= 1 and 3 w >= 1: the bound 1/3 is not a double; the set is the point 1/3
      {le({{0, 3}}, -1, Rel::Le), le({{0, -3}}, 1, Rel::Le)},
      // w >= 0.1, w <= 0.1 + 2^-56: lo + hi is not a double
      {le({{0, -1}}, to_rational(0.1), Rel::Le),
       le({{0, 1}}, -(to_rational(0.1) + to_rational(0x1p-56)), Rel::Le)},
      // a huge and a tiny coefficient in one row, against a unit box
      {le({{0, -1}}, 0, Rel::Le), le({{0, 1}}, -1, Rel::Le), le({{1, -1}}, 0, Rel::Le),
       le({{1, 1}}, -1, Rel::Le),
       le({{0, to_rational(0x1p60)}, {1, to_rational(0x1p-70)}}, 0, Rel::Lt)},
      // two half-planes that touch on a line: x + y <= 1, x + y >= 1, strict elsewhere
      {le({{0, 1}, {1, 1}}, -1, Rel::Le), le({{0, -1}, {1, -1}}, 1, Rel::Le),
       le({{0, -1}}, 0, Rel::Lt), le({{1, -1}}, 0, Rel::Lt)},
      // x + y < 1 and x + y > 1: empty, decided only by a strict certificate
      {le({{0, 1}, {1, 1}}, -1, Rel::Lt), le({{0, -1}, {1, -1}}, 1, Rel::Lt),
       le({{0, -1}}, 0, Rel::Le), le({{0, 1}}, -2, Rel::Le), le({{1, -1}}, 0, Rel::Le),
       le({{1, 1}}, -2, Rel::Le)},
      // an equality on two variables (substituted by the exact path first)
      {le({{0, 1}, {1, -1}}, 0, Rel::Eq), le({{0, 1}}, -2, Rel::Le), le({{1, -1}}, 1, Rel::Le)},
      // the empty conjunction and a false constant row
      {},
      {le({}, 1, Rel::Le)},
      {le({}, 0, Rel::Lt)},
      // x <= 2^-1074 * 3 (a subnormal bound) and x > 0
      {le({{0, 1}}, -to_rational(3 * 0x1p-1074), Rel::Le), le({{0, -1}}, 0, Rel::Lt)},
  };
  for (std::size_t i = 0; i < cases.size(); ++i)
    for (const PointKind kind : {PointKind::Any, PointKind::Central}) {
      set_lp_mode(LpMode::Exact);
      const FeasibleResult exact = find_point(2, cases[i], kind);
      set_lp_mode(LpMode::Check);  // throws when the mirror decides otherwise
      const FeasibleResult fast = find_point(2, cases[i], kind);
      INFO("case " << i);
      CHECK(fast.feasible == exact.feasible);
      CHECK(fast.point == exact.point);
    }
  // the known answers
  set_lp_mode(LpMode::Fast);
  const FeasibleResult third = find_point(1, cases[0]);
  REQUIRE(third.feasible);
  CHECK(third.point[0] == Rational(1, 3));
  CHECK_FALSE(find_point(2, cases[4]).feasible);
  CHECK(find_point(2, cases[3]).feasible);
}

TEST_CASE("the guard pass finds the same with and without the double mirror", "[linear][fast]") {
  ModeGuard guard;
  // bench_guards's automaton (dead, overlapping and shadowed guards, thin bands, blocking
  // boundaries, entries outside the invariant) at 60 nodes: every finding and witness the same
  const mmca::ir::Program p = mmca::bench::guard_automaton(60, 7);
  const AnalysisOptions options;
  const auto run = [&](LpMode mode) {
    set_lp_mode(mode);
    const ProgramModel model = build_model(p, options.model);
    return GuardPass().run(AnalysisContext{p, model, options});
  };
  const PassResult exact = run(LpMode::Exact);
  const long long before = lp_stats().fast;
  const PassResult fast = run(LpMode::Check);  // also throws where a decision differs
  CHECK(lp_stats().fast - before > 500);
  REQUIRE(exact.findings.size() > 100);
  REQUIRE(fast.findings.size() == exact.findings.size());
  for (std::size_t i = 0; i < exact.findings.size(); ++i) {
    const Finding& e = exact.findings[i];
    const Finding& f = fast.findings[i];
    INFO(e.message);
    CHECK(f.kind == e.kind);
    CHECK(f.message == e.message);
    REQUIRE(f.witness.size() == e.witness.size());
    for (std::size_t k = 0; k < e.witness.size(); ++k) {
      CHECK(f.witness[k].value == e.witness[k].value);
      CHECK(f.witness[k].exact == e.witness[k].exact);
    }
  }
}

namespace {

// A one-variable row a*w + c rel 0.
LinAtom row1(const Rational& a, const Rational& c, Rel rel) {
  LinAtom r;
  r.e.add_term(0, a);
  r.e.constant = c;
  r.rel = rel;
  return r;
}
// w >= v and w <= v as rows through a coefficient k (the bound -c/a is v exactly).
LinAtom at_least(const Rational& v, const Rational& k = 1, Rel rel = Rel::Le) {
  return row1(-k, k * v, rel);  // -k w + k v <= 0
}
LinAtom at_most(const Rational& v, const Rational& k = 1, Rel rel = Rel::Le) {
  return row1(k, -k * v, rel);  // k w - k v <= 0
}

// find_point in Fast mode, which must be decided by the mirror (lp_stats().fast counts it).
FeasibleResult mirrored(int n, const std::vector<LinAtom>& s, PointKind kind = PointKind::Any) {
  set_lp_mode(LpMode::Fast);
  const long long before = lp_stats().fast;
  FeasibleResult r = find_point(n, s, kind);
  CHECK(lp_stats().fast == before + 1);
  return r;
}

}  // namespace

TEST_CASE("the double mirror decides rational bounds exactly (mpq oracle)", "[linear][fast]") {
  ModeGuard guard;
  const Rational third(1, 3);
  const Rational eps52 = to_rational(0x1p-52), eps105 = to_rational(0x1p-105);
  const double third_d = 1.0 / 3;  // rounds below 1/3 (1/3 = 0x1.5555...p-2, the next bit 0)
  REQUIRE(to_rational(third_d) < third);
  const double third_up = std::nextafter(third_d, 1.0);
  REQUIRE(to_rational(third_up) > third);

  SECTION("a tie of two rational ends is a fixed variable; strict, it is empty") {
    const FeasibleResult r = mirrored(1, {at_least(third, 3), at_most(third, 3)});
    REQUIRE(r.feasible);
    CHECK(r.point[0] == third);
    CHECK_FALSE(mirrored(1, {at_least(third, 3, Rel::Lt), at_most(third, 3)}).feasible);
    CHECK_FALSE(mirrored(1, {at_least(third, 3), at_most(third, 3, Rel::Lt)}).feasible);
  }
  SECTION("a rational end tied with a double end of the same value") {
    // 3 w <= 3 (1 + 2^-52): the constant needs 54 bits, the bound 1 + 2^-52 is a double
    const Rational v = 1 + eps52;
    const FeasibleResult r = mirrored(1, {at_most(v, 3), at_least(v)});
    REQUIRE(r.feasible);
    CHECK(r.point[0] == v);
    CHECK_FALSE(mirrored(1, {at_most(v, 3, Rel::Lt), at_least(v)}).feasible);
  }
  SECTION("signed zeros: a rational box centred on 0 and a strict bound at 0") {
    const FeasibleResult r = mirrored(1, {at_least(-third, 3), at_most(third, 3)});
    REQUIRE(r.feasible);
    CHECK(r.point[0] == 0);
    CHECK_FALSE(mirrored(1, {at_most(Rational(0), 3, Rel::Lt), at_least(Rational(0), 3)}).feasible);
    const FeasibleResult z = mirrored(1, {at_most(Rational(0), 3), at_least(-third, 3)});
    REQUIRE(z.feasible);
    CHECK(z.point[0] == -third / 2);
  }
  SECTION("centres at the 53- and 106-bit boundaries") {
    // [1, 1 + 2^-105]: the end needs 106 bits, the centre 1 + 2^-106 needs 107
    for (const int sign : {1, -1}) {
      const Rational lo = sign > 0 ? Rational(1) : Rational(-1 - eps105);
      const Rational hi = sign > 0 ? Rational(1 + eps105) : Rational(-1);
      const FeasibleResult r = mirrored(1, {at_least(lo), at_most(hi)});
      REQUIRE(r.feasible);
      CHECK(r.point[0] == (lo + hi) / 2);
    }
    // 0.1 and 0.1 + 2^-56 (57 bits): the exact centre, not a rounded one
    const Rational a = to_rational(0.1), b = a + to_rational(0x1p-56);
    const FeasibleResult r = mirrored(1, {at_least(a), at_most(b)});
    REQUIRE(r.feasible);
    CHECK(r.point[0] == (a + b) / 2);
    // one-sided strict: one unit inside a rational end
    const FeasibleResult s = mirrored(1, {at_least(third, 3, Rel::Lt)});
    REQUIRE(s.feasible);
    CHECK(s.point[0] == third + 1);
  }
  SECTION("empty or not by less than one ulp") {
    // 1/3 <= w <= fl(1/3): empty by 2^-54 / 3; w <= the next double: feasible
    CHECK_FALSE(mirrored(1, {at_least(third, 3), at_most(to_rational(third_d))}).feasible);
    const FeasibleResult r = mirrored(1, {at_least(third, 3), at_most(to_rational(third_up))});
    REQUIRE(r.feasible);
    CHECK(r.point[0] == (third + to_rational(third_up)) / 2);
    // w in [1/3, 1], x in [0, 1] and w + x <= fl(1/3): empty (the row's range over the box
    // excludes it); w + x <= the next double: feasible
    LinAtom sum, x_lo, x_hi;
    sum.e.add_term(0, 1);
    sum.e.add_term(1, 1);
    sum.e.constant = -to_rational(third_d);
    x_lo.e.add_term(1, -1);  // -x <= 0
    x_hi.e.add_term(1, 1);   // x - 1 <= 0
    x_hi.e.constant = -1;
    std::vector<LinAtom> sys = {at_least(third, 3), at_most(Rational(1)), x_lo, x_hi, sum};
    set_lp_mode(LpMode::Check);  // throws when the mirror and the exact path differ
    CHECK_FALSE(find_point(2, sys).feasible);
    sys.back().e.constant = -to_rational(third_up);
    const FeasibleResult t = find_point(2, sys);
    REQUIRE(t.feasible);
    for (const LinAtom& a : sys) CHECK(a.holds(t.point));
  }
}
