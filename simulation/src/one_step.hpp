// What a one-step integrator with a dense output does the same whatever its formula (the
// explicit Dormand–Prince pair, dopri5.cpp; the Rosenbrock method Rodas4, rodas.cpp): the
// step/root protocol of integrator.hpp, the location of the root functions' crossings on the
// dense output (Anderson–Björck), CVODE's weighted RMS norm and Hairer's initial step. A
// subclass gives one accepted step (take_step) and its continuous extension (interpolate).
// Nothing here allocates after construction.
#pragma once

#include <string>
#include <vector>

#include "integrator.hpp"

namespace mmca::simulation::detail {

class OneStep : public Integrator {
 public:
  double* x() override { return y_.data(); }
  void restart(double t) final;
  StepResult step(double t_stop, double& tret) final;
  bool dense(double t, double* out) final;
  const int* roots_found() final { return found_.data(); }
  void roots_changed() final;
  Stats stats() const override { return stats_; }
  void begin_run() override { stats_ = {}; }
  const char* error() const final { return error_.c_str(); }

  /// The last step still has a part after a reported root (the next step() returns it).
  bool pending() const { return pending_; }
  /// The last reported point (a root, a step's end, a restart).
  double time() const { return t_lo_; }
  int n() const { return static_cast<int>(n_); }

 protected:
  explicit OneStep(SimState& s);

  /// One accepted step from t1_ (its state y1_) towards t_stop, never past it: sets t0_, t1_
  /// (= t_stop exactly when the step reaches it), y1_ and the dense output. False: error_ says
  /// why.
  virtual bool take_step(double t_stop) = 0;
  /// The continuous extension of the last step [t0_, t1_] at θ = (t − t0_)/(t1_ − t0_).
  virtual void interpolate(double theta, double* out) = 0;
  /// restart(): forget the step size and everything kept from the last step.
  virtual void forget() = 0;

  /// The flow at x (SimState::rhs: 0 ok, 1 not finite, −1 an exception), counted.
  int eval_rhs(const double* x, double* dx);
  /// ‖e‖ = sqrt(mean((e_i·w_i)²)), w_i = 1/(rtol·|y_i| + atol): CVODE's norm, so that rtol
  /// and atol mean the same for every integrator.
  double wrms(const double* e, const double* y) const;
  /// The same norm with the weights w_i = 1/(rtol·|y_i| + atol) computed beforehand (error_weights,
  /// at the start of a step) and the mean as a product: no division waits for the error.
  void error_weights(const double* y, double* w) const;
  double wrms_weighted(const double* e, const double* w) const;
  /// Hairer's "hinit" (HNW I, II.4) for a method of the given order from y0 with f0 = f(y0);
  /// one right-hand side (scratch ytmp, f1).
  double initial_step(const double* y0, const double* f0, double hmax, int order, double* ytmp,
                      double* f1);
  /// The size of try number `tries` of a step from t: false (error_ set) when it has collapsed
  /// (below 16·ε·|t|, or more than 100 rejections); cut to end exactly on t_stop when within 1 %
  /// of it (last).
  bool try_size(double t, double t_stop, int tries, double& h, bool& last);

  SimState& s_;
  std::size_t n_;
  double inv_n_;                // 1/n_
  std::vector<double> y_, y1_;  // the reported state; the state at t1_
  double t0_ = 0.0, t1_ = 0.0;  // the last step
  Stats stats_;
  std::string error_;

 private:
  bool eval_roots(const double* x, double* g);
  bool after(int k, double g) const;
  double time_tol() const;
  double solve_root(int k, double lo, double glo, double hi, double ghi);
  bool locate(double& tret);  // the earliest crossing in (t_lo_, t1_]

  std::vector<double> yroot_;  // the dense output at a root-location iterate
  // Root functions at t_lo_ (the last reported point) and at the end of the step; scratch.
  std::vector<double> g_lo_, g_hi_, g_mid_;
  std::vector<int> found_, dir_;
  double t_lo_ = 0.0;
  bool pending_ = false;
};

}  // namespace mmca::simulation::detail
