// Exact linear arithmetic for the analyses: affine forms over exact rationals and the decision
// procedure for conjunctions of linear constraints.
//
// Every double of the IR is a dyadic rational and converts to a Rational without error, so a
// constraint system built from the IR is decided exactly: a box/interval presolve in rationals
// settles the easy systems, a floating-point simplex whose answers are verified in rationals
// settles most others, the rest goes to CGAL's exact LP solver
// (CGAL::Quadratic_program<CGAL::Gmpq>, solve_linear_program) in src/exact_lp.cpp, the only
// translation unit that includes CGAL. Strict inequalities are decided soundly: a slack t is
// maximized in a.w + t <= b and the system is feasible iff t* > 0, exactly.
#pragma once

#include <gmpxx.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mmca::analysis {

/// GMP's rule holds for every Rational the analyses are given: canonical (numerator and
/// denominator coprime, denominator positive). gmpxx's mpq_class(num, den) constructor does not
/// reduce; call canonicalize() after it. A non-canonical zero such as 0/4 compares equal to 0 or
/// not depending on whether the compiler folded the literal (gmpxx's __GMPXX_CONSTANT).
using Rational = mpq_class;

/// The exact rational value of a finite double (throws std::invalid_argument for NaN/inf).
Rational to_rational(double v);
/// Nearest double (ties to even, through GMP's mpq -> double, which truncates; we round).
double to_double(const Rational& q);
/// q as a double when the conversion is exact, cheaply: a numerator below 2^53 over a power of
/// two up to 2^62 (the form of every rational to_rational makes, unless huge or tiny); nullopt
/// otherwise (q may still be a double: ask to_double).
std::optional<double> exact_double(const Rational& q);
/// "3", "-1/3".
std::string to_string(const Rational& q);

/// One term c * w_var of a LinExpr.
struct LinTerm {
  std::size_t var = 0;
  Rational c;

  LinTerm() = default;
  LinTerm(std::size_t v, Rational q) : var(v), c(std::move(q)) {}
  LinTerm(const LinTerm&) = default;
  LinTerm& operator=(const LinTerm&) = default;
  LinTerm(LinTerm&&) noexcept = default;  // see LinExpr's move
  LinTerm& operator=(LinTerm&&) noexcept = default;
};

