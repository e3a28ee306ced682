// Two Rosenbrock methods for stiff flows (coefficients: mmca/simulation/rosenbrock.hpp):
//  - Rodas4: L-stable, order 4 with an embedded method of order 3 and a continuous extension
//    of order 3, E. Hairer, G. Wanner, Solving Ordinary Differential Equations II (2nd ed.,
//    1996), §IV.7 (the method RODAS and its dense output); the coefficients of Hairer's rodas.f
//    (RODCOE, METH = 1), compared digit by digit with an f2c translation of rodas.f and with
//    Numerical Recipes' (3rd ed.) StepperRoss. Six right-hand sides a step.
//  - Ros4: the L-stable 4-stage method of order 4 (embedded order 3) of HNW II §IV.7 (Hairer's
//    ros4.f, METH = 6: IWORK(2) = 6 selects LSTAB). Its 4th stage reuses the 3rd stage's flow:
//    three right-hand sides a step. Dense output: a continuous extension of order 3 from its
//    stages and one auxiliary stage w = (hE)⁻¹u_1 (a substitution, no right-hand side), with
//    the stiff limit (1−θ)³ (its derivation: mmca/simulation/rosenbrock.hpp, Ros4).
//  - The stages, for the autonomous flows of the IR (no flow reads the time: t_node is a state
//    variable with the flow 1, so ∂f/∂t = 0 and the γ_i·h·f_t terms vanish), with
//    E = I/(γh) − J and J = ∂f/∂x at the step's start:
//      E k_i = f(y0 + Σ_{j<i} a_ij k_j) + Σ_{j<i} c_ij k_j / h,
//    y1 = y0 + Σ m_j k_j. Rodas4 is stiffly accurate (m_j = a_6j = a_5j, a_65 = 1, m_6 = 1):
//    its embedded solution is y1 − k_6, its error estimate k_6; Ros4's is Σ e_j k_j.
//  - J: the flows' symbolic Jacobian (SimState::NodeData::jac, ir::derivative), or forward
//    differences with rodas.f's increment sqrt(ε·max(1e-5, |y_j|)) where a flow has none or it
//    is not finite at the point (sqrt's slope at 0); E is
//    factored by a dense LU with partial pivoting on a preallocated matrix (one per step size
//    tried; J once per step).
//  - Error: the estimate in CVODE's weighted RMS norm at the start of the step (OneStep::wrms);
//    within 1e-12 of 1 the accept decision is taken on the norm with divisions (OneStep::wrms),
//    not on the precomputed weights, so it is the documented norm's.
//  - Step size as in rodas.f (ros4.f's is the same): fac = err^(1/4)/0.9 within [1/6, 5],
//    1/h_new = fac/h, with Gustafsson's predictive controller after the first accepted step
//    (HNW II, §IV.8), no growth right after a rejection, h/2 when E is singular, h/4 when a
//    stage is not finite; the first step of a node by Hairer's "hinit" for order 4. The step
//    is kept as 1/h and h = 1/(1/h) (one value: the stages' h and the time advance agree).
//  - Dense output: y(θ) = (1−θ)·y0 + θ·(y1 + (1−θ)·(c3 + θ·c4)); the events are located on it
//    by OneStep (one_step.cpp), as for dopri5.
// Nothing here allocates after construction.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mmca/simulation/rosenbrock.hpp"
#include "one_step.hpp"
#include "sim_state.hpp"

namespace mmca::simulation::detail {

namespace {
constexpr double kSafe = 0.9, kFacLo = 1.0 / 6.0, kFacHi = 5.0;  // h_new = h / fac
constexpr double kUround = std::numeric_limits<double>::epsilon();

double root4(double v) {  // v^(1/4), without pow's cost
  return std::sqrt(std::sqrt(v));
}

using R4 = rosenbrock::Rodas4;
using L4 = rosenbrock::Ros4;

class Rosenbrock final : public OneStep {
 public:
  Rosenbrock(SimState& s, bool ros4)
      : OneStep(s), ros4_(ros4), inv_gamma_(1.0 / (ros4 ? L4::gamma : R4::gamma)) {
    for (auto* v : {&y0_, &f0_, &aux_, &fy_, &ytmp_, &cont3_, &cont4_, &w_}) v->assign(n_, 0.0);
    for (auto& k : k_) k.assign(n_, 0.0);
    jac_.assign(n_ * n_, 0.0);
    lu_.assign(n_ * n_, 0.0);
    inv_diag_.assign(n_, 0.0);
    perm_.assign(n_, 0);
    pb_.assign(n_, 0.0);
  }

