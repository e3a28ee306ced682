// Dormand–Prince 5(4): J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta
// formulae", J. Comput. Appl. Math. 6 (1980) 19–26; the tableau as printed in Hairer, Nørsett,
// Wanner, Solving Ordinary Differential Equations I (2nd ed., 1993), Table II.5.2. The 5th-order
// solution is propagated (local extrapolation); the last stage is the next step's first (FSAL).
//  - Dense output: Shampine's 4th-order continuous extension (L. F. Shampine, "Some practical
//    Runge-Kutta formulas", Math. Comp. 46 (1986)), in the form of HNW I, II.6 (the d_i).
//  - Error: the embedded difference h·Σ e_i k_i (e = b − b̂) in CVODE's weighted RMS norm,
//    w_j = 1/(rtol·|y_j| + atol) at the start of the step; a step is accepted when it is ≤ 1.
//  - Step size: Hairer's PI controller (HNW I, II.4; β = 0.04, exponent 0.2 − 0.75β, safety
//    0.9, the new step within [h/5, 10h], no growth right after a rejection); the first step of
//    a node by HNW's "hinit" (one extra right-hand side).
//  - Events: located on the dense output by OneStep (one_step.cpp), as for Rodas4.
// Nothing here allocates after construction.
#include "dopri5.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim_state.hpp"

namespace mmca::simulation::detail {

namespace {
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                 a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
                 a76 = 11.0 / 84;
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;
constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                 d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                 d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
constexpr double kSafe = 0.9, kBeta = 0.04, kExpo = 0.2 - 0.75 * kBeta;
constexpr double kFacLo = 1.0 / 10, kFacHi = 1.0 / 0.2;  // h_new = h / fac, fac in [0.1, 5]
}  // namespace

Dopri5::Dopri5(SimState& s, bool detect_stiffness)
    : OneStep(s), detect_stiffness_(detect_stiffness) {
  for (auto* v : {&y0_, &ysti_, &tmp_}) v->assign(n_, 0.0);
  for (auto& k : k_) k.assign(n_, 0.0);
  for (auto& r : rcont_) r.assign(n_, 0.0);
}

void Dopri5::forget() {
  h_ = 0.0;
  facold_ = 1e-4;
  reject_ = stiff_ = k1_valid_ = false;
  iasti_ = nonsti_ = 0;
}

// Hairer's stiffness test on the accepted step (k_[5] = f at the 6th stage's argument ysti_,
// k_[6] = f(t + h, y1): both at t + h, so their difference measures λ along y1 − ysti).
void Dopri5::detect_stiffness(double h) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    num += (k_[6][i] - k_[5][i]) * (k_[6][i] - k_[5][i]);
    den += (y1_[i] - ysti_[i]) * (y1_[i] - ysti_[i]);
  }
  if (!(den > 0.0)) return;
  if (h * std::sqrt(num / den) > 3.25) {
    nonsti_ = 0;
    if (++iasti_ >= 15) stiff_ = true;
  } else if (++nonsti_ == 6) {
    iasti_ = 0;
  }
}

// One accepted step from t1_ (its state y1_) towards t_stop, never past it.
bool Dopri5::take_step(double t_stop) {
  const double t = t1_;
  std::copy(y1_.begin(), y1_.end(), y0_.begin());
  double *k1 = k_[0].data(), *k2 = k_[1].data(), *k3 = k_[2].data(), *k4 = k_[3].data(),
         *k5 = k_[4].data(), *k6 = k_[5].data(), *k7 = k_[6].data();
  const double* y0 = y0_.data();
  double *y1 = y1_.data(), *w = tmp_.data(), *ys = ysti_.data();
  if (!k1_valid_ && eval_rhs(y0, k1) != 0) {
    error_ = "the flow is not finite at t = " + std::to_string(t) + " s";
    return false;
  }
  k1_valid_ = true;
  double h = h_ > 0.0 ? h_ : initial_step(y0, k1, t_stop - t, 5, w, k2);
  for (int tries = 0;; ++tries) {
    bool last = false;
    if (!try_size(t, t_stop, tries, h, last)) return false;
    const std::size_t n = n_;
    int bad = 0;
    for (std::size_t i = 0; i < n; ++i) w[i] = y0[i] + h * a21 * k1[i];
    bad |= eval_rhs(w, k2);
    for (std::size_t i = 0; i < n; ++i) w[i] = y0[i] + h * (a31 * k1[i] + a32 * k2[i]);
    bad |= eval_rhs(w, k3);
    for (std::size_t i = 0; i < n; ++i)
      w[i] = y0[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    bad |= eval_rhs(w, k4);
    for (std::size_t i = 0; i < n; ++i)
      w[i] = y0[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    bad |= eval_rhs(w, k5);
    for (std::size_t i = 0; i < n; ++i)
      ys[i] = y0[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    bad |= eval_rhs(ys, k6);
    for (std::size_t i = 0; i < n; ++i)
      y1[i] = y0[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
    bad |= eval_rhs(y1, k7);
    if (bad < 0) {
      error_ = "the flow could not be evaluated at t = " + std::to_string(t) + " s";
      return false;
    }
    if (bad != 0) {  // not finite inside the step: retry with a smaller one
      h *= 0.25;
      reject_ = true;
      continue;
    }
    for (std::size_t i = 0; i < n; ++i)
      w[i] = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
    const double err = wrms(w, y0);
    const double fac11 = std::pow(err, kExpo);
    if (!(err <= 1.0)) {  // rejected (a NaN error too)
      h /= std::isfinite(fac11) ? std::min(kFacHi, fac11 / kSafe) : kFacHi;
      reject_ = true;
      continue;
    }
    const double fac = std::clamp(fac11 / std::pow(facold_, kBeta) / kSafe, kFacLo, kFacHi);
    double hnew = h / fac;
    if (reject_) hnew = std::min(hnew, h);
    facold_ = std::max(err, 1e-4);
    reject_ = false;
    if (detect_stiffness_) detect_stiffness(h);
    for (std::size_t i = 0; i < n; ++i) {
      const double ydiff = y1[i] - y0[i], bspl = h * k1[i] - ydiff;
      rcont_[0][i] = y0[i];
      rcont_[1][i] = ydiff;
      rcont_[2][i] = bspl;
      rcont_[3][i] = ydiff - h * k7[i] - bspl;
      rcont_[4][i] =
          h * (d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i]);
    }
    t0_ = t;
    t1_ = last ? t_stop : t + h;
    std::swap(k_[0], k_[6]);  // FSAL: f(t1, y1) is the next step's first stage
    h_ = hnew;
    return true;
  }
}

void Dopri5::interpolate(double th, double* out) {
  const double th1 = 1.0 - th;
  for (std::size_t i = 0; i < n_; ++i)
    out[i] = rcont_[0][i] +
             th * (rcont_[1][i] + th1 * (rcont_[2][i] + th * (rcont_[3][i] + th1 * rcont_[4][i])));
}

std::unique_ptr<Integrator> make_dopri5(SimState& s, bool detect_stiffness) {
  return std::make_unique<Dopri5>(s, detect_stiffness);
}

}  // namespace mmca::simulation::detail
