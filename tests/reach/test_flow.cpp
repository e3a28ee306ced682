// Affine flowpipes against the analytic solution: e^{A d} of a rotation is inside the interval
// matrix, and the segments of x' = -x + u contain the exact reachable interval.
#include <catch2/catch.hpp>

#include <cmath>

#include "mmca/analysis/reach/linear_flow.hpp"

using namespace mmca::analysis::reach;

TEST_CASE("the interval matrix of e^{A d} contains the analytic exponential", "[flow]") {
  for (double d : {0.001, 0.01, 0.1, 0.5}) {
    Eigen::Matrix2d a;
    a << 0, 1, -1, 0;
    const StepOperators ops = step_operators(a, Eigen::MatrixXd::Zero(2, 0), Eigen::VectorXd(0), d);
    Eigen::Matrix2d exact;
    exact << std::cos(d), std::sin(d), -std::sin(d), std::cos(d);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        CHECK(std::fabs(exact(i, j) - ops.phi.mid(i, j)) <= ops.phi.rad(i, j));
        CHECK(ops.phi.rad(i, j) < 1e-13);
      }
  }
  CHECK(exp_remainder_bound(1.0, 10) >= std::exp(1.0) - 2.7182818011463845);  // sum to 1/10!
}

TEST_CASE("x' = -x + u: the flowpipe contains the exact interval and is tight", "[flow]") {
  // y = (x, 1): y' = [[-1, 0], [0, 0]] y + [1; 0] u, u in [-0.1, 0.1]
  Eigen::Matrix2d a;
  a << -1, 0, 0, 0;
  Eigen::MatrixXd b(2, 1);
  b << 1, 0;
  const double d = 0.01;
  const StepOperators ops = step_operators(a, b, Eigen::VectorXd::Constant(1, 0.1), d);
  Eigen::MatrixXd g(2, 1);
  g << 0.1, 0;
  Zonotope x(Eigen::Vector2d(1.1, 1.0), g);  // x0 in [1, 1.2]
  for (int k = 0; k < 300; ++k) {
    const StepResult r = advance(ops, x, 10);
    const Box seg = r.segment.interval_hull();
    // exact hull over [t0, t1]: x0 e^{-t} + [-0.1, 0.1] (1 - e^{-t}), monotone in t
    const double t0 = k * d, t1 = (k + 1) * d;
    const double hi = std::max(1.2 * std::exp(-t0) + 0.1 * (1 - std::exp(-t0)),
                               1.2 * std::exp(-t1) + 0.1 * (1 - std::exp(-t1)));
    const double lo = std::min(1.0 * std::exp(-t1) - 0.1 * (1 - std::exp(-t1)),
                               1.0 * std::exp(-t0) - 0.1 * (1 - std::exp(-t0)));
    CHECK(seg.hi()[0] >= hi);
    CHECK(seg.lo()[0] <= lo);
    CHECK(seg.hi()[0] - hi < 2e-3);  // tight to a fraction of a step's change
    CHECK(lo - seg.lo()[0] < 2e-3);
    x = r.next;
  }
}