 private:
  bool take_step(double t_stop) override;
  void interpolate(double theta, double* out) override;
  void dense_coefficients();
  void forget() override {  // at a restart: the node may have changed
    analytic_ = -1;
    jac_pattern_only_ = false;
    ih_ = 0.0;
    reject_ = false;
    naccpt_ = 0;
  }
  int flow_and_jacobian();  // f0_ and jac_ at y0_
  // The arithmetic of a step for n = N variables (N = 0: n_ at run time). A small system's
  // loops are then unrolled by the compiler: they are half of a step's instructions at n = 3.
  template <std::size_t N>
  bool step_n(double t_stop);
  template <std::size_t N>
  bool decompose(double ih);  // lu_ = LU of I/(γh) − jac_ (ih = 1/h); false: singular
  template <std::size_t N>
  [[gnu::always_inline]] void solve(double* b) const;  // b := E⁻¹ b (inlined: b in registers)
  // The stages from y0_: y1_ and the error estimate in k_[5] (SimState::rhs's codes).
  template <class T, std::size_t N>
  int first_stages(double ih, double* k1, double* k2, double* k3);
  template <std::size_t N>
  int stages_rodas4(double ih);
  template <std::size_t N>
  int stages_ros4(double ih);
  double error_norm() const;
  void accept(double h, double ih, double err, bool last, double t, double t_stop);

