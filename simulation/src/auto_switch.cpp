// Method::Auto: the explicit Dormand–Prince pair while the flow is not stiff; when Hairer's
// stiffness test fires (dopri5.hpp: the step size held at the stability boundary over 15
// accepted steps), an implicit method takes over at the end of that step for the rest of the run
// (after jumps too: a run does not switch back): Rodas4 for small systems, CVODE's BDF for large
// ones (auto_stiff_method, Options::auto_rodas_max_vars). Each run starts explicit again, so a
// run's result does not depend on the runs before it (sweeps give the same bytes whatever --jobs).
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "dopri5.hpp"
#include "sim_state.hpp"

namespace mmca::simulation::detail {

double Integrator::stiff_switch_s() const {
  return std::numeric_limits<double>::quiet_NaN();
}

namespace {
class AutoSwitch final : public Integrator {
 public:
  AutoSwitch(SimState& s, std::unique_ptr<Integrator> stiff)
      : rk_(s, true), implicit_(std::move(stiff)), active_(&rk_) {}

  double* x() override { return active_->x(); }
  void restart(double t) override { active_->restart(t); }
  StepResult step(double t_stop, double& tret) override {
    if (active_ == &rk_ && rk_.stiff() && !rk_.pending()) {
      const double t = rk_.time();
      std::copy(rk_.x(), rk_.x() + n_, implicit_->x());
      active_ = implicit_.get();
      switched_at_ = t;
      implicit_->restart(t);
    }
    return active_->step(t_stop, tret);
  }
  bool dense(double t, double* out) override { return active_->dense(t, out); }
  const int* roots_found() override { return active_->roots_found(); }
  void roots_changed() override {
    rk_.roots_changed();
    implicit_->roots_changed();
  }
  Stats stats() const override {
    Stats s = rk_.stats();
    if (active_ == &rk_) return s;
    const Stats b = implicit_->stats();
    s.steps += b.steps;
    s.rhs_evals += b.rhs_evals;
    s.root_evals += b.root_evals;
    s.jac_evals += b.jac_evals;
    return s;
  }
  void begin_run() override {
    active_ = &rk_;
    switched_at_ = std::numeric_limits<double>::quiet_NaN();
    rk_.begin_run();
    implicit_->begin_run();
  }
  const char* error() const override { return active_->error(); }
  double stiff_switch_s() const override { return switched_at_; }

 private:
  Dopri5 rk_;
  std::unique_ptr<Integrator> implicit_;  // Rodas4 or CVODE's BDF
  Integrator* active_;
  std::size_t n_ = static_cast<std::size_t>(std::max(1, rk_.n()));
  double switched_at_ = std::numeric_limits<double>::quiet_NaN();
};
}  // namespace

std::unique_ptr<Integrator> make_auto(SimState& s) {
  switch (auto_stiff_method(s.options, s.nvars)) {
    case Method::Rodas:
      return std::make_unique<AutoSwitch>(s, make_rodas(s));
    case Method::Ros4:
      return std::make_unique<AutoSwitch>(s, make_ros4(s));
    default:
      return std::make_unique<AutoSwitch>(s, make_cvode(s, true));
  }
}

}  // namespace mmca::simulation::detail