namespace detail {
/// LinExpr's term arrays come from per-thread free lists of exact sizes (lin_expr.cpp): the
/// exact analyses copy millions of short forms, and glibc's malloc was a fifth of their time.
void* term_allocate(std::size_t bytes);
void term_release(void* p, std::size_t bytes) noexcept;

template <class T>
struct TermAllocator {
  using value_type = T;
  TermAllocator() = default;
  template <class U>
  TermAllocator(const TermAllocator<U>& /*other*/) noexcept {
  }  // the rebind of a stateless allocator
  T* allocate(std::size_t n) { return static_cast<T*>(term_allocate(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { term_release(p, n * sizeof(T)); }
  friend bool operator==(const TermAllocator&, const TermAllocator&) { return true; }
};
}  // namespace detail

/// The nonzero terms of a LinExpr, sorted by variable.
using LinTerms = std::vector<LinTerm, detail::TermAllocator<LinTerm>>;

/// sum_j c_j * w_j + constant, over the variables w of one problem, stored sparsely: `terms`
/// holds the nonzero coefficients, sorted by variable (the rows of the analyses read two or
/// three of a dozen variables, and every stored rational costs GMP two allocations to copy).
class LinExpr {
 public:
  Rational constant = 0;

  LinExpr() = default;
  LinExpr(const LinExpr&) = default;
  LinExpr& operator=(const LinExpr&) = default;
  // gmpxx's move leaves a valid zero behind (it cannot fail short of out-of-memory, on which GMP
  // aborts): noexcept lets vectors of atoms grow by moving instead of copying every rational.
  LinExpr(LinExpr&&) noexcept = default;
  LinExpr& operator=(LinExpr&&) noexcept = default;

  /// sum_j coeff[j] * w_j + constant from a dense coefficient list.
  static LinExpr dense(std::span<const Rational> coeff, const Rational& constant = 0);

  /// The nonzero terms, sorted by variable. Read-only: every write goes through add_term, the
  /// arithmetic operators or substitute, which keep the invariant that no coefficient is zero.
  const LinTerms& terms() const { return terms_; }
  /// Coefficient of w_j (0 when absent).
  const Rational& at(std::size_t j) const;
  /// Adds c * w_j; a coefficient that becomes zero is removed. Zero is tested by the sign of the
  /// numerator, so a non-canonical zero (0/4, from gmpxx's (num, den) constructor without
  /// canonicalize) is still zero: `q == 0` reads the denominator too when the compiler has not
  /// folded the literal (-O0), and presolve's one-variable bound -c/a divides by the coefficient.
  void add_term(std::size_t j, const Rational& c);
  bool is_constant() const { return terms_.empty(); }
  Rational eval(std::span<const Rational> w) const;
  /// The number of variables with a nonzero coefficient.
  int support_size() const { return static_cast<int>(terms_.size()); }
  /// One past the largest variable with a nonzero coefficient (0 for a constant).
  std::size_t width() const { return terms_.empty() ? 0 : terms_.back().var + 1; }

  LinExpr& operator+=(const LinExpr& o);
  LinExpr& operator-=(const LinExpr& o);
  LinExpr& operator*=(const Rational& c);
  friend LinExpr operator+(LinExpr a, const LinExpr& b) { return a += b; }
  friend LinExpr operator-(LinExpr a, const LinExpr& b) { return a -= b; }
  friend LinExpr operator*(LinExpr a, const Rational& c) { return a *= c; }
  friend LinExpr operator-(LinExpr a) { return a *= Rational(-1); }
  friend bool operator==(const LinExpr& a, const LinExpr& b);
  friend LinExpr lin_var(std::size_t j);
  friend LinExpr substitute(const LinExpr& e, std::span<const LinExpr> map);

 private:
  LinTerms terms_;  // sorted by var, no zero coefficient
};

/// A constant LinExpr.
LinExpr lin_const(const Rational& c);
/// The variable w_j.
LinExpr lin_var(std::size_t j);

/// Relation of a constraint `e rel 0`.
enum class Rel : std::uint8_t { Le, Lt, Eq };

struct LinAtom {
  LinExpr e;
  Rel rel = Rel::Le;
  bool holds(std::span<const Rational> w) const;
  /// Whether `v rel 0`.
  static bool holds_value(const Rational& v, Rel rel);
};

/// Substitutes w_j := map[j] (an affine form over other variables) into `e`.
LinExpr substitute(const LinExpr& e, std::span<const LinExpr> map);

// ---- the decision procedure -------------------------------------------------------------------

struct FeasibleResult {
  bool feasible = false;
  std::vector<Rational> point;  // a point of the set when feasible (size num_vars)
};

/// What kind of point find_point returns for a feasible system.
enum class PointKind : std::uint8_t {
  Any,      // any point of the set (cheapest)
  Central,  // a point that maximizes the smallest slack over the inequalities (capped at 1):
            // away from the boundaries where possible, so that it survives rounding to double
};

/// Decides exactly whether { w in Q^n : every atom holds } is empty; returns a point if not.
FeasibleResult find_point(int num_vars, std::span<const LinAtom> atoms,
                          PointKind kind = PointKind::Any);
/// The same over the conjunction of several lists of atoms (no copy of them is made).
FeasibleResult find_point(int num_vars, std::span<const std::span<const LinAtom>> parts,
                          PointKind kind = PointKind::Any);

struct MaxResult {
  enum class Status : std::uint8_t { Infeasible, Unbounded, Optimal };
  Status status = Status::Infeasible;
  Rational value = 0;           // the supremum when Optimal
  std::vector<Rational> point;  // a maximizer of the closure when Optimal
};

/// sup { objective(w) : atoms } computed exactly. Strict atoms are relaxed to their closure,
/// which has the same supremum whenever the strict set is nonempty (the caller's business).
MaxResult maximize(int num_vars, std::span<const LinAtom> atoms, const LinExpr& objective);
MaxResult maximize(int num_vars, std::span<const std::span<const LinAtom>> parts,
                   const LinExpr& objective);

/// A cheap exact upper bound of `objective` over the set, from the box the one-variable
/// constraints span (no LP): `empty` when that box (or a constraint over it) is empty, `upper`
/// unset when the box does not bound the objective. Never below the true supremum.
struct BoundResult {
  bool empty = false;
  std::optional<Rational> upper;
};
BoundResult box_upper_bound(int num_vars, std::span<const LinAtom> atoms, const LinExpr& objective);
BoundResult box_upper_bound(int num_vars, std::span<const std::span<const LinAtom>> parts,
                            const LinExpr& objective);

/// How find_point decides (process-wide; for tests and measurements). Fast (the default) first
/// runs the exact path's presolve and verified float filter on doubles where every number is a
/// double exactly and every sign certain (src/fast_lp.cpp), and takes the rational path whenever
/// that mirror cannot follow it; Exact takes the rational path only; Check runs both on every
/// system and throws std::logic_error when they differ (in feasibility or in the point). The
/// environment variable MMCA_LP_MODE=exact|check sets it at startup.
enum class LpMode : std::uint8_t { Fast, Exact, Check };
void set_lp_mode(LpMode mode);
LpMode lp_mode();

/// Counters of the decision procedure (for benchmarks and tests): how many systems the presolve
/// settled and how many reached CGAL. Thread-local.
struct LpStats {
  long long systems = 0;
  long long presolved = 0;
  long long filtered = 0;  // settled by the verified floating-point filter
  long long cgal_calls = 0;
  long long fast = 0;  // of the presolved and filtered, decided by the double mirror (LpMode)
};
LpStats& lp_stats();

/// The free blocks the calling thread's allocation pools keep for reuse, in bytes: GMP's limbs
/// and LinExpr's term arrays (src/block_pool.hpp). Each pool keeps at most `budget` bytes per
/// thread and gives whatever is freed beyond it back to the allocator at once (`*_returned`
/// count those bytes, since the thread started).
struct PoolBytes {
  std::size_t gmp = 0, terms = 0;
  std::size_t gmp_returned = 0, terms_returned = 0;
  std::size_t budget = 0;
};
PoolBytes pool_free_bytes();

// ---- the CGAL layer (src/exact_lp.cpp) ----------------------------------------------------

/// A bound of one variable in the CGAL layer.
struct VarBound {
  bool has_lo = false, has_hi = false;
  Rational lo = 0, hi = 0;
};

/// Maximizes (or just finds a point when `objective` is null) over closed constraints and bounds
/// with CGAL's exact solver. Atoms must not be strict here.
MaxResult cgal_solve(int num_vars, std::span<const VarBound> bounds, std::span<const LinAtom> atoms,
                     const LinExpr* objective);

}  // namespace mmca::analysis