  const bool ros4_;         // Ros4, else Rodas4
  const double inv_gamma_;  // 1/γ
  std::vector<double> y0_, f0_, fy_, ytmp_;
  std::vector<double> aux_;            // Ros4's dense output: w = (hE)⁻¹ u_1
  std::vector<double> cont3_, cont4_;  // the dense output (dense_coefficients)
  bool dense_ready_ = false;
  std::vector<double> w_;  // the error weights at y0_ (OneStep::error_weights)
  std::array<std::vector<double>, 6> k_;
  std::vector<double> jac_, lu_;    // n×n, row-major
  std::vector<double> inv_diag_;    // 1/U_kk: every solve of a factorization multiplies
  std::vector<int> perm_;           // the row exchanges composed: row k of P·b is b[perm_[k]]
  mutable std::vector<double> pb_;  // solve's P·b for N = 0
  // 1/h of the next step (fac/h: no division between the error and the next step's matrix;
  // 0: none yet); the last accepted step and erracc^(-1/4) for Gustafsson's controller; the
  // 1/h of the accepted step's stages and lu_ (Ros4's dense output: t1_ − t0_ is h rounded).
  double ih_ = 0.0, hacc_ = 0.0, r_erracc_ = 0.0, ih_acc_ = 0.0;
  bool reject_ = false;
  long naccpt_ = 0;
  // Per node (reset at a restart): whether it has a symbolic Jacobian (-1: not asked yet), and
  // whether jac_ is zero outside its pattern (only the pattern's entries written since).
  int analytic_ = -1;
  bool jac_pattern_only_ = false;
};

// f0_ = f(y0_) and jac_ = ∂f/∂x there. With a symbolic Jacobian both come from one pass of the
// node's flows_jac block (what flows and derivatives share computed once); where it has none,
// or an entry is not finite (sqrt's slope at 0), forward differences. 0, or 1: f not finite,
// 2: J not finite.
int Rosenbrock::flow_and_jacobian() {
  if (analytic_ < 0) analytic_ = s_.has_analytic_jacobian() ? 1 : 0;
  const bool analytic = analytic_ == 1;
  const NodeData& d = s_.nodes[static_cast<std::size_t>(s_.node)];
  ++stats_.jac_evals;
  int rc = 2;
  if (analytic) {
    ++stats_.rhs_evals;
    rc = s_.rhs_and_jacobian(y0_.data(), f0_.data());
    if (rc == 0) {
      if (!jac_pattern_only_) std::fill(jac_.begin(), jac_.end(), 0.0);
      jac_pattern_only_ = true;
      const double* entries = s_.fj_values.data() + s_.nvars;  // after the flows
      for (std::size_t k = 0; k < d.jac.size(); ++k)
        jac_[static_cast<std::size_t>(d.jac[k].row) * n_ + static_cast<std::size_t>(d.jac[k].col)] =
            entries[k];
      return 0;
    }
    if (rc != 2) return 1;
  } else if (eval_rhs(y0_.data(), f0_.data()) != 0) {
    return 1;
  }
  const std::size_t n = n_;
  jac_pattern_only_ = false;  // every entry written below
  std::copy(y0_.begin(), y0_.end(), ytmp_.begin());
  for (std::size_t j = 0; j < n; ++j) {
    const double delt = std::sqrt(kUround * std::max(1e-5, std::abs(y0_[j])));
    ytmp_[j] = y0_[j] + delt;
    if (eval_rhs(ytmp_.data(), fy_.data()) != 0) return 2;
    for (std::size_t i = 0; i < n; ++i) jac_[i * n + j] = (fy_[i] - f0_[i]) / delt;
    ytmp_[j] = y0_[j];
  }
  return 0;
}

// Doolittle with row exchanges (LAPACK's getrf order): P·E = L·U, L unit lower, in place.
template <std::size_t N>
bool Rosenbrock::decompose(double ih) {
  const std::size_t n = N > 0 ? N : n_;
  const double diag = ih * inv_gamma_;
  double* __restrict lu = lu_.data();
  const double* __restrict jac = jac_.data();
  int* __restrict perm = perm_.data();
#pragma GCC unroll 36
  for (std::size_t i = 0; i < n * n; ++i) lu[i] = -jac[i];
#pragma GCC unroll 6
  for (std::size_t i = 0; i < n; ++i) lu[i * n + i] += diag;
#pragma GCC unroll 6
  for (std::size_t k = 0; k < n; ++k) perm[k] = static_cast<int>(k);
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t p = k;
    for (std::size_t i = k + 1; i < n; ++i)
      if (std::abs(lu[i * n + k]) > std::abs(lu[p * n + k])) p = i;
    const double pivot = lu[p * n + k];
    if (pivot == 0.0 || !std::isfinite(pivot)) return false;
    if (p != k) {
      std::swap(perm[k], perm[p]);
      for (std::size_t j = 0; j < n; ++j) std::swap(lu[k * n + j], lu[p * n + j]);
    }
    const double inv = 1.0 / pivot;
    inv_diag_[k] = inv;
    for (std::size_t i = k + 1; i < n; ++i) {
      const double l = lu[i * n + k] * inv;
      lu[i * n + k] = l;
      if (l != 0.0)
        for (std::size_t j = k + 1; j < n; ++j) lu[i * n + j] -= l * lu[k * n + j];
    }
  }
  return true;
}

// The forward and back substitutions on the factored E, on the rows of P·b. For a fixed N the
// vector lives in registers (the loops unrolled): in memory, every substitution waited for the
// store of the one before, a quarter of a Robertson run's time.
template <std::size_t N>
inline void Rosenbrock::solve(double* b) const {
  const std::size_t n = N > 0 ? N : n_;
  std::array<double, (N > 0 ? N : 1)> local{};
  double* v = N > 0 ? local.data() : pb_.data();
  const double *lu = lu_.data(), *d = inv_diag_.data();
  const int* perm = perm_.data();
#pragma GCC unroll 6
  for (std::size_t k = 0; k < n; ++k) v[k] = b[static_cast<std::size_t>(perm[k])];
#pragma GCC unroll 6
  for (std::size_t i = 1; i < n; ++i) {
    double s = v[i];
#pragma GCC unroll 6
    for (std::size_t j = 0; j < i; ++j) s -= lu[i * n + j] * v[j];
    v[i] = s;
  }
#pragma GCC unroll 6
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t i = n - 1 - r;
    double s = v[i];
#pragma GCC unroll 6
    for (std::size_t j = i + 1; j < n; ++j) s -= lu[i * n + j] * v[j];
    v[i] = s * d[i];
  }
#pragma GCC unroll 6
  for (std::size_t k = 0; k < n; ++k) b[k] = v[k];
}

