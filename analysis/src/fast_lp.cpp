// find_point's double-precision mirror (see fast_lp.hpp): the exact path's presolve, box point and
// verified float filter, step by step, on numbers that are doubles exactly (and on the rational
// itself for a bound that is not one).
#include "fast_lp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "float_filter.hpp"
#include "float_signs.hpp"

namespace mmca::analysis::detail {

namespace {

constexpr double kU = 0x1p-53;  // the unit roundoff

// Whether d is a double that exact_double() recognizes (a numerator below 2^53 over a power of
// two up to 2^62): then linear.cpp's near/down/up of to_rational(d) are d itself, so the exact
// path's double images of the value are the ones used here.
bool fits(double d) {
  if (!(std::abs(d) < 0x1p53)) return false;
  const double scaled = std::ldexp(d, 62);  // exact (no overflow below 2^115)
  return std::trunc(scaled) == scaled;
}

// The exact value of a rational that fits, or nullopt. Whatever exact_double() returns fits: a
// numerator below 2^53 over a power of two up to 2^62 is below 2^53 and an integer times 2^-62.
std::optional<double> exact(const Rational& q) {
  return exact_double(q);
}

// A bound's value: a double exactly (q null), or a rational that is not one (or not one that
// exact_double recognizes), by address.
struct Value {
  double d = 0;
  const Rational* q = nullptr;
};

// The sign of a - b, exactly (a double against a rational through a per-thread rational).
int compare(const Value& a, const Value& b) {
  if (!a.q && !b.q) return (a.d > b.d) - (a.d < b.d);
  thread_local Rational t;
  int c = 0;
  if (a.q && b.q) {
    c = mpq_cmp(a.q->get_mpq_t(), b.q->get_mpq_t());
  } else if (a.q) {
    mpq_set_d(t.get_mpq_t(), b.d);
    c = mpq_cmp(a.q->get_mpq_t(), t.get_mpq_t());
  } else {
    mpq_set_d(t.get_mpq_t(), a.d);
    c = mpq_cmp(t.get_mpq_t(), b.q->get_mpq_t());
  }
  return (c > 0) - (c < 0);
}

// linear.cpp's Bound, with each end a double exactly where it is one (the common case) and a
// rational otherwise: lo_d/hi_d (the names range_signs reads) are the exact path's outward
// images down(lo)/up(hi) (the ends themselves when doubles), lo_t/hi_t its get_d() of them
// (truncated toward zero: the float filter's box).
struct FBound {
  bool has_lo = false, has_hi = false;
  bool lo_strict = false, hi_strict = false;
  bool lo_q = false, hi_q = false;  // the end is the rational lo/hi
  double lo_d = 0, hi_d = 0, lo_t = 0, hi_t = 0;
  Rational lo, hi;  // kept across systems (their limbs with them): read only when lo_q/hi_q

  void reset() { has_lo = has_hi = lo_strict = hi_strict = lo_q = hi_q = false; }
  Value lo_value() const { return {lo_d, lo_q ? &lo : nullptr}; }
  Value hi_value() const { return {hi_d, hi_q ? &hi : nullptr}; }

  void tighten_lo(const Value& v, bool strict) {
    const int c = has_lo ? compare(v, lo_value()) : 1;
    if (c > 0) {
      set(v, lo, lo_q, lo_d, lo_t, false);
      lo_strict = strict;
      has_lo = true;
    } else if (c == 0) {
      lo_strict = lo_strict || strict;
    }
  }
  void tighten_hi(const Value& v, bool strict) {
    const int c = has_hi ? compare(v, hi_value()) : -1;
    if (c < 0) {
      set(v, hi, hi_q, hi_d, hi_t, true);
      hi_strict = strict;
      has_hi = true;
    } else if (c == 0) {
      hi_strict = hi_strict || strict;
    }
  }
  bool empty() const {
    if (!has_lo || !has_hi) return false;
    const int c = compare(lo_value(), hi_value());
    return c > 0 || (c == 0 && (lo_strict || hi_strict));
  }
  bool fixed() const { return has_lo && has_hi && compare(lo_value(), hi_value()) == 0; }
  bool rational() const { return (has_lo && lo_q) || (has_hi && hi_q); }

