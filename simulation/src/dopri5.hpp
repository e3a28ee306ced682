// Dormand–Prince 5(4) with Shampine's dense output, Hairer's PI step-size controller and
// stiffness detection; the event location on the dense output is OneStep's. See dopri5.cpp
// for the method and docs/simulation.md ("Integrators") for the semantics.
#pragma once

#include <array>
#include <vector>

#include "one_step.hpp"

namespace mmca::simulation::detail {

class Dopri5 final : public OneStep {
 public:
  Dopri5(SimState& s, bool detect_stiffness);

  /// Hairer's test: h·|λ| ≈ h‖k7 − k6‖/‖y1 − y6‖ beyond 3.25 (the method's stability boundary
  /// on the negative real axis is ≈ 3.3) on 15 accepted steps, with fewer than 6 non-stiff
  /// steps in between: the step size is limited by stability, not accuracy.
  bool stiff() const { return stiff_; }

 private:
  bool take_step(double t_stop) override;
  void interpolate(double theta, double* out) override;
  void forget() override;
  void detect_stiffness(double h);

  bool detect_stiffness_;
  std::vector<double> y0_, ysti_, tmp_;
  std::array<std::vector<double>, 7> k_;
  std::array<std::vector<double>, 5> rcont_;  // dense output coefficients of the last step
  double h_ = 0.0, facold_ = 1e-4;
  bool reject_ = false, stiff_ = false, k1_valid_ = false;
  int iasti_ = 0, nonsti_ = 0;
};

}  // namespace mmca::simulation::detail
