// Dormand–Prince 5(4) with Shampine's dense output, Hairer's PI step-size controller and
// stiffness detection, and event location on the dense output (Anderson–Björck). See
// dopri5.cpp for the method and docs/simulation.md ("Integrators") for the semantics.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "integrator.hpp"

namespace mmca::simulation::detail {

class Dopri5 final : public Integrator {
 public:
  Dopri5(SimState& s, bool detect_stiffness);

  double* x() override { return y_.data(); }
  void restart(double t) override;
  StepResult step(double t_stop, double& tret) override;
  bool dense(double t, double* out) override;
  const int* roots_found() override { return found_.data(); }
  void roots_changed() override;
  Stats stats() const override { return stats_; }
  void begin_run() override;
  const char* error() const override { return error_.c_str(); }

  /// Hairer's test: h·|λ| ≈ h‖k7 − k6‖/‖y1 − y6‖ beyond 3.25 (the method's stability boundary
  /// on the negative real axis is ≈ 3.3) on 15 accepted steps, with fewer than 6 non-stiff
  /// steps in between: the step size is limited by stability, not accuracy.
  bool stiff() const { return stiff_; }
  /// The last step still has a part after a reported root (the next step() returns it).
  bool pending() const { return pending_; }
  double time() const { return t_lo_; }
  int n() const { return static_cast<int>(n_); }

 private:
  bool take_step(double t_stop);  // one accepted step from t1_ (false: failed)
  double initial_step(double hmax);
  int eval_rhs(double t, const double* x, double* dx);
  bool eval_roots(const double* x, double* g);
  void detect_stiffness(double h);
  bool locate(StepResult& r, double& tret);  // roots in (t_lo_, t1_]
  double solve_root(int k, double lo, double glo, double hi, double ghi);
  bool after(int k, double g) const;

  SimState& s_;
  bool detect_stiffness_;
  std::size_t n_;
  std::vector<double> y_, y0_, y1_, ysti_, tmp_, err_w_;
  std::array<std::vector<double>, 7> k_;
  std::array<std::vector<double>, 5> rcont_;  // dense output coefficients of the last step
  // Root functions at t_lo_ (the last reported point) and at the end of the step; scratch.
  std::vector<double> g_lo_, g_hi_, g_mid_;
  std::vector<int> found_, dir_;
  double t0_ = 0.0, t1_ = 0.0, t_lo_ = 0.0, h_ = 0.0, facold_ = 1e-4;
  bool pending_ = false, reject_ = false, stiff_ = false, k1_valid_ = false;
  int iasti_ = 0, nonsti_ = 0;
  Stats stats_;
  std::string error_;
};

}  // namespace mmca::simulation::detail
