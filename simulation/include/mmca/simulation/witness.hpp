// Witness functions of predicates: the real-valued functions the simulator gives CVODE's root
// finder (and the margins a sweep reports for SAFE properties).
//
// witness(p) is positive where p holds and crosses zero where p changes:
//   a < b, a <= b → b − a        a > b, a >= b → a − b
//   a != b → |a − b|              a == b → −|a − b|  (touches zero: found only when hit exactly)
//   p AND q → min(w(p), w(q))     p OR q → max(w(p), w(q))     NOT p → −w(p)
//   TRUE → 1, FALSE → −1, "in node N" → +1 in N, −1 elsewhere.
// Strict and non-strict comparisons share a witness: they differ only on the zero set, which a
// located crossing reaches to the solver's tolerance either way.
#pragma once

#include <vector>

#include "mmca/ir/ir.hpp"

namespace mmca::simulation {

ir::Expr witness(const ir::Expr& predicate);

/// The top-level conjuncts of a predicate (nested ANDs flattened, in order).
std::vector<const ir::Expr*> conjuncts(const ir::Expr& predicate);

/// dw/dt along the flows: sum_i (dw/dx_i) f_i (simplified). Inputs are treated as constants.
ir::Expr lie_derivative(const ir::Expr& w, const std::vector<ir::Flow>& flows);

/// The variable indices an expression reads, ascending.
std::vector<int> variables_of(const ir::Expr& e);

}  // namespace mmca::simulation
