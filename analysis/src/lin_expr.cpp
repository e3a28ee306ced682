// Exact rationals from doubles and back, and the sparse affine forms (LinExpr) the analyses
// build their constraint systems from (see linear.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "block_pool.hpp"
#include "gmp_pool.hpp"
#include "mmca/analysis/linear.hpp"

namespace mmca::analysis {

namespace detail {
namespace {
struct GlobalNew {
  static void* allocate(std::size_t n) { return ::operator new(n); }
  // Unsized: clang (14) does not declare the sized ::operator delete without -fsized-deallocation.
  static void release(void* p, std::size_t /*bytes*/) { ::operator delete(p); }
};
// arrays of 1..8 terms, at most kPoolBudgetBytes of them per thread
using TermPool = BlockPool<GlobalNew, sizeof(LinTerm), 8, kPoolBudgetBytes>;
}  // namespace

void* term_allocate(std::size_t bytes) {
  return TermPool::allocate(bytes);
}
void term_release(void* p, std::size_t bytes) noexcept {
  TermPool::release(p, bytes);
}
}  // namespace detail

Rational to_rational(double v) {
  if (!std::isfinite(v)) throw std::invalid_argument("to_rational: value is not finite");
  Rational q;
  mpq_set_d(q.get_mpq_t(), v);  // exact: a finite double is a dyadic rational
  return q;
}

std::optional<double> exact_double(const Rational& q) {
  if constexpr (GMP_NUMB_BITS < 64) return std::nullopt;
  const mpz_srcptr num = mpq_numref(q.get_mpq_t()), den = mpq_denref(q.get_mpq_t());
  if (mpz_size(num) > 1 || mpz_size(den) != 1) return std::nullopt;
  const mp_limb_t n = mpz_getlimbn(num, 0), m = mpz_getlimbn(den, 0);
  constexpr mp_limb_t kMantissa = mp_limb_t{1} << 53, kMaxDen = mp_limb_t{1} << 62;
  if (n >= kMantissa || (m & (m - 1)) != 0 || m > kMaxDen) return std::nullopt;
  // n and m are doubles exactly, and dividing by a power of two (no underflow here) is exact
  const double d = static_cast<double>(n) / static_cast<double>(m);
  return mpz_sgn(num) < 0 ? -d : d;
}

double to_double(const Rational& q) {
  if (const auto e = exact_double(q)) return *e;
  double d = q.get_d();  // truncates toward zero; pick the nearest of d and its neighbours
  double best = d;
  Rational best_err = abs(Rational(to_rational(d) - q));
  for (double c : {std::nextafter(d, std::numeric_limits<double>::infinity()),
                   std::nextafter(d, -std::numeric_limits<double>::infinity())}) {
    if (!std::isfinite(c)) continue;
    Rational err = abs(Rational(to_rational(c) - q));
    if (err < best_err) {
      best_err = err;
      best = c;
    }
  }
  return best;
}

std::string to_string(const Rational& q) {
  return q.get_str();
}

// ---- LinExpr ----------------------------------------------------------------------------------

namespace {
const Rational kZero = 0;

bool by_var(const LinTerm& t, std::size_t j) {
  return t.var < j;
}

// a += sign * b over sorted term lists (one merge, zero sums dropped).
void merge_into(LinTerms& a, const LinTerms& b, bool subtract) {
  if (b.empty()) return;
  LinTerms out;
  out.reserve(a.size() + b.size());
  std::size_t i = 0, k = 0;
  while (i < a.size() || k < b.size()) {
    if (k == b.size() || (i < a.size() && a[i].var < b[k].var)) {
      out.push_back(std::move(a[i++]));
    } else if (i == a.size() || b[k].var < a[i].var) {
      out.emplace_back(b[k].var, subtract ? Rational(-b[k].c) : b[k].c);
      ++k;
    } else {
      if (subtract)
        a[i].c -= b[k].c;
      else
        a[i].c += b[k].c;
      if (sgn(a[i].c) != 0) out.push_back(std::move(a[i]));
      ++i;
      ++k;
    }
  }
  a = std::move(out);
}
}  // namespace

LinExpr LinExpr::dense(std::span<const Rational> coeff, const Rational& constant) {
  LinExpr e;
  e.constant = constant;
  for (std::size_t j = 0; j < coeff.size(); ++j)
    if (sgn(coeff[j]) != 0) e.terms_.emplace_back(j, coeff[j]);
  return e;
}

const Rational& LinExpr::at(std::size_t j) const {
  const auto it = std::lower_bound(terms_.begin(), terms_.end(), j, by_var);
  return it != terms_.end() && it->var == j ? it->c : kZero;
}

void LinExpr::add_term(std::size_t j, const Rational& c) {
  if (sgn(c) == 0) return;
  const auto it = std::lower_bound(terms_.begin(), terms_.end(), j, by_var);
  if (it == terms_.end() || it->var != j) {
    terms_.insert(it, LinTerm{j, c});
    return;
  }
  it->c += c;
  if (sgn(it->c) == 0) terms_.erase(it);
}

namespace {
bool is_unit(const Rational& q) {  // q = 1 or q = -1
  return mpz_cmp_ui(mpq_denref(q.get_mpq_t()), 1) == 0 &&
         mpz_cmpabs_ui(mpq_numref(q.get_mpq_t()), 1) == 0;
}
}  // namespace

Rational LinExpr::eval(std::span<const Rational> w) const {
  // through GMP's C interface: a unit coefficient adds or subtracts w_j (no product, whose
  // canonicalization takes two gcds), and a form that is one term over 0 starts from it
  Rational s;
  std::size_t k = 0;
  if (sgn(constant) == 0 && !terms_.empty() && is_unit(terms_[0].c)) {
    mpq_set(s.get_mpq_t(), w[terms_[0].var].get_mpq_t());
    if (sgn(terms_[0].c) < 0) mpq_neg(s.get_mpq_t(), s.get_mpq_t());
    k = 1;
  } else {
    mpq_set(s.get_mpq_t(), constant.get_mpq_t());
  }
  thread_local Rational prod;
  for (; k < terms_.size(); ++k) {
    const LinTerm& t = terms_[k];
    const mpq_srcptr x = w[t.var].get_mpq_t();
    if (!is_unit(t.c)) {
      mpq_mul(prod.get_mpq_t(), t.c.get_mpq_t(), x);
      mpq_add(s.get_mpq_t(), s.get_mpq_t(), prod.get_mpq_t());
    } else if (sgn(t.c) > 0) {
      mpq_add(s.get_mpq_t(), s.get_mpq_t(), x);
    } else {
      mpq_sub(s.get_mpq_t(), s.get_mpq_t(), x);
    }
  }
  return s;
}

LinExpr& LinExpr::operator+=(const LinExpr& o) {
  merge_into(terms_, o.terms_, false);
  constant += o.constant;
  return *this;
}

LinExpr& LinExpr::operator-=(const LinExpr& o) {
  merge_into(terms_, o.terms_, true);
  constant -= o.constant;
  return *this;
}

LinExpr& LinExpr::operator*=(const Rational& c) {
  if (sgn(c) == 0) {
    terms_.clear();
  } else {
    for (LinTerm& t : terms_) t.c *= c;
  }
  constant *= c;
  return *this;
}

bool operator==(const LinExpr& a, const LinExpr& b) {
  if (a.constant != b.constant || a.terms_.size() != b.terms_.size()) return false;
  for (std::size_t k = 0; k < a.terms_.size(); ++k)
    if (a.terms_[k].var != b.terms_[k].var || a.terms_[k].c != b.terms_[k].c) return false;
  return true;
}

LinExpr lin_const(const Rational& c) {
  LinExpr e;
  e.constant = c;
  return e;
}

LinExpr lin_var(std::size_t j) {
  LinExpr e;
  e.terms_.emplace_back(j, 1);
  return e;
}

bool LinAtom::holds(std::span<const Rational> w) const {
  return holds_value(e.eval(w), rel);
}

bool LinAtom::holds_value(const Rational& v, Rel rel) {
  switch (rel) {
    case Rel::Le:
      return v <= 0;
    case Rel::Lt:
      return v < 0;
    case Rel::Eq:
      return v == 0;
  }
  return false;
}

namespace {

// out = a * b, a copy or a negation when either factor is +-1 (substitution maps are mostly
// unit coefficients: GMP's product would still take two gcds).
void mul_into(Rational& out, const Rational& a, const Rational& b) {
  if (is_unit(a)) {
    mpq_set(out.get_mpq_t(), b.get_mpq_t());
    if (sgn(a) < 0) mpq_neg(out.get_mpq_t(), out.get_mpq_t());
  } else if (is_unit(b)) {
    mpq_set(out.get_mpq_t(), a.get_mpq_t());
    if (sgn(b) < 0) mpq_neg(out.get_mpq_t(), out.get_mpq_t());
  } else {
    mpq_mul(out.get_mpq_t(), a.get_mpq_t(), b.get_mpq_t());
  }
}

}  // namespace

LinExpr substitute(const LinExpr& e, std::span<const LinExpr> map) {
  // r = constant + sum_j c_j * map[j], accumulated densely in a per-thread scratch row (its
  // rationals keep their limbs between calls), then written back sparsely.
  thread_local std::vector<Rational> acc;
  thread_local std::vector<unsigned char> touched;
  LinExpr r = lin_const(e.constant);
  std::size_t width = 0;
  for (const LinTerm& t : e.terms_) {
    if (t.var >= map.size()) throw std::out_of_range("substitute: variable without a mapping");
    width = std::max(width, map[t.var].width());
  }
  if (acc.size() < width) {
    acc.resize(width);
    touched.resize(width, 0);
  }
  thread_local Rational prod;
  for (const LinTerm& t : e.terms_) {
    const LinExpr& m = map[t.var];
    for (const LinTerm& mt : m.terms_) {
      if (touched[mt.var]) {
        mul_into(prod, t.c, mt.c);
        mpq_add(acc[mt.var].get_mpq_t(), acc[mt.var].get_mpq_t(), prod.get_mpq_t());
      } else {
        mul_into(acc[mt.var], t.c, mt.c);
        touched[mt.var] = 1;
      }
    }
    if (m.constant != 0) {
      mul_into(prod, t.c, m.constant);
      mpq_add(r.constant.get_mpq_t(), r.constant.get_mpq_t(), prod.get_mpq_t());
    }
  }
  std::size_t nonzero = 0;  // the terms' array at its final size at once (no regrowth)
  for (std::size_t k = 0; k < width; ++k) nonzero += touched[k] && sgn(acc[k]) != 0 ? 1 : 0;
  r.terms_.reserve(nonzero);
  for (std::size_t k = 0; k < width; ++k) {
    if (!touched[k]) continue;
    touched[k] = 0;
    if (sgn(acc[k]) != 0) r.terms_.emplace_back(k, acc[k]);
  }
  return r;
}

PoolBytes pool_free_bytes() {
  return {detail::gmp_pool_free_bytes(), detail::TermPool::free_bytes(),
          detail::gmp_pool_returned_bytes(), detail::TermPool::returned_bytes(),
          detail::kPoolBudgetBytes};
}

LpStats& lp_stats() {
  thread_local LpStats stats;
  return stats;
}

}  // namespace mmca::analysis
