// The exact path's presolve (see presolve.hpp and linear.cpp's outline of find_point).
#include "presolve.hpp"

#include <stdexcept>

namespace mmca::analysis::detail {

void range_over_box(const LinExpr& e, const std::vector<Bound>& box, Span& s) {
  s.has_lo = s.has_hi = true;
  s.lo = e.constant;
  s.hi = e.constant;
  for (const LinTerm& t : e.terms()) {
    const Rational& a = t.c;
    const Bound& b = box[t.var];
    const bool pos = a > 0;
    // min of a*w_j: a*lo if a > 0 else a*hi; max the other way round
    if (s.has_lo) {
      if (pos ? b.has_lo : b.has_hi) {
        mpq_mul(s.tmp.get_mpq_t(), a.get_mpq_t(), (pos ? b.lo : b.hi).get_mpq_t());
        mpq_add(s.lo.get_mpq_t(), s.lo.get_mpq_t(), s.tmp.get_mpq_t());
      } else {
        s.has_lo = false;
      }
    }
    if (s.has_hi) {
      if (pos ? b.has_hi : b.has_lo) {
        mpq_mul(s.tmp.get_mpq_t(), a.get_mpq_t(), (pos ? b.hi : b.lo).get_mpq_t());
        mpq_add(s.hi.get_mpq_t(), s.hi.get_mpq_t(), s.tmp.get_mpq_t());
      } else {
        s.has_hi = false;
      }
    }
  }
}

namespace {

// Boxes come from a per-thread pool: a Bound's rationals keep their limbs from one decision to
// the next, so a warm presolve allocates nothing for its box.
std::vector<std::vector<Bound>>& box_pool() {
  thread_local std::vector<std::vector<Bound>> pool;
  return pool;
}

// The unsettled rows' vectors come from a per-thread pool as well (no allocation once warm).
std::vector<std::vector<Row>>& row_pool() {
  thread_local std::vector<std::vector<Row>> pool;
  return pool;
}

}  // namespace

Presolved::Presolved(std::size_t num_vars) {
  auto& pool = box_pool();
  if (!pool.empty()) {
    box = std::move(pool.back());
    pool.pop_back();
  }
  box.resize(num_vars);
  for (Bound& b : box) b.reset();
  auto& rows = row_pool();
  if (!rows.empty()) {
    rest = std::move(rows.back());
    rows.pop_back();
    rest.clear();
  }
}
Presolved::~Presolved() {
  auto& pool = box_pool();
  if (box.capacity() > 0 && pool.size() < 32) pool.push_back(std::move(box));
  auto& rows = row_pool();
  if (rest.capacity() > 0 && rows.size() < 32) rows.push_back(std::move(rest));
}

// The unsettled rows as atoms (a copy: only for the CGAL layer).
std::vector<LinAtom> atoms_of(const std::vector<Row>& rows) {
  std::vector<LinAtom> atoms;
  atoms.reserve(rows.size());
  for (const Row& r : rows) atoms.push_back({*r.e, r.rel});
  return atoms;
}

Presolved presolve(int num_vars, Parts parts, bool relax_strict) {
  Presolved p(static_cast<std::size_t>(num_vars));
  for (const auto& part : parts)
    for (const LinAtom& atom : part) {
      const Rel rel = relax_strict && atom.rel == Rel::Lt ? Rel::Le : atom.rel;
      // LinExpr holds no zero coefficient (add_term tests the numerator's sign), so a row of
      // support 1 has a coefficient to divide by
      const int support = atom.e.support_size();
      const std::size_t var = support > 0 ? atom.e.terms().back().var : 0;
      if (var >= p.box.size() && support > 0)
        throw std::out_of_range("find_point: constraint on a variable past num_vars");
      if (support == 0) {
        const int c = sgn(atom.e.constant);
        const bool ok = rel == Rel::Le ? c <= 0 : rel == Rel::Lt ? c < 0 : c == 0;
        if (!ok) {
          p.status = Presolve::Empty;
          return p;
        }
        continue;
      }
      if (support == 1) {
        // a*w + c rel 0  <=>  w rel' -c/a, flipped when a < 0
        const Rational& a = atom.e.terms().front().c;
        thread_local Rational v;
        if (mpz_cmp_ui(mpq_denref(a.get_mpq_t()), 1) == 0 &&
            mpz_cmpabs_ui(mpq_numref(a.get_mpq_t()), 1) == 0) {
          // a = +-1 (most bounds): -c/a is -c or c, no division and no gcd
          if (sgn(a) > 0)
            mpq_neg(v.get_mpq_t(), atom.e.constant.get_mpq_t());
          else
            mpq_set(v.get_mpq_t(), atom.e.constant.get_mpq_t());
        } else {
          mpq_div(v.get_mpq_t(), atom.e.constant.get_mpq_t(), a.get_mpq_t());
          mpq_neg(v.get_mpq_t(), v.get_mpq_t());
        }
        Bound& b = p.box[var];
        const bool strict = rel == Rel::Lt;
        if (rel == Rel::Eq) {
          b.tighten_lo(v, false);
          b.tighten_hi(v, false);
        } else if (a > 0) {
          b.tighten_hi(v, strict);
        } else {
          b.tighten_lo(v, strict);
        }
        continue;
      }
      p.rest.push_back(Row{&atom.e, rel});
    }
  for (const Bound& b : p.box)
    if (b.empty()) {
      p.status = Presolve::Empty;
      return p;
    }
  // Constraints whose range over the closed box excludes or implies them.
  std::size_t kept = 0;  // the rows kept are compacted to the front of p.rest
  thread_local Span s;
  for (const Row& atom : p.rest) {
    const SpanSigns f = range_signs(*atom.e, p.box);
    RowFate fate = row_fate(atom.rel, f.has_lo, f.lo, f.has_hi, f.hi, false);
    if (fate == RowFate::Undecided) {
      range_over_box(*atom.e, p.box, s);
      fate = row_fate(atom.rel, s.has_lo, s.has_lo ? sgn(s.lo) : 0, s.has_hi,
                      s.has_hi ? sgn(s.hi) : 0, true);
    }
    if (fate == RowFate::Empty) {
      p.status = Presolve::Empty;
      return p;
    }
    if (fate != RowFate::Implied) p.rest[kept++] = atom;
  }
  p.rest.resize(kept);
  return p;
}

std::vector<Rational> box_point(const std::vector<Bound>& box) {
  std::vector<Rational> w(box.size());
  for (std::size_t j = 0; j < box.size(); ++j) w[j] = box[j].pick();
  return w;
}

std::vector<VarBound> closed_bounds(const std::vector<Bound>& box, std::size_t extra) {
  std::vector<VarBound> b(box.size() + extra);
  for (std::size_t j = 0; j < box.size(); ++j) {
    b[j].has_lo = box[j].has_lo;
    b[j].has_hi = box[j].has_hi;
    b[j].lo = box[j].lo;
    b[j].hi = box[j].hi;
  }
  return b;
}

}  // namespace mmca::analysis::detail
