// The Ipopt witness search (Ipopt 3.11 TNLP API), in a translation unit of its own.
//
// Problem: find x in the box with g_k(x) <= -margin for the inequality atoms and g_k(x) = 0 for
// the equalities of one conjunction. Objective: a small pull towards the start point (scaled by
// the box widths) so that the problem has a unique, well-conditioned solution. Derivatives of the
// constraints come from ir::derivative (symbolic); the Hessian is approximated (L-BFGS). The
// result is only a candidate: the caller evaluates the predicates at it.
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <stdexcept>

#include "mmca/analysis/nonlinear.hpp"

namespace mmca::analysis {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class WitnessNlp : public Ipopt::TNLP {
 public:
  WitnessNlp(const Cell& cell, int num_vars, int num_inputs, std::span<const ir::Interval> box,
             std::span<const double> start)
      : nv_(num_vars),
        nu_(num_inputs),
        box_(box.begin(), box.end()),
        start_(start.begin(), start.end()) {
    const int n = nv_ + nu_;
    for (const Atom& a : cell.atoms) {
      const ir::Expr f = atom_expr(a, nv_, nu_);
      g_.emplace_back(f);
      rel_.push_back(a.rel);
      std::vector<ir::CompiledExpr> grad;
      for (int i = 0; i < n; ++i) {
        const bool is_x = i < nv_;
        grad.emplace_back(
            ir::derivative(f, is_x ? ir::LeafKind::Var : ir::LeafKind::Input, is_x ? i : i - nv_));
      }
      jac_.push_back(std::move(grad));
    }
    scale_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double w = box_[static_cast<std::size_t>(i)].width();
      scale_[static_cast<std::size_t>(i)] = w > 0 ? 1.0 / w : 1.0;
    }
  }

  const std::vector<double>& solution() const { return solution_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = nv_ + nu_;
    m = static_cast<Index>(g_.size());
    nnz_jac_g = n * m;
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = box_[static_cast<std::size_t>(i)].lo;
      x_u[i] = box_[static_cast<std::size_t>(i)].hi;
    }
    for (Index k = 0; k < m; ++k) {
      const bool eq = rel_[static_cast<std::size_t>(k)] == Rel::Eq;
      g_l[k] = eq ? 0.0 : -1e19;
      g_u[k] = eq ? 0.0 : -kMargin;
    }
    return true;
  }

  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = start_[static_cast<std::size_t>(i)];
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj) override {
    obj = 0;
    for (Index i = 0; i < n; ++i) {
      const double d =
          (x[i] - start_[static_cast<std::size_t>(i)]) * scale_[static_cast<std::size_t>(i)];
      obj += kPull * d * d;
    }
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    for (Index i = 0; i < n; ++i) {
      const double s = scale_[static_cast<std::size_t>(i)];
      grad[i] = 2 * kPull * (x[i] - start_[static_cast<std::size_t>(i)]) * s * s;
    }
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    const ir::EvalPoint at = point(n, x);
    for (Index k = 0; k < m; ++k) {
      g[k] = g_[static_cast<std::size_t>(k)].eval(at);
      if (!std::isfinite(g[k])) return false;
    }
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* rows, Index* cols,
                  Number* values) override {
    if (!values) {
      for (Index k = 0; k < m; ++k)
        for (Index i = 0; i < n; ++i) {
          rows[k * n + i] = k;
          cols[k * n + i] = i;
        }
      return true;
    }
    const ir::EvalPoint at = point(n, x);
    for (Index k = 0; k < m; ++k)
      for (Index i = 0; i < n; ++i) {
        values[k * n + i] = jac_[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)].eval(at);
        if (!std::isfinite(values[k * n + i])) return false;
      }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    ok_ = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
    solution_.assign(x, x + n);
  }

  bool ok() const { return ok_; }

 private:
  static constexpr double kMargin = 1e-9;  // inequalities a little inside, to survive evaluation
  static constexpr double kPull = 1e-6;

  ir::EvalPoint point(Index n, const Number* x) const {
    (void)n;
    return ir::EvalPoint{std::span<const double>(x, static_cast<std::size_t>(nv_)),
                         std::span<const double>(x + nv_, static_cast<std::size_t>(nu_)), -1};
  }

  int nv_, nu_;
  std::vector<ir::Interval> box_;
  std::vector<double> start_, scale_;
  std::vector<ir::CompiledExpr> g_;
  std::vector<Rel> rel_;
  std::vector<std::vector<ir::CompiledExpr>> jac_;
  std::vector<double> solution_;
  bool ok_ = false;
};

}  // namespace

bool ipopt_find_point(const Cell& cell, int num_vars, int num_inputs,
                      std::span<const ir::Interval> box, std::span<const double> start,
                      std::vector<double>& point) {
  if (cell.atoms.empty()) {
    point.assign(start.begin(), start.end());
    return true;
  }
  Ipopt::SmartPtr<WitnessNlp> nlp = new WitnessNlp(cell, num_vars, num_inputs, box, start);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("max_iter", 200);
  app->Options()->SetNumericValue("tol", 1e-10);
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);  // stay inside the box
  if (app->Initialize() != Ipopt::Solve_Succeeded) return false;
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  if (status != Ipopt::Solve_Succeeded && status != Ipopt::Solved_To_Acceptable_Level) return false;
  point = nlp->solution();
  return nlp->ok();
}

}  // namespace mmca::analysis
