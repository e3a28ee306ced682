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
//  - Events: after each step the root functions at its end are compared with those at its start;
//    a crossing (rising into a guard, falling out of an invariant or monitor) is located on the
//    dense output by Anderson–Björck's regula falsi to CVODE's time tolerance
//    100·ε·(|t| + |h|); the earliest crossing is returned and the rest of the step follows.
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
constexpr double kUround = std::numeric_limits<double>::epsilon();
constexpr int kMaxRejects = 100;
}  // namespace

Dopri5::Dopri5(SimState& s, bool detect_stiffness)
    : s_(s),
      detect_stiffness_(detect_stiffness),
      n_(static_cast<std::size_t>(std::max(1, s.nvars))) {
  for (auto* v : {&y_, &y0_, &y1_, &ysti_, &tmp_, &err_w_}) v->assign(n_, 0.0);
  for (auto& k : k_) k.assign(n_, 0.0);
  for (auto& r : rcont_) r.assign(n_, 0.0);
  roots_changed();
}

void Dopri5::roots_changed() {
  const auto nr = static_cast<std::size_t>(std::max(1, s_.nroots));
  for (auto* g : {&g_lo_, &g_hi_, &g_mid_}) g->assign(nr, 0.0);
  found_.assign(nr, 0);
  dir_.assign(nr, -1);
  for (int k = 0; k < s_.nroots; ++k) dir_[static_cast<std::size_t>(k)] = s_.direction(k);
}

void Dopri5::begin_run() {
  stats_ = {};
}

void Dopri5::restart(double t) {
  t0_ = t1_ = t_lo_ = t;
  h_ = 0.0;
  facold_ = 1e-4;
  pending_ = reject_ = stiff_ = k1_valid_ = false;
  iasti_ = nonsti_ = 0;
  error_.clear();
  std::copy(y_.begin(), y_.end(), y1_.begin());
  if (!eval_roots(y_.data(), g_lo_.data())) error_ = "a root function could not be evaluated";
}

int Dopri5::eval_rhs(double /*t*/, const double* x, double* dx) {
  ++stats_.rhs_evals;
  return s_.rhs(x, dx);
}

bool Dopri5::eval_roots(const double* x, double* g) {
  if (s_.nroots == 0) return true;
  ++stats_.root_evals;
  return s_.roots(x, g) == 0;
}

// "after" a crossing: inside the guard (w ≥ 0) for a rising witness, outside (w < 0) for a
// falling one. A crossing is a change from not-after to after.
bool Dopri5::after(int k, double g) const {
  return dir_[static_cast<std::size_t>(k)] > 0 ? g >= 0.0 : g < 0.0;
}