// The first three stages, the same shape in both methods (T: their coefficients): k_1..k_3 from
// y0_ and f0_; fy_ is left holding f at the 3rd stage's argument (Ros4's 4th stage reuses it).
template <class T, std::size_t N>
[[gnu::always_inline]] inline int Rosenbrock::first_stages(double ih, double* k1, double* k2,
                                                           double* k3) {
  const std::size_t n = N > 0 ? N : n_;
  const double* y0 = y0_.data();
  double *y = ytmp_.data(), *f = fy_.data();
  int bad = 0;
  for (std::size_t i = 0; i < n; ++i) k1[i] = f0_[i];  // not memmove: n is known for N > 0
  solve<N>(k1);
  for (std::size_t i = 0; i < n; ++i) y[i] = y0[i] + T::a21 * k1[i];
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i) k2[i] = f[i] + T::c21 * k1[i] * ih;
  solve<N>(k2);
  for (std::size_t i = 0; i < n; ++i) y[i] = y0[i] + T::a31 * k1[i] + T::a32 * k2[i];
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i) k3[i] = f[i] + (T::c31 * k1[i] + T::c32 * k2[i]) * ih;
  solve<N>(k3);
  return bad;
}

// Rodas4's six stages of one step of size h = 1/ih from y0_ (f0_ = f(y0_)); y1_ the 4th-order
// solution, k_6 the error estimate. For a fixed N the k_j are locals until the end (the
// compiler then knows that no store to y or f changes them) and are copied to k_ for the error
// and the dense output.
template <std::size_t N>
int Rosenbrock::stages_rodas4(double ih) {
  const std::size_t n = N > 0 ? N : n_;
  const double* y0 = y0_.data();
  std::array<std::array<double, (N > 0 ? N : 1)>, 6> kl;  // every entry written before read
  const auto k = [&](std::size_t j) { return N > 0 ? kl[j].data() : k_[j].data(); };
  double *k1 = k(0), *k2 = k(1), *k3 = k(2), *k4 = k(3), *k5 = k(4), *k6 = k(5);
  double *y = ytmp_.data(), *f = fy_.data();
  int bad = first_stages<R4, N>(ih, k1, k2, k3);
  for (std::size_t i = 0; i < n; ++i)
    y[i] = y0[i] + R4::a41 * k1[i] + R4::a42 * k2[i] + R4::a43 * k3[i];
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i)
    k4[i] = f[i] + (R4::c41 * k1[i] + R4::c42 * k2[i] + R4::c43 * k3[i]) * ih;
  solve<N>(k4);
  for (std::size_t i = 0; i < n; ++i)
    y[i] = y0[i] + R4::a51 * k1[i] + R4::a52 * k2[i] + R4::a53 * k3[i] + R4::a54 * k4[i];
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i)
    k5[i] = f[i] + (R4::c51 * k1[i] + R4::c52 * k2[i] + R4::c53 * k3[i] + R4::c54 * k4[i]) * ih;
  solve<N>(k5);
  for (std::size_t i = 0; i < n; ++i) y[i] += k5[i];  // the embedded 3rd-order solution
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i)
    k6[i] = f[i] + (R4::c61 * k1[i] + R4::c62 * k2[i] + R4::c63 * k3[i] + R4::c64 * k4[i] +
                    R4::c65 * k5[i]) *
                       ih;
  solve<N>(k6);
  for (std::size_t i = 0; i < n; ++i) y1_[i] = y[i] + k6[i];
  if constexpr (N > 0)
    for (std::size_t j = 0; j < 6; ++j) std::copy(kl[j].begin(), kl[j].end(), k_[j].begin());
  return bad;
}

