// The one translation unit that includes CGAL's QP solver (slow to compile): exact LP over
// CGAL::Gmpq. Input numbers are GMP rationals already, so nothing is rounded anywhere.
#include <CGAL/Gmpq.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>

#include <stdexcept>

#include "mmca/analysis/linear.hpp"

namespace mmca::analysis {

namespace {

CGAL::Gmpq to_gmpq(const Rational& q) {
  return CGAL::Gmpq(q.get_mpq_t());
}

Rational from_gmpq(const CGAL::Gmpq& q) {
  return Rational(q.mpq());
}

// A solution value of the solver is a quotient of two exact numbers.
Rational from_quotient(const CGAL::Quotient<CGAL::Gmpq>& q) {
  return from_gmpq(q.numerator()) / from_gmpq(q.denominator());
}

}  // namespace

MaxResult cgal_solve(int num_vars, std::span<const VarBound> bounds, std::span<const LinAtom> atoms,
                     const LinExpr* objective) {
  if (static_cast<int>(bounds.size()) != num_vars)
    throw std::invalid_argument("cgal_solve: " + std::to_string(bounds.size()) + " bounds for " +
                                std::to_string(num_vars) + " variables");
  // Rows a.w rel -constant; free variables unless a bound says otherwise.
  CGAL::Quadratic_program<CGAL::Gmpq> lp(CGAL::SMALLER, false, 0, false, 0);
  for (int j = 0; j < num_vars; ++j) {
    const VarBound& b = bounds[static_cast<std::size_t>(j)];
    if (b.has_lo) lp.set_l(j, true, to_gmpq(b.lo));
    if (b.has_hi) lp.set_u(j, true, to_gmpq(b.hi));
  }
  int row = 0;
  for (const LinAtom& atom : atoms) {
    if (atom.rel == Rel::Lt) throw std::invalid_argument("cgal_solve: strict constraint");
    bool any = false;
    for (const LinTerm& t : atom.e.terms()) {
      if (static_cast<int>(t.var) >= num_vars)
        throw std::out_of_range("cgal_solve: constraint on a variable past num_vars");
      lp.set_a(static_cast<int>(t.var), row, to_gmpq(t.c));
      any = true;
    }
    if (!any) {
      // 0 rel -c: settle here rather than hand CGAL an empty row
      const Rational& c = atom.e.constant;
      if (atom.rel == Rel::Le ? c > 0 : c != 0) return {};
      continue;
    }
    lp.set_b(row, to_gmpq(-atom.e.constant));
    lp.set_r(row, atom.rel == Rel::Eq ? CGAL::EQUAL : CGAL::SMALLER);
    ++row;
  }
  if (objective) {
    // CGAL minimizes: minimize -objective.
    for (const LinTerm& t : objective->terms()) lp.set_c(static_cast<int>(t.var), to_gmpq(-t.c));
    lp.set_c0(to_gmpq(-objective->constant));
  }
  // A variable that appears in no row and has no objective still needs to exist for the solver:
  // pin the number of variables by touching the last column's objective coefficient.
  if (num_vars > 0 && !(objective && objective->at(static_cast<std::size_t>(num_vars - 1)) != 0))
    lp.set_c(num_vars - 1, 0);

  const auto s = CGAL::solve_linear_program(lp, CGAL::Gmpq());
  MaxResult r;
  if (s.is_infeasible()) return r;
  if (s.is_unbounded()) {
    r.status = MaxResult::Status::Unbounded;
    return r;
  }
  r.status = MaxResult::Status::Optimal;
  r.point.reserve(static_cast<std::size_t>(num_vars));
  for (auto it = s.variable_values_begin(); it != s.variable_values_end(); ++it)
    r.point.push_back(from_quotient(*it));
  r.point.resize(static_cast<std::size_t>(num_vars), Rational(0));
  if (objective) r.value = -from_quotient(s.objective_value());
  return r;
}

}  // namespace mmca::analysis
