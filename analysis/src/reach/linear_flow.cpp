// Affine flowpipe steps (linear_flow.hpp).
#include "mmca/analysis/reach/linear_flow.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "mmca/ir/expr.hpp"

namespace mmca::analysis::reach {

double exp_remainder_bound(double x, int terms) {
  if (!(x >= 0) || x >= terms + 2) return std::numeric_limits<double>::infinity();
  // prod_{i=1}^{K+1} (x / i)  /  (1 - x / (K+2)), every operation outward rounded by the IR
  ir::Expr e = ir::make_const(1.0);
  for (int i = 1; i <= terms + 1; ++i)
    e = ir::make_op(
        ir::Op::Mul,
        {std::move(e), ir::make_op(ir::Op::Div, {ir::make_const(x), ir::make_const(i)})});
  ir::Expr tail = ir::make_op(
      ir::Op::Sub, {ir::make_const(1.0),
                    ir::make_op(ir::Op::Div, {ir::make_const(x), ir::make_const(terms + 2)})});
  e = ir::make_op(ir::Op::Div, {std::move(e), std::move(tail)});
  const ir::Interval v = ir::eval_interval(e, ir::IntervalBox{});
  return v.empty() ? std::numeric_limits<double>::infinity() : v.hi;
}

StepOperators step_operators(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                             const Eigen::VectorXd& input_radius, double delta, int min_terms) {
  const Eigen::Index n = a.rows();
  StepOperators ops;
  ops.delta = delta;
  const IntervalMatrix ad = scale(IntervalMatrix::point(a), delta);
  const double norm = norm_inf_upper(ad);
  int k = std::max(min_terms, 2);
  double e = exp_remainder_bound(norm, k);
  while (k < 60 && !(e <= 1e-15 * std::max(1.0, norm))) e = exp_remainder_bound(norm, ++k);
  if (!std::isfinite(e) || e > 1e-3)
    throw std::domain_error("step too large for the Taylor series of e^{A d}");
  ops.taylor_terms = k;
  ops.remainder = e;

  // P_i = (A d)^i / i!, Phi = sum P_i + E, F = sum [q_i, 0] P_i + E
  IntervalMatrix p = IntervalMatrix::point(Eigen::MatrixXd::Identity(n, n));
  IntervalMatrix phi = p;
  IntervalMatrix f{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n)};
  Eigen::MatrixXd input_box_terms = Eigen::MatrixXd::Zero(n, n);  // sum |P_i| d/(i+1)
  for (int i = 1; i <= k; ++i) {
    p = divide(p * ad, i);
    phi = phi + p;
    const Eigen::MatrixXd mag = p.magnitude();
    input_box_terms += mag * (delta / (i + 1));
    if (i >= 2) {
      // q_i in [-1, 0]; [q_i, 0] P_i has midpoint q_i P_i / 2 and radius |q_i P_i| / 2; the
      // pow() rounding (a few ulps of q_i) is covered by the 1e-12 |P_i| slack.
      const double q = std::pow(i, -static_cast<double>(i) / (i - 1)) - std::pow(i, -1.0 / (i - 1));
      IntervalMatrix term = scale(p, 0.5 * q);
      term.rad += (0.5 * std::fabs(q) + 1e-12) * mag;
      f = f + term;
    }
  }
  const Eigen::MatrixXd rem = Eigen::MatrixXd::Constant(n, n, e);
  phi.rad += rem;
  f.rad += rem;
  ops.phi = std::move(phi);
  ops.curvature = std::move(f);

  // V: d B W exactly (with its rounding), the higher terms as a box
  const Eigen::Index m = b.cols();
  if (m > 0) {
    const Zonotope bw =
        Zonotope(Eigen::VectorXd::Zero(m), Eigen::MatrixXd(input_radius.asDiagonal()))
            .linear_map(b);
    const Zonotope first = bw.linear_map(Eigen::MatrixXd(delta * Eigen::MatrixXd::Identity(n, n)));
    const Eigen::VectorXd w = bw.interval_hull().hi();  // |B| r, rounded up
    const Eigen::VectorXd rest =
        inflate(input_box_terms * w + Eigen::VectorXd::Constant(n, e * delta * w.sum()),
                2 * static_cast<int>(n) + 4);
    ops.input = first.minkowski_sum(Box(-rest, rest));
  } else {
    ops.input = Zonotope(Eigen::VectorXd::Zero(n), Eigen::MatrixXd::Zero(n, 0));
  }
  return ops;
}

StepResult advance(const StepOperators& ops, const Zonotope& x, int order) {
  StepResult r;
  const Zonotope phix = x.linear_map(ops.phi.mid);
  Zonotope seg = x.convex_hull(phix);
  // Phi_rad |X| and F X, as boxes
  const Box spread =
      x.linear_map(
           IntervalMatrix{Eigen::MatrixXd::Zero(ops.phi.rows(), ops.phi.cols()), ops.phi.rad})
          .interval_hull();
  const Box curv = x.linear_map(ops.curvature).interval_hull();
  seg = seg.minkowski_sum(spread + curv).minkowski_sum(ops.input);
  r.segment = std::move(seg);
  r.next = x.linear_map(ops.phi).minkowski_sum(ops.input).reduce(order);
  return r;
}

}  // namespace mmca::analysis::reach