// Ros4's four stages (three right-hand sides: the 4th stage's argument is the 3rd's); y1_ the
// 4th-order solution, k_[5] the error estimate Σ e_j k_j; k_[0..3] the stages, for the dense
// output.
template <std::size_t N>
int Rosenbrock::stages_ros4(double ih) {
  const std::size_t n = N > 0 ? N : n_;
  const double* y0 = y0_.data();
  std::array<std::array<double, (N > 0 ? N : 1)>, 4> kl;  // every entry written before read
  const auto k = [&](std::size_t j) { return N > 0 ? kl[j].data() : k_[j].data(); };
  double *k1 = k(0), *k2 = k(1), *k3 = k(2), *k4 = k(3);
  const double* f = fy_.data();  // the 3rd stage's flow (first_stages)
  double* e = k_[5].data();
  const int bad = first_stages<L4, N>(ih, k1, k2, k3);
  for (std::size_t i = 0; i < n; ++i)  // the same f: a_4j = a_3j
    k4[i] = f[i] + (L4::c41 * k1[i] + L4::c42 * k2[i] + L4::c43 * k3[i]) * ih;
  solve<N>(k4);
  double *s1 = k_[0].data(), *s2 = k_[1].data(), *s3 = k_[2].data(), *s4 = k_[3].data();
  double* y1 = y1_.data();
  for (std::size_t i = 0; i < n; ++i) {
    y1[i] = y0[i] + L4::m1 * k1[i] + L4::m2 * k2[i] + L4::m3 * k3[i] + L4::m4 * k4[i];
    e[i] = L4::e1 * k1[i] + L4::e2 * k2[i] + L4::e3 * k3[i] + L4::e4 * k4[i];
    if constexpr (N > 0) {  // kept for the dense output, stored from the registers
      s1[i] = k1[i];
      s2[i] = k2[i];
      s3[i] = k3[i];
      s4[i] = k4[i];
    }
  }
  return bad;
}

// The error estimate's norm (k_[5]) with the weights of the step's start; within 1e-12 of the
// accept threshold 1 the norm with divisions (e_i/d_i is not e_i·(1/d_i)) decides.
double Rosenbrock::error_norm() const {
  const double err = wrms_weighted(k_[5].data(), w_.data());
  return std::abs(err - 1.0) <= 1e-12 ? wrms(k_[5].data(), y0_.data()) : err;
}

// An accepted step: the next step size (rodas.f's controller), the times.
// With q = err^(1/4): fac = q/safe and Gustafsson's (hacc/h)·(err²/erracc)^(1/4)/safe =
// P·q² with P = hacc/(h·safe)·erracc^(-1/4) known before the error; the next 1/h is fac/h.
// Only multiplications then stand between the error and the next step's matrix.
void Rosenbrock::accept(double h, double ih, double err, bool last, double t, double t_stop) {
  constexpr double kInvSafe = 1.0 / kSafe;
  const double p = hacc_ * ih * kInvSafe * r_erracc_;
  const double q = root4(err);
  double fac = std::clamp(q * kInvSafe, kFacLo, kFacHi);
  if (naccpt_ > 0) fac = std::max(fac, std::clamp(p * (q * q), kFacLo, kFacHi));
  ++naccpt_;
  hacc_ = h;
  ih_acc_ = ih;
  r_erracc_ = 1.0 / root4(std::max(1e-2, err));
  ih_ = reject_ && fac < 1.0 ? ih : ih * fac;  // no growth right after a rejection
  reject_ = false;
  t0_ = t;
  t1_ = last ? t_stop : t + h;
}

// One accepted step from t1_ (its state y1_) towards t_stop, never past it.
bool Rosenbrock::take_step(double t_stop) {
  switch (n_) {
    case 1:
      return step_n<1>(t_stop);
    case 2:
      return step_n<2>(t_stop);
    case 3:
      return step_n<3>(t_stop);
    case 4:
      return step_n<4>(t_stop);
    case 5:
      return step_n<5>(t_stop);
    case 6:
      return step_n<6>(t_stop);
    default:
      return step_n<0>(t_stop);
  }
}