// HNW I, II.4: h from ‖y‖/‖f‖, then from an estimate of the second derivative (order 5).
double Dopri5::initial_step(double hmax) {
  const double* y = y0_.data();
  const double* f0 = k_[0].data();
  double dnf = 0.0, dny = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double sk = s_.options.atol + s_.options.rtol * std::abs(y[i]);
    dnf += (f0[i] / sk) * (f0[i] / sk);
    dny += (y[i] / sk) * (y[i] / sk);
  }
  double h = dnf <= 1e-10 || dny <= 1e-10 ? 1e-6 : std::sqrt(dny / dnf) * 0.01;
  h = std::min(h, hmax);
  for (std::size_t i = 0; i < n_; ++i) tmp_[i] = y[i] + h * f0[i];
  if (eval_rhs(t1_ + h, tmp_.data(), k_[1].data()) != 0) return std::min(1e-6, hmax);
  double der2 = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double sk = s_.options.atol + s_.options.rtol * std::abs(y[i]);
    der2 += ((k_[1][i] - f0[i]) / sk) * ((k_[1][i] - f0[i]) / sk);
  }
  der2 = std::sqrt(der2) / h;
  const double der12 = std::max(der2, std::sqrt(dnf));
  const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 0.2);
  return std::min({100.0 * h, h1, hmax});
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
  if (!k1_valid_ && eval_rhs(t, y0, k1) != 0) {
    error_ = "the flow is not finite at t = " + std::to_string(t) + " s";
    return false;
  }
  k1_valid_ = true;
  double h = h_ > 0.0 ? h_ : initial_step(t_stop - t);
  for (int tries = 0;; ++tries) {
    if (tries > kMaxRejects || !(h > 16.0 * kUround * std::max(std::abs(t), 1e-3))) {
      error_ = "step size too small at t = " + std::to_string(t) + " s (h = " + std::to_string(h) +
               " s)";
      return false;
    }
    const bool last = t + 1.01 * h >= t_stop;
    if (last) h = t_stop - t;
    const std::size_t n = n_;
    int bad = 0;
    for (std::size_t i = 0; i < n; ++i) w[i] = y0[i] + h * a21 * k1[i];
    bad |= eval_rhs(t + c2 * h, w, k2);
    for (std::size_t i = 0; i < n; ++i) w[i] = y0[i] + h * (a31 * k1[i] + a32 * k2[i]);
    bad |= eval_rhs(t + c3 * h, w, k3);
    for (std::size_t i = 0; i < n; ++i)
      w[i] = y0[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    bad |= eval_rhs(t + c4 * h, w, k4);
    for (std::size_t i = 0; i < n; ++i)
      w[i] = y0[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    bad |= eval_rhs(t + c5 * h, w, k5);
    for (std::size_t i = 0; i < n; ++i)
      ys[i] = y0[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    bad |= eval_rhs(t + h, ys, k6);
    for (std::size_t i = 0; i < n; ++i)
      y1[i] = y0[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
    bad |= eval_rhs(t + h, y1, k7);
    if (bad < 0) {
      error_ = "the flow could not be evaluated at t = " + std::to_string(t) + " s";
      return false;
    }
    if (bad != 0) {  // not finite inside the step: retry with a smaller one
      h *= 0.25;
      reject_ = true;
      continue;
    }
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e =
          h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
      const double sk = s_.options.rtol * std::abs(y0[i]) + s_.options.atol;
      sum += (e / sk) * (e / sk);
    }
    const double err = std::sqrt(sum / static_cast<double>(n));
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
    ++stats_.steps;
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

bool Dopri5::dense(double t, double* out) {
  const double h = t1_ - t0_;
  const double tol = 100.0 * kUround * (std::abs(t1_) + std::abs(h));
  if (t < t0_ - tol || t > t1_ + tol) return false;
  if (h == 0.0) {
    std::copy(y1_.begin(), y1_.end(), out);
    return true;
  }
  const double th = (t - t0_) / h, th1 = 1.0 - th;
  for (std::size_t i = 0; i < n_; ++i)
    out[i] = rcont_[0][i] +
             th * (rcont_[1][i] + th1 * (rcont_[2][i] + th * (rcont_[3][i] + th1 * rcont_[4][i])));
  return true;
}

// The crossing time of root function k in (lo, hi], where it is not-after at lo and after at
// hi, on the dense output: Anderson–Björck's regula falsi on F = dir·g (F ≤ 0 before, ≥ 0
// after), the new point kept ε·tol inside the bracket, a bisection when the bracket stalls.
// Returns the first point known to be after the crossing (as CVODE returns its root).
double Dopri5::solve_root(int k, double lo, double glo, double hi, double ghi) {
  const auto ks = static_cast<std::size_t>(k);
  const auto sgn = static_cast<double>(dir_[ks]);
  const double ttol = 100.0 * kUround * (std::abs(t1_) + std::abs(t1_ - t0_));
  double a = lo, fa = sgn * glo, b = hi, fb = sgn * ghi;
  int last_side = 0;  // +1: b was replaced last, -1: a
  double width = b - a;
  for (int it = 0; it < 200 && b - a > ttol; ++it) {
    double c = fb != fa ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
    if (it % 4 == 3) {  // the bracket must halve every 4 iterations
      if (b - a > 0.5 * width) c = 0.5 * (a + b);
      width = b - a;
    }
    c = std::clamp(c, a + 0.5 * ttol, b - 0.5 * ttol);
    if (!(c > a && c < b)) c = 0.5 * (a + b);
    dense(c, tmp_.data());
    if (!eval_roots(tmp_.data(), g_mid_.data())) return b;
    const double fc = sgn * g_mid_[ks];
    if (after(k, g_mid_[ks])) {
      if (last_side == 1) {  // b replaced twice in a row: scale the retained end a
        const double m = 1.0 - fc / fb;
        fa *= m > 0.0 ? m : 0.5;
      }
      b = c;
      fb = fc;
      last_side = 1;
    } else {
      if (last_side == -1) {
        const double m = 1.0 - fc / fa;
        fb *= m > 0.0 ? m : 0.5;
      }
      a = c;
      fa = fc;
      last_side = -1;
    }
  }
  return b;
}

// The earliest crossing in (t_lo_, t1_]: x() becomes the state there and found_ flags every
// function that crossed by then. False when none crossed.
bool Dopri5::locate(StepResult& r, double& tret) {
  const int nr = s_.nroots;
  double tmin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < nr; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    if (after(k, g_lo_[ks]) || !after(k, g_hi_[ks])) continue;
    tmin = std::min(tmin, solve_root(k, t_lo_, g_lo_[ks], t1_, g_hi_[ks]));
  }
  if (!std::isfinite(tmin)) return false;
  const double ttol = 100.0 * kUround * (std::abs(t1_) + std::abs(t1_ - t0_));
  const bool at_end = tmin >= t1_ - ttol;  // the end of the step: its exact state
  if (at_end) {
    tmin = t1_;
    std::copy(y1_.begin(), y1_.end(), y_.begin());
    std::copy(g_hi_.begin(), g_hi_.end(), g_mid_.begin());
  } else {
    dense(tmin, y_.data());
    if (!eval_roots(y_.data(), g_mid_.data())) return false;
  }
  for (int k = 0; k < nr; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    found_[ks] = !after(k, g_lo_[ks]) && after(k, g_mid_[ks]) ? 1 : 0;
  }
  std::swap(g_lo_, g_mid_);
  t_lo_ = tmin;
  pending_ = !at_end;
  tret = tmin;
  r = StepResult::Root;
  return true;
}

StepResult Dopri5::step(double t_stop, double& tret) {
  tret = t_lo_;
  if (!error_.empty()) return StepResult::Failed;
  if (!pending_) {
    if (t1_ >= t_stop) return StepResult::StopTime;
    if (!take_step(t_stop)) return StepResult::Failed;
    if (!eval_roots(y1_.data(), g_hi_.data())) {
      error_ = "a root function could not be evaluated";
      return StepResult::Failed;
    }
    pending_ = true;
  }
  StepResult r = StepResult::Ok;
  if (locate(r, tret)) return r;
  pending_ = false;
  std::copy(y1_.begin(), y1_.end(), y_.begin());
  std::swap(g_lo_, g_hi_);
  t_lo_ = tret = t1_;
  return t1_ >= t_stop ? StepResult::StopTime : StepResult::Ok;
}

std::unique_ptr<Integrator> make_dopri5(SimState& s, bool detect_stiffness) {
  return std::make_unique<Dopri5>(s, detect_stiffness);
}

}  // namespace mmca::simulation::detail