  // Bound::pick as hi + lo exactly (two doubles: the centre or the strict one-sided point may
  // need up to 106 bits), with `near` = linear.cpp's near() of that rational; nullopt where a
  // halving would lose bits. Both ends doubles only (rational(): pick_exact).
  struct Picked {
    double near = 0, hi = 0, lo = 0;
  };
  std::optional<Picked> pick() const {
    if (has_lo && has_hi) {
      const auto [sum, err] = two_sum(lo_d, hi_d);
      const auto halves = [](double v) {
        return v == 0 || std::abs(v) >= 2 * std::numeric_limits<double>::min();
      };
      if (!std::isfinite(sum) || !halves(sum) || !halves(err)) return std::nullopt;
      return nearest(sum / 2, err / 2);
    }
    if (has_lo || has_hi) {
      const double end = has_lo ? lo_d : hi_d;
      if (!(has_lo ? lo_strict : hi_strict)) return Picked{end, end, 0};
      const auto [v, err] = two_sum(end, has_lo ? 1.0 : -1.0);
      if (!std::isfinite(v)) return std::nullopt;
      return nearest(v, err);
    }
    return Picked{};
  }
  // Bound::pick in rationals (an end is rational): (lo + hi) / 2, or one unit inside a strict
  // one-sided bound; its near() is mpq_get_d's (exact_double's, where it answers, is the same).
  double pick_exact(Rational& w) const {
    thread_local Rational t;
    const auto load = [](Rational& out, const Value& v) {
      if (v.q)
        mpq_set(out.get_mpq_t(), v.q->get_mpq_t());
      else
        mpq_set_d(out.get_mpq_t(), v.d);
    };
    if (has_lo && has_hi) {
      load(w, lo_value());
      load(t, hi_value());
      mpq_add(w.get_mpq_t(), w.get_mpq_t(), t.get_mpq_t());
      mpq_div_2exp(w.get_mpq_t(), w.get_mpq_t(), 1);
    } else {
      load(w, has_lo ? lo_value() : hi_value());
      if (has_lo ? lo_strict : hi_strict) w += has_lo ? 1 : -1;
    }
    return w.get_d();
  }