template <std::size_t N>
bool Rosenbrock::step_n(double t_stop) {
  const double t = t1_;
  dense_ready_ = false;  // y0_ and y1_ change from here: the coefficients, when next needed
  for (std::size_t i = 0; i < (N > 0 ? N : n_); ++i) y0_[i] = y1_[i];
  // y1_ is not a stage of the last step: f is evaluated anew there
  if (const int rc = flow_and_jacobian(); rc != 0) {
    error_ = std::string(rc == 1 ? "the flow" : "the flow's Jacobian") +
             " is not finite at t = " + std::to_string(t) + " s";
    return false;
  }
  error_weights(y0_.data(), w_.data());
  double ih = ih_;
  if (!(ih > 0.0))
    ih = 1.0 / initial_step(y0_.data(), f0_.data(), t_stop - t, 4, ytmp_.data(), fy_.data());
  for (int tries = 0;; ++tries) {
    bool last = false;
    double h = 1.0 / ih;  // the step's one size: its stages' 1/h and its time advance
    if (!try_size(t, t_stop, tries, h, last)) return false;
    if (last) ih = 1.0 / h;   // cut to end on t_stop
    if (!decompose<N>(ih)) {  // I/(γh) − J singular: a smaller step moves the diagonal
      ih *= 2.0;
      reject_ = true;
      continue;
    }
    const int bad = ros4_ ? stages_ros4<N>(ih) : stages_rodas4<N>(ih);
    if (bad < 0) {
      error_ = "the flow could not be evaluated at t = " + std::to_string(t) + " s";
      return false;
    }
    const double err = bad != 0 ? std::numeric_limits<double>::quiet_NaN() : error_norm();
    if (!(err <= 1.0)) {  // rejected (not finite: a quarter of the step)
      const double fac = root4(err) / kSafe;
      ih *= std::isfinite(fac) ? std::clamp(fac, kFacLo, kFacHi) : 4.0;
      reject_ = true;
      continue;
    }
    accept(h, ih, err, last, t, t_stop);
    return true;
  }
}

// The continuous extension's coefficients of the last accepted step, computed when a root is
// located or a point interpolated, not at every step. Rodas4: HNW's (its k_); Ros4: from its
// stages and w = (hE)⁻¹ u_1 = E⁻¹(u_1/h), one substitution with the accepted step's LU.
// Invariant: lu_ and k_ are still the accepted step's: the next factorization and stages come
// only with the next step, which marks these coefficients stale first (step_n).
void Rosenbrock::dense_coefficients() {
  dense_ready_ = true;
  const std::size_t n = n_;
  if (ros4_) {
    double* w = aux_.data();
    for (std::size_t i = 0; i < n; ++i) w[i] = k_[0][i] * ih_acc_;
    solve<0>(w);
    for (std::size_t i = 0; i < n; ++i) {
      cont3_[i] = L4::d21 * k_[0][i] + L4::d22 * k_[1][i] + L4::d23 * k_[2][i] +
                  L4::d24 * k_[3][i] + L4::d2w * w[i];
      cont4_[i] = L4::d31 * k_[0][i] + L4::d32 * k_[1][i] + L4::d33 * k_[2][i] +
                  L4::d34 * k_[3][i] + L4::d3w * w[i];
    }
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    cont3_[i] = R4::d21 * k_[0][i] + R4::d22 * k_[1][i] + R4::d23 * k_[2][i] + R4::d24 * k_[3][i] +
                R4::d25 * k_[4][i];
    cont4_[i] = R4::d31 * k_[0][i] + R4::d32 * k_[1][i] + R4::d33 * k_[2][i] + R4::d34 * k_[3][i] +
                R4::d35 * k_[4][i];
  }
}

void Rosenbrock::interpolate(double th, double* out) {
  if (!dense_ready_) dense_coefficients();
  const double th1 = 1.0 - th;
  for (std::size_t i = 0; i < n_; ++i)
    out[i] = th1 * y0_[i] + th * (y1_[i] + th1 * (cont3_[i] + th * cont4_[i]));
}
}  // namespace

std::unique_ptr<Integrator> make_rodas(SimState& s) {
  return std::make_unique<Rosenbrock>(s, false);
}

std::unique_ptr<Integrator> make_ros4(SimState& s) {
  return std::make_unique<Rosenbrock>(s, true);
}

}  // namespace mmca::simulation::detail
