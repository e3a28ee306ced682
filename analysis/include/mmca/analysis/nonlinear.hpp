// Nonlinear questions: "is there a point of this box where all these predicates hold?"
//
//   1. Interval branch-and-prune (ir::eval_truth, outward rounded): a box where some predicate
//      is False everywhere is discarded; a box where all are True everywhere yields its centre
//      as a witness; otherwise the box is split along its widest side. When every box has been
//      discarded the set is empty: a sound proof.
//   2. If the budget runs out first, Ipopt (src/ipopt_search.cpp) searches for a point of one
//      conjunction of atoms from the centres of the boxes still open.
//   3. A candidate from either is reported only after the predicates are evaluated at it
//      (ir::CompiledExpr) and hold, and the caller's own check (`accept`) agrees.
//   Otherwise the answer is Unknown — never a guess.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "mmca/analysis/predicate.hpp"
#include "mmca/ir/expr.hpp"

namespace mmca::analysis {

struct NonlinearQuery {
  int num_vars = 0;
  int num_inputs = 0;
  std::vector<ir::Interval> box;     // x then u; finite
  std::vector<ir::Expr> predicates;  // over (x, u): all must hold
  std::vector<Cell> cells;           // DNF of the conjunction, for Ipopt (may be empty)
  /// Extra acceptance test of a candidate (e.g. membership in the node's domain).
  std::function<bool(std::span<const double> x, std::span<const double> u)> accept;
};

struct NonlinearOptions {
  int max_boxes = 4000;
  int ipopt_starts = 4;
};

enum class NonlinearStatus : std::uint8_t { Empty, Witness, Unknown };

struct NonlinearResult {
  NonlinearStatus status = NonlinearStatus::Unknown;
  std::vector<double> point;  // x then u, when Witness
  int boxes = 0;              // boxes examined
  std::string method;         // "interval branch-and-prune", "Ipopt"
};

NonlinearResult solve_nonlinear(const NonlinearQuery& query, const NonlinearOptions& options);

/// Ipopt: a point of `box` where every atom of `cell` holds, searched from `start`. Returns
/// false when Ipopt did not converge to a point it considers feasible. (The caller checks.)
bool ipopt_find_point(const Cell& cell, int num_vars, int num_inputs,
                      std::span<const ir::Interval> box, std::span<const double> start,
                      std::vector<double>& point);

/// The atom's function as an expression (a linear atom rebuilt with double coefficients).
ir::Expr atom_expr(const Atom& atom, int num_vars, int num_inputs);

}  // namespace mmca::analysis