 private:
  static void set(const Value& v, Rational& end, bool& is_q, double& d, double& t, bool upper) {
    is_q = v.q != nullptr;
    if (!is_q) {
      d = t = v.d;
      return;
    }
    mpq_set(end.get_mpq_t(), v.q->get_mpq_t());
    d = upper ? up(end) : down(end);
    t = end.get_d();
  }
  // Knuth's two-sum: a + b = sum + err exactly (sum = fl(a + b)).
  static std::pair<double, double> two_sum(double a, double b) {
    const double sum = a + b, back = sum - a;
    return {sum, (a - (sum - back)) + (b - back)};
  }
  // hi + lo (|lo| <= ulp(hi) / 2) rounded as mpq_get_d rounds it: toward zero.
  static Picked nearest(double hi, double lo) {
    const bool toward_zero = lo != 0 && (lo < 0) != (hi < 0);
    return Picked{toward_zero ? std::nextafter(hi, 0.0) : hi, hi, lo};
  }
};

struct FRow {
  const LinExpr* e;
  Rel rel;
};

// Per-thread buffers: a warm mirror allocates only its answer's point.
struct Scratch {
  std::vector<FBound> box;
  std::vector<FRow> rest;
  std::vector<double> w;           // the point, rounded as near() rounds it
  std::vector<double> w_hi, w_lo;  // exactly: w_hi + w_lo, unless w_q
  std::vector<char> w_q;           // the point's coordinate is the rational wq (a rational box)
  std::vector<Rational> wq;
  Rational bound;  // a one-variable row's bound when it is not a double
  std::vector<int> index;
  std::vector<FloatBound> fbox;
  std::vector<FloatRow> frows;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// -c/a when it is a double that fits exactly (the FMA residual a*v + c is computed exactly and
// is 0 only when v*a = -c, the operands kept far from under- and overflow), else nullopt.
// A zero is +0 (linear.cpp's doubles of a rational 0 are +0.0): 0 - 0 is +0, 0 - x is -x.
double negated(double x) {
  return 0.0 - x;
}

std::optional<double> bound_of(double a, double c) {
  if (a == 1) return negated(c);
  if (a == -1) return c;
  const auto moderate = [](double x) {
    return x == 0 || (std::abs(x) > 0x1p-400 && std::abs(x) < 0x1p400);
  };
  const double v = -c / a;
  if (!moderate(a) || !moderate(c) || !moderate(v) || std::fma(a, v, c) != 0 || !fits(v))
    return std::nullopt;
  return v + 0.0;  // -0 as +0
}

// The bound -c/a of a one-variable row a*w + c rel 0 in rationals (when it is not a double).
void rational_bound(const LinExpr& e, Rational& v) {
  mpq_div(v.get_mpq_t(), e.constant.get_mpq_t(), e.terms().front().c.get_mpq_t());
  mpq_neg(v.get_mpq_t(), v.get_mpq_t());
}

enum class Step : std::uint8_t { Empty, Open, GiveUp };

// linear.cpp's presolve (relax_strict false) into s.box and s.rest.
Step presolve(int num_vars, std::span<const std::span<const LinAtom>> parts, Scratch& s) {
  s.box.resize(static_cast<std::size_t>(num_vars));
  for (FBound& b : s.box) b.reset();
  s.rest.clear();
  for (const auto& part : parts)
    for (const LinAtom& atom : part) {
      const int support = atom.e.support_size();  // no zero coefficient: LinExpr's invariant
      if (support == 0) {
        const int c = sgn(atom.e.constant);
        const bool ok = atom.rel == Rel::Le ? c <= 0 : atom.rel == Rel::Lt ? c < 0 : c == 0;
        if (!ok) return Step::Empty;
        continue;
      }
      if (atom.e.terms().back().var >= s.box.size()) return Step::GiveUp;  // the exact path throws
      if (support >= 2) {
        if (atom.rel == Rel::Eq) return Step::GiveUp;  // substituted away by the exact path
        s.rest.push_back({&atom.e, atom.rel});
        continue;
      }
      const auto a = exact(atom.e.terms().front().c);
      if (!a) return Step::GiveUp;
      const auto c = exact(atom.e.constant);
      const auto d = c ? bound_of(*a, *c) : std::nullopt;
      Value v;
      if (d) {
        v.d = *d;
      } else {  // not a double: the rational (as the exact path has it)
        rational_bound(atom.e, s.bound);
        v.q = &s.bound;
      }
      FBound& b = s.box[atom.e.terms().front().var];
      const bool strict = atom.rel == Rel::Lt;
      if (atom.rel == Rel::Eq) {
        b.tighten_lo(v, false);
        b.tighten_hi(v, false);
      } else if (*a > 0) {
        b.tighten_hi(v, strict);
      } else {
        b.tighten_lo(v, strict);
      }
    }
  for (const FBound& b : s.box)
    if (b.empty()) return Step::Empty;
  std::size_t kept = 0;
  for (const FRow& row : s.rest) {
    const SpanSigns f = range_signs(*row.e, s.box);
    const RowFate fate = row_fate(row.rel, f.has_lo, f.lo, f.has_hi, f.hi, false);
    if (fate == RowFate::Undecided) return Step::GiveUp;  // the exact range decides there
    if (fate == RowFate::Empty) return Step::Empty;
    if (fate != RowFate::Implied) s.rest[kept++] = row;
  }
  s.rest.resize(kept);
  return Step::Open;
}

// holds_at of linear.cpp where sign_at is certain: 1 holds, 0 fails, -1 the exact value decides.
int holds_at(const FRow& r, std::span<const double> w, bool strict) {
  if (r.rel == Rel::Eq) return -1;  // only a zero sign that is exact would hold
  const int s = sign_at(*r.e, w);
  if (s != 0) return s < 0 ? 1 : 0;
  (void)strict;
  return -1;
}

// all_hold / strictly_inside: 1 all hold, 0 one fails, -1 undecided.
int all_hold(std::span<const FRow> rows, std::span<const double> w, bool strict) {
  bool undecided = false;
  for (const FRow& r : rows) {
    const int h = holds_at(r, w, strict);
    if (h == 0) return 0;  // the exact path stops at the first failing row as well
    if (h < 0) undecided = true;
  }
  return undecided ? -1 : 1;
}

FeasibleResult answer(const Scratch& s) {
  FeasibleResult r;
  r.feasible = true;
  r.point.resize(s.w_hi.size());
  thread_local Rational lo;
  for (std::size_t j = 0; j < s.w_hi.size(); ++j) {
    if (s.w_q[j]) {
      r.point[j] = s.wq[j];
      continue;
    }
    mpq_set_d(r.point[j].get_mpq_t(), s.w_hi[j]);
    if (s.w_lo[j] == 0) continue;
    mpq_set_d(lo.get_mpq_t(), s.w_lo[j]);
    mpq_add(r.point[j].get_mpq_t(), r.point[j].get_mpq_t(), lo.get_mpq_t());
  }
  return r;
}

// a.b + c of the fixed variables' contributions to a row, when every product and sum is exact
// (error-free: the FMA residual of each product and Knuth's two-sum error are zero).
std::optional<double> exact_sum(double acc, double a, double b) {
  const double p = a * b;
  if (!std::isfinite(p) || std::fma(a, b, -p) != 0) return std::nullopt;
  const double sum = acc + p, back = sum - acc;
  if (!std::isfinite(sum) || (acc - (sum - back)) + (p - back) != 0) return std::nullopt;
  return sum;
}

// The float filter's rows and box exactly as linear.cpp's float_filter builds them (the same
// doubles): false when a value there is not reproduced exactly.
bool filter_input(int num_vars, Scratch& s, int& n) {
  s.index.assign(static_cast<std::size_t>(num_vars), -1);
  s.fbox.clear();
  n = 0;
  for (int j = 0; j < num_vars; ++j) {
    const FBound& b = s.box[static_cast<std::size_t>(j)];
    if (b.fixed()) continue;
    s.index[static_cast<std::size_t>(j)] = n++;
    s.fbox.push_back({b.has_lo, b.has_hi, b.has_lo ? b.lo_t : 0.0, b.has_hi ? b.hi_t : 0.0});
  }
  if (s.frows.size() < s.rest.size()) s.frows.resize(s.rest.size());
  for (std::size_t i = 0; i < s.rest.size(); ++i) {
    const FRow& row = s.rest[i];
    if (row.rel == Rel::Eq) return false;  // the exact filter is unsure: CGAL
    FloatRow& r = s.frows[i];
    r.a.assign(static_cast<std::size_t>(n), 0.0);
    // b = -(c + the fixed variables' terms), rounded as mpq_get_d does (toward zero, which
    // commutes with the sign): near(c) alone when no fixed variable is read, else exactly
    bool reads_fixed = false;
    for (const LinTerm& t : row.e->terms()) {
      const int k = s.index[t.var];
      if (k >= 0)
        r.a[static_cast<std::size_t>(k)] = near(t.c);  // = t.c.get_d(): near is exact or get_d
      else
        reads_fixed = true;
    }
    if (!reads_fixed) {
      r.b = negated(near(row.e->constant));
      continue;
    }
    std::optional<double> c = exact(row.e->constant);
    for (const LinTerm& t : row.e->terms()) {
      if (s.index[t.var] >= 0) continue;
      const auto a = exact(t.c);
      if (!c || !a || s.box[t.var].lo_q) return false;
      c = exact_sum(*c, *a, s.box[t.var].lo_d);
    }
    if (!c) return false;
    r.b = negated(*c);
  }
  return true;
}

// A rigorous proof that sum_i y_i e_i(w) > 0 on the whole box (then no point satisfies every
// row: linear.cpp's certificate, Neumaier–Shcherbina). With r_j = sum_i y_i a_ij and
// C = sum_i y_i c_i computed in double, |r~_j - r_j| <= e_j and |C~ - C| <= e_C (the margin of
// certain_sign over the products' magnitudes), and the minimum of r_j w_j over [lo_j, hi_j] is
// at least r~_j w_end - e_j |w_end| (w_end the end r~_j's certain sign points to), or
// -(|r~_j| + e_j) max(|lo_j|, |hi_j|) when the sign is not certain. The lower bound is then
// the computed sum less its own rounding margin and the e terms, all rounded upward.
bool certificate_proves_empty(const Scratch& s, std::span<const double> y, int num_vars) {
  const std::size_t m = s.rest.size();
  thread_local std::vector<double> r, mag;
  thread_local std::vector<char> read;  // a row with y_i > 0 reads w_j (r_j may still be 0)
  r.assign(static_cast<std::size_t>(num_vars), 0.0);
  mag.assign(static_cast<std::size_t>(num_vars), 0.0);
  read.assign(static_cast<std::size_t>(num_vars), 0);
  double C = 0, magC = 0;
  bool any = false;
  for (std::size_t i = 0; i < m; ++i) {
    const double yi = y[i];
    if (!(yi > 0) || !std::isfinite(yi)) continue;
    any = true;
    // c_i or a double below it (y_i > 0: a lower bound of the sum stays one)
    const double pc = yi * down(s.rest[i].e->constant);
    C += pc;
    magC += std::abs(pc);
    for (const LinTerm& t : s.rest[i].e->terms()) {
      const auto a = exact(t.c);
      if (!a) return false;
      const double p = yi * *a;
      r[t.var] += p;
      mag[t.var] += std::abs(p);
      read[t.var] = 1;
    }
  }
  if (!any) return false;
  const double gamma = 4.0 * (static_cast<double>(m) + 4.0) * kU;
  double sum = C, sum_mag = std::abs(C), extra = gamma * magC + 0x1p-1000;
  for (int j = 0; j < num_vars; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    if (!read[uj]) continue;  // no row reads w_j: r_j = 0 exactly
    const double e = gamma * mag[uj] + 0x1p-1000;
    const FBound& b = s.box[uj];
    double term = 0, err = 0;
    if (std::abs(r[uj]) > e) {
      const bool low = r[uj] > 0;  // the minimum takes the low end for r_j > 0
      if (!(low ? b.has_lo : b.has_hi)) return false;
      const double end = low ? b.lo_d : b.hi_d;
      term = r[uj] * end;
      err = e * std::abs(end);
    } else {
      if (!b.has_lo || !b.has_hi) return false;
      term = -(std::abs(r[uj]) + e) * std::max(std::abs(b.lo_d), std::abs(b.hi_d));
    }
    sum += term;
    sum_mag += std::abs(term);
    extra += err;
  }
  const double margin =
      (4.0 * (static_cast<double>(num_vars) + 4.0) * kU * sum_mag + 0x1p-1000 + extra) *
      (1 + 16 * kU);
  return std::isfinite(sum) && std::isfinite(margin) && sum > margin;
}

}  // namespace

std::optional<FeasibleResult> fast_find_point(int num_vars,
                                              std::span<const std::span<const LinAtom>> parts,
                                              PointKind kind) {
  Scratch& s = scratch();
  const Step step = presolve(num_vars, parts, s);
  if (step == Step::GiveUp) return std::nullopt;
  if (step == Step::Empty) {
    ++lp_stats().systems;
    ++lp_stats().fast;
    ++lp_stats().presolved;
    return FeasibleResult{};
  }
  // the box point (decide's first try)
  s.w.resize(static_cast<std::size_t>(num_vars));
  s.w_hi.resize(s.w.size());
  s.w_lo.resize(s.w.size());
  s.w_q.assign(s.w.size(), 0);
  if (s.wq.size() < s.w.size()) s.wq.resize(s.w.size());
  for (std::size_t j = 0; j < s.box.size(); ++j) {
    if (s.box[j].rational()) {
      s.w[j] = s.box[j].pick_exact(s.wq[j]);
      s.w_q[j] = 1;
      continue;
    }
    const auto v = s.box[j].pick();
    if (!v) return std::nullopt;
    s.w[j] = v->near;
    s.w_hi[j] = v->hi;
    s.w_lo[j] = v->lo;
  }
  const int at_box = s.rest.empty() ? 1 : all_hold(s.rest, s.w, kind == PointKind::Central);
  if (at_box < 0) return std::nullopt;
  if (at_box == 1) {
    ++lp_stats().systems;
    ++lp_stats().fast;
    ++lp_stats().presolved;
    return answer(s);
  }
  // the float filter, on the same inputs as the exact path's
  int n = 0;
  if (!filter_input(num_vars, s, n)) return std::nullopt;
  const FilterResult f =
      float_slack_lp(n, s.fbox, std::span<const FloatRow>(s.frows.data(), s.rest.size()));
  if (f.kind == FilterResult::Kind::Point) {
    for (int j = 0; j < num_vars; ++j) {
      const int k = s.index[static_cast<std::size_t>(j)];
      if (k < 0) continue;
      const double v = f.w[static_cast<std::size_t>(k)];
      if (!std::isfinite(v)) return std::nullopt;
      s.w[static_cast<std::size_t>(j)] = s.w_hi[static_cast<std::size_t>(j)] = v;
      s.w_lo[static_cast<std::size_t>(j)] = 0;
      s.w_q[static_cast<std::size_t>(j)] = 0;
    }
    for (std::size_t j = 0; j < s.box.size(); ++j) {
      // a fixed variable keeps its centre, its value (the box is not empty: no end is strict)
      if (s.index[j] < 0) continue;
      const FBound& b = s.box[j];
      const Value v{s.w[j], nullptr};
      if (b.has_lo && compare(v, b.lo_value()) < (b.lo_strict ? 1 : 0)) return std::nullopt;
      if (b.has_hi && compare(v, b.hi_value()) > (b.hi_strict ? -1 : 0)) return std::nullopt;
    }
    if (all_hold(s.rest, s.w, false) != 1) return std::nullopt;
    ++lp_stats().systems;
    ++lp_stats().fast;
    ++lp_stats().filtered;
    return answer(s);
  }
  if (f.kind == FilterResult::Kind::Certificate && certificate_proves_empty(s, f.y, num_vars)) {
    ++lp_stats().systems;
    ++lp_stats().fast;
    ++lp_stats().filtered;
    return FeasibleResult{};
  }
  return std::nullopt;
}

}  // namespace mmca::analysis::detail
