// The step/root protocol of a one-step integrator with a dense output (one_step.hpp).
//  - Events: after each step the root functions at its end are compared with those at the last
//    reported point; a crossing (rising into a guard, falling out of an invariant or monitor) is
//    located on the dense output by Anderson–Björck's regula falsi to CVODE's time tolerance
//    100·ε·(|t| + |h|); the earliest crossing is returned with every function that has crossed
//    by then, and the rest of the step follows in the next call (as CVODE does).
//  - A stop time is never passed (take_step ends a step on it exactly).
#include "one_step.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sim_state.hpp"

namespace mmca::simulation::detail {

namespace {
constexpr double kUround = std::numeric_limits<double>::epsilon();
}

OneStep::OneStep(SimState& s)
    : s_(s),
      n_(static_cast<std::size_t>(std::max(1, s.nvars))),
      inv_n_(1.0 / static_cast<double>(n_)) {
  for (auto* v : {&y_, &y1_, &yroot_}) v->assign(n_, 0.0);
  OneStep::roots_changed();
}

void OneStep::roots_changed() {
  const auto nr = static_cast<std::size_t>(std::max(1, s_.nroots));
  for (auto* g : {&g_lo_, &g_hi_, &g_mid_}) g->assign(nr, 0.0);
  found_.assign(nr, 0);
  dir_.assign(nr, -1);
  for (int k = 0; k < s_.nroots; ++k) dir_[static_cast<std::size_t>(k)] = s_.direction(k);
}

void OneStep::restart(double t) {
  t0_ = t1_ = t_lo_ = t;
  pending_ = false;
  error_.clear();
  forget();
  std::copy(y_.begin(), y_.end(), y1_.begin());
  if (!eval_roots(y_.data(), g_lo_.data())) error_ = "a root function could not be evaluated";
}

int OneStep::eval_rhs(const double* x, double* dx) {
  ++stats_.rhs_evals;
  return s_.rhs(x, dx);
}

bool OneStep::eval_roots(const double* x, double* g) {
  if (s_.nroots == 0) return true;
  ++stats_.root_evals;
  return s_.roots(x, g) == 0;
}

double OneStep::wrms(const double* e, const double* y) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double w = e[i] / (s_.options.rtol * std::abs(y[i]) + s_.options.atol);
    sum += w * w;
  }
  return std::sqrt(sum / static_cast<double>(n_));
}

void OneStep::error_weights(const double* y, double* w) const {
  for (std::size_t i = 0; i < n_; ++i)
    w[i] = 1.0 / (s_.options.rtol * std::abs(y[i]) + s_.options.atol);
}

double OneStep::wrms_weighted(const double* e, const double* w) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double v = e[i] * w[i];
    sum += v * v;
  }
  return std::sqrt(sum * inv_n_);
}

// HNW I, II.4: h from ‖y‖/‖f‖, then from an estimate of the second derivative (sums of
// squares of the weighted components, as the tree's dopri5 has always done).
double OneStep::initial_step(const double* y0, const double* f0, double hmax, int order,
                             double* ytmp, double* f1) {
  const auto sk = [&](std::size_t i) {
    return s_.options.atol + s_.options.rtol * std::abs(y0[i]);
  };
  double dnf = 0.0, dny = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    dnf += (f0[i] / sk(i)) * (f0[i] / sk(i));
    dny += (y0[i] / sk(i)) * (y0[i] / sk(i));
  }
  double h = dnf <= 1e-10 || dny <= 1e-10 ? 1e-6 : std::sqrt(dny / dnf) * 0.01;
  h = std::min(h, hmax);
  for (std::size_t i = 0; i < n_; ++i) ytmp[i] = y0[i] + h * f0[i];
  if (eval_rhs(ytmp, f1) != 0) return std::min(1e-6, hmax);
  double der2 = 0.0;
  for (std::size_t i = 0; i < n_; ++i)
    der2 += ((f1[i] - f0[i]) / sk(i)) * ((f1[i] - f0[i]) / sk(i));
  der2 = std::sqrt(der2) / h;
  const double der12 = std::max(der2, std::sqrt(dnf));
  const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3)
                                   : std::pow(0.01 / der12, 1.0 / static_cast<double>(order));
  return std::min({100.0 * h, h1, hmax});
}

bool OneStep::try_size(double t, double t_stop, int tries, double& h, bool& last) {
  if (tries > 100 || !(h > 16.0 * kUround * std::max(std::abs(t), 1e-3))) {
    error_ =
        "step size too small at t = " + std::to_string(t) + " s (h = " + std::to_string(h) + " s)";
    return false;
  }
  last = t + 1.01 * h >= t_stop;
  if (last) h = t_stop - t;
  return true;
}

// "after" a crossing: inside the guard (w ≥ 0) for a rising witness, outside (w < 0) for a
// falling one. A crossing is a change from not-after to after.
bool OneStep::after(int k, double g) const {
  return dir_[static_cast<std::size_t>(k)] > 0 ? g >= 0.0 : g < 0.0;
}

double OneStep::time_tol() const {
  return 100.0 * kUround * (std::abs(t1_) + std::abs(t1_ - t0_));
}

bool OneStep::dense(double t, double* out) {
  const double h = t1_ - t0_;
  const double tol = time_tol();
  if (t < t0_ - tol || t > t1_ + tol) return false;
  if (h == 0.0) {
    std::copy(y1_.begin(), y1_.end(), out);
    return true;
  }
  interpolate((t - t0_) / h, out);
  return true;
}

// The crossing time of root function k in (lo, hi], where it is not-after at lo and after at
// hi, on the dense output: Anderson–Björck's regula falsi on F = dir·g (F ≤ 0 before, ≥ 0
// after), the new point kept ε·tol inside the bracket, a bisection when the bracket stalls.
// Returns the first point known to be after the crossing (as CVODE returns its root).
double OneStep::solve_root(int k, double lo, double glo, double hi, double ghi) {
  const auto ks = static_cast<std::size_t>(k);
  const auto sgn = static_cast<double>(dir_[ks]);
  const double ttol = time_tol();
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
    dense(c, yroot_.data());
    if (!eval_roots(yroot_.data(), g_mid_.data())) return b;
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
bool OneStep::locate(double& tret) {
  const int nr = s_.nroots;
  double tmin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < nr; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    if (after(k, g_lo_[ks]) || !after(k, g_hi_[ks])) continue;
    tmin = std::min(tmin, solve_root(k, t_lo_, g_lo_[ks], t1_, g_hi_[ks]));
  }
  if (!std::isfinite(tmin)) return false;
  const bool at_end = tmin >= t1_ - time_tol();  // the end of the step: its exact state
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
  return true;
}

StepResult OneStep::step(double t_stop, double& tret) {
  tret = t_lo_;
  if (!error_.empty()) return StepResult::Failed;
  if (!pending_) {
    if (t1_ >= t_stop) return StepResult::StopTime;
    if (!take_step(t_stop)) return StepResult::Failed;
    ++stats_.steps;
    if (!eval_roots(y1_.data(), g_hi_.data())) {
      error_ = "a root function could not be evaluated";
      return StepResult::Failed;
    }
    pending_ = true;
  }
  if (locate(tret)) return StepResult::Root;
  pending_ = false;
  std::copy(y1_.begin(), y1_.end(), y_.begin());
  std::swap(g_lo_, g_hi_);
  t_lo_ = tret = t1_;
  return t1_ >= t_stop ? StepResult::StopTime : StepResult::Ok;
}

}  // namespace mmca::simulation::detail
