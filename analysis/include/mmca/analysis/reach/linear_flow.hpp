// One time step of an affine flow with bounded time-varying inputs,
//     y' = A y + B w,   w(t) in [-r, r] (centred; constant inputs are folded into A by the
// caller through a constant coordinate y_c = 1 with y_c' = 0),
// as zonotope flowpipes in the style of Girard (2005) and Althoff (2010, §3.2):
//
//   Phi  = e^{A d} ⊆ sum_{i<=K} (A d)^i / i!  + E,        E = [-e, e] entrywise,
//          e = ||A d||^{K+1} / (K+1)! / (1 - ||A d|| / (K+2))   (infinity norm, bounded with the
//          IR's outward-rounded interval arithmetic, ir::eval_interval);
//   F    = sum_{2<=i<=K} [i^{-i/(i-1)} - i^{-1/(i-1)}, 0] (A d)^i / i! + E   (the curvature of
//          trajectories inside the step: e^{At} y0 in CH(y0, Phi y0) + F y0 for t in [0, d]);
//   V    = d B W  +  box( sum_{1<=i<=K} |(A d)^i / i!| d/(i+1) |B| r  +  e d |B| r )
//          (every state reachable from 0 within d under w(t) in W; it grows with t since 0 in W);
//   next    = Phi X + V                              (the states at time d),
//   segment = CH(X, Phi X) + F X + V                 (every state in [0, d]).
// All matrices are interval matrices (rounding.hpp), so both sets contain every trajectory
// including the rounding of the computation.
#pragma once

#include "mmca/analysis/reach/rounding.hpp"
#include "mmca/analysis/reach/zonotope.hpp"

namespace mmca::analysis::reach {

struct StepOperators {
  double delta = 0;
  int taylor_terms = 0;      // K
  double remainder = 0;      // e, the entrywise bound of the truncated Taylor remainder
  IntervalMatrix phi;        // e^{A d}
  IntervalMatrix curvature;  // F
  Zonotope input;            // V (centred at 0)
};

/// The operators of one step of length `delta` (B may have zero columns). K is chosen as the
/// smallest >= `min_terms` whose remainder bound is below 1e-15 (relative to max(1, ||A d||)),
/// at most 60. Throws std::domain_error when ||A d|| is too large for the series (the caller
/// then halves the step).
StepOperators step_operators(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                             const Eigen::VectorXd& input_radius, double delta, int min_terms = 4);

/// An upper bound of the Taylor remainder sum_{i>K} x^i/i! for x >= 0 (outward rounded through
/// ir::eval_interval), or +inf when x >= K + 2.
double exp_remainder_bound(double x, int terms);

struct StepResult {
  Zonotope next;     // states at time d
  Zonotope segment;  // states over [0, d]
};

/// One step from the time-point set `x`; `next` is reduced to `order`.
StepResult advance(const StepOperators& ops, const Zonotope& x, int order);

}  // namespace mmca::analysis::reach
