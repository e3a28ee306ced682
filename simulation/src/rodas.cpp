// Rodas4: the L-stable Rosenbrock method of order 4 with an embedded method of order 3 and a
// continuous extension of order 3, E. Hairer, G. Wanner, Solving Ordinary Differential Equations
// II (2nd ed., 1996), §IV.7 (the method RODAS and its dense output); the coefficients are those
// of Hairer's rodas.f (subroutine RODCOE, METH = 1), compared digit by digit with an f2c
// translation of rodas.f and with the constants of Numerical Recipes' (3rd ed.) StepperRoss.
//  - The stages, for the autonomous flows of the IR (no flow reads the time: t_node is a state
//    variable with the flow 1, so ∂f/∂t = 0 and the γ_i·h·f_t terms vanish), with
//    E = I/(γh) − J and J = ∂f/∂x at the step's start:
//      E k_i = f(y0 + Σ_{j<i} a_ij k_j) + Σ_{j<i} c_ij k_j / h,   i = 1..6,
//    y1 = y0 + Σ a_6j k_j + k_6 (a_6j = a_5j, a_65 = 1: the method is stiffly accurate); the
//    embedded solution is y1 − k_6, so the error estimate is k_6.
//  - J: the flows' symbolic Jacobian (SimState::NodeData::jac, ir::derivative), or forward
//    differences with rodas.f's increment sqrt(ε·max(1e-5, |y_j|)) where a flow has none or it
//    is not finite at the point (sqrt's slope at 0); E is
//    factored by a dense LU with partial pivoting on a preallocated matrix (one per step size
//    tried; J once per step).
//  - Error: ‖k_6‖ in CVODE's weighted RMS norm at the start of the step (OneStep::wrms).
//  - Step size as in rodas.f: fac = err^(1/4)/0.9 within [1/6, 5], h_new = h/fac, with
//    Gustafsson's predictive controller after the first accepted step (HNW II, §IV.8), no
//    growth right after a rejection, h/2 when E is singular, h/4 when a stage is not finite;
//    the first step of a node by Hairer's "hinit" for order 4.
//  - Dense output: y(θ) = (1−θ)·y0 + θ·(y1 + (1−θ)·(Σ d_2j k_j + θ·Σ d_3j k_j)); the events
//    are located on it by OneStep (one_step.cpp), as for dopri5.
// Nothing here allocates after construction.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "one_step.hpp"
#include "sim_state.hpp"

namespace mmca::simulation::detail {

namespace {
constexpr double kGamma = 0.25;
constexpr double a21 = 0.1544000000000000e+01;
constexpr double a31 = 0.9466785280815826e+00, a32 = 0.2557011698983284e+00;
constexpr double a41 = 0.3314825187068521e+01, a42 = 0.2896124015972201e+01,
                 a43 = 0.9986419139977817e+00;
constexpr double a51 = 0.1221224509226641e+01, a52 = 0.6019134481288629e+01,
                 a53 = 0.1253708332932087e+02, a54 = -0.6878860361058950e+00;
constexpr double c21 = -0.5668800000000000e+01;
constexpr double c31 = -0.2430093356833875e+01, c32 = -0.2063599157091915e+00;
constexpr double c41 = -0.1073529058151375e+00, c42 = -0.9594562251023355e+01,
                 c43 = -0.2047028614809616e+02;
constexpr double c51 = 0.7496443313967647e+01, c52 = -0.1024680431464352e+02,
                 c53 = -0.3399990352819905e+02, c54 = 0.1170890893206160e+02;
constexpr double c61 = 0.8083246795921522e+01, c62 = -0.7981132988064893e+01,
                 c63 = -0.3152159432874371e+02, c64 = 0.1631930543123136e+02,
                 c65 = -0.6058818238834054e+01;
constexpr double d21 = 0.1012623508344586e+02, d22 = -0.7487995877610167e+01,
                 d23 = -0.3480091861555747e+02, d24 = -0.7992771707568823e+01,
                 d25 = 0.1025137723295662e+01;
constexpr double d31 = -0.6762803392801253e+00, d32 = 0.6087714651680015e+01,
                 d33 = 0.1643084320892478e+02, d34 = 0.2476722511418386e+02,
                 d35 = -0.6594389125716872e+01;
constexpr double kSafe = 0.9, kFacLo = 1.0 / 6.0, kFacHi = 5.0;  // h_new = h / fac
constexpr double kUround = std::numeric_limits<double>::epsilon();

double root4(double v) {  // v^(1/4), without pow's cost
  return std::sqrt(std::sqrt(v));
}

class Rodas4 final : public OneStep {
 public:
  explicit Rodas4(SimState& s) : OneStep(s) {
    for (auto* v : {&y0_, &f0_, &fy_, &ytmp_, &cont3_, &cont4_, &w_}) v->assign(n_, 0.0);
    for (auto& k : k_) k.assign(n_, 0.0);
    jac_.assign(n_ * n_, 0.0);
    lu_.assign(n_ * n_, 0.0);
    inv_diag_.assign(n_, 0.0);
    perm_.assign(n_, 0);
    pb_.assign(n_, 0.0);
  }

 private:
  bool take_step(double t_stop) override;
  void interpolate(double theta, double* out) const override;
  void dense_coefficients() const;
  void forget() override {
    h_ = ih_ = 0.0;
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
  template <std::size_t N>
  int stages(double ih);  // k_1..k_6 and y1_ (SimState::rhs's codes)
  template <std::size_t N>
  bool accept(double h, double ih, double err, bool last, double t, double t_stop);

  std::vector<double> y0_, f0_, fy_, ytmp_;
  mutable std::vector<double> cont3_, cont4_;  // the dense output (dense_coefficients)
  mutable bool dense_ready_ = false;
  std::vector<double> w_;  // the error weights at y0_ (OneStep::error_weights)
  std::array<std::vector<double>, 6> k_;
  std::vector<double> jac_, lu_;    // n×n, row-major
  std::vector<double> inv_diag_;    // 1/U_kk: six solves per factorization multiply, not divide
  std::vector<int> perm_;           // the row exchanges composed: row k of P·b is b[perm_[k]]
  mutable std::vector<double> pb_;  // solve's P·b for N = 0
  // The next step size and its reciprocal (ih_ = fac/h: no division between the error and the
  // next step's matrix); the last accepted step and erracc^(-1/4) for Gustafsson's controller.
  double h_ = 0.0, ih_ = 0.0, hacc_ = 0.0, r_erracc_ = 0.0;
  bool reject_ = false;
  long naccpt_ = 0;
};

// f0_ = f(y0_) and jac_ = ∂f/∂x there. With a symbolic Jacobian both come from one pass of the
// node's flows_jac block (what flows and derivatives share computed once); where it has none,
// or an entry is not finite (sqrt's slope at 0), forward differences. 0, or 1: f not finite,
// 2: J not finite.
int Rodas4::flow_and_jacobian() {
  const bool analytic = s_.has_analytic_jacobian();
  const NodeData& d = s_.nodes[static_cast<std::size_t>(s_.node)];
  ++stats_.jac_evals;
  int rc = 2;
  if (analytic) {
    ++stats_.rhs_evals;
    rc = s_.rhs_and_jacobian(y0_.data(), f0_.data());
    if (rc == 0) {
      std::fill(jac_.begin(), jac_.end(), 0.0);
      for (std::size_t k = 0; k < d.jac.size(); ++k)
        jac_[static_cast<std::size_t>(d.jac[k].row) * n_ + static_cast<std::size_t>(d.jac[k].col)] =
            s_.jac_values[k];
      return 0;
    }
    if (rc != 2) return 1;
  } else if (eval_rhs(y0_.data(), f0_.data()) != 0) {
    return 1;
  }
  const std::size_t n = n_;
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
bool Rodas4::decompose(double ih) {
  const std::size_t n = N > 0 ? N : n_;
  const double diag = ih / kGamma;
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
inline void Rodas4::solve(double* b) const {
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

// The six stages of one step of size h = 1/ih from y0_ (f0_ = f(y0_)); y1_ the 4th-order
// solution. For a fixed N the k_j are locals until the end (the compiler then knows that no
// store to y or f changes them) and are copied to k_ for the error and the dense output.
template <std::size_t N>
int Rodas4::stages(double ih) {
  const std::size_t n = N > 0 ? N : n_;
  const double* y0 = y0_.data();
  std::array<std::array<double, (N > 0 ? N : 1)>, 6> kl;  // every entry written before read
  const auto k = [&](std::size_t j) { return N > 0 ? kl[j].data() : k_[j].data(); };
  double *k1 = k(0), *k2 = k(1), *k3 = k(2), *k4 = k(3), *k5 = k(4), *k6 = k(5);
  double *y = ytmp_.data(), *f = fy_.data();
  int bad = 0;
  std::copy(f0_.begin(), f0_.end(), k1);
  solve<N>(k1);
  for (std::size_t i = 0; i < n; ++i) y[i] = y0[i] + a21 * k1[i];
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i) k2[i] = f[i] + c21 * k1[i] * ih;
  solve<N>(k2);
  for (std::size_t i = 0; i < n; ++i) y[i] = y0[i] + a31 * k1[i] + a32 * k2[i];
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i) k3[i] = f[i] + (c31 * k1[i] + c32 * k2[i]) * ih;
  solve<N>(k3);
  for (std::size_t i = 0; i < n; ++i) y[i] = y0[i] + a41 * k1[i] + a42 * k2[i] + a43 * k3[i];
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i) k4[i] = f[i] + (c41 * k1[i] + c42 * k2[i] + c43 * k3[i]) * ih;
  solve<N>(k4);
  for (std::size_t i = 0; i < n; ++i)
    y[i] = y0[i] + a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i];
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i)
    k5[i] = f[i] + (c51 * k1[i] + c52 * k2[i] + c53 * k3[i] + c54 * k4[i]) * ih;
  solve<N>(k5);
  for (std::size_t i = 0; i < n; ++i) y[i] += k5[i];  // the embedded 3rd-order solution
  bad |= eval_rhs(y, f);
  for (std::size_t i = 0; i < n; ++i)
    k6[i] = f[i] + (c61 * k1[i] + c62 * k2[i] + c63 * k3[i] + c64 * k4[i] + c65 * k5[i]) * ih;
  solve<N>(k6);
  for (std::size_t i = 0; i < n; ++i) y1_[i] = y[i] + k6[i];
  if constexpr (N > 0)
    for (std::size_t j = 0; j < 6; ++j) std::copy(kl[j].begin(), kl[j].end(), k_[j].begin());
  return bad;
}

// An accepted step: the next step size (rodas.f's controller), the dense output, the times.
// With q = err^(1/4): fac = q/safe and Gustafsson's (hacc/h)·(err²/erracc)^(1/4)/safe =
// P·q² with P = hacc/(h·safe)·erracc^(-1/4) known before the error; the next 1/h is fac/h.
// Only multiplications then stand between the error and the next step's matrix.
template <std::size_t N>
bool Rodas4::accept(double h, double ih, double err, bool last, double t, double t_stop) {
  constexpr double kInvSafe = 1.0 / kSafe;
  const double p = hacc_ * ih * kInvSafe * r_erracc_;
  const double q = root4(err);
  double fac = std::clamp(q * kInvSafe, kFacLo, kFacHi);
  if (naccpt_ > 0) fac = std::max(fac, std::clamp(p * (q * q), kFacLo, kFacHi));
  ++naccpt_;
  hacc_ = h;
  r_erracc_ = 1.0 / root4(std::max(1e-2, err));
  double hnew = h / fac, ihnew = ih * fac;
  if (reject_ && hnew > h) {
    hnew = h;
    ihnew = ih;
  }
  reject_ = false;
  dense_ready_ = false;  // the dense output's coefficients when first needed
  t0_ = t;
  t1_ = last ? t_stop : t + h;
  h_ = hnew;
  ih_ = ihnew;
  return true;
}

// One accepted step from t1_ (its state y1_) towards t_stop, never past it.
bool Rodas4::take_step(double t_stop) {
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
bool Rodas4::step_n(double t_stop) {
  const double t = t1_;
  std::copy(y1_.begin(), y1_.end(), y0_.begin());
  // y1_ is not a stage of the last step: f is evaluated anew there
  if (const int rc = flow_and_jacobian(); rc != 0) {
    error_ = std::string(rc == 1 ? "the flow" : "the flow's Jacobian") +
             " is not finite at t = " + std::to_string(t) + " s";
    return false;
  }
  error_weights(y0_.data(), w_.data());
  double h = h_, ih = ih_;
  if (!(h > 0.0)) {
    h = initial_step(y0_.data(), f0_.data(), t_stop - t, 4, ytmp_.data(), fy_.data());
    ih = 1.0 / h;
  }
  for (int tries = 0;; ++tries) {
    bool last = false;
    const double h_tried = h;
    if (!try_size(t, t_stop, tries, h, last)) return false;
    if (h != h_tried) ih = 1.0 / h;  // cut to end on t_stop
    if (!decompose<N>(ih)) {         // I/(γh) − J singular: a smaller step moves the diagonal
      h *= 0.5;
      ih = 1.0 / h;
      reject_ = true;
      continue;
    }
    const int bad = stages<N>(ih);
    if (bad < 0) {
      error_ = "the flow could not be evaluated at t = " + std::to_string(t) + " s";
      return false;
    }
    const double err = bad != 0 ? std::numeric_limits<double>::quiet_NaN()
                                : wrms_weighted(k_[5].data(), w_.data());
    if (!(err <= 1.0)) {  // rejected (not finite: a quarter of the step)
      const double fac = root4(err) / kSafe;
      h /= std::isfinite(fac) ? std::clamp(fac, kFacLo, kFacHi) : 4.0;
      ih = 1.0 / h;
      reject_ = true;
      continue;
    }
    return accept<N>(h, ih, err, last, t, t_stop);
  }
}

// The continuous extension's coefficients of the last accepted step (its k_), computed when a
// root is located or a point interpolated, not at every step.
void Rodas4::dense_coefficients() const {
  for (std::size_t i = 0; i < n_; ++i) {
    cont3_[i] = d21 * k_[0][i] + d22 * k_[1][i] + d23 * k_[2][i] + d24 * k_[3][i] + d25 * k_[4][i];
    cont4_[i] = d31 * k_[0][i] + d32 * k_[1][i] + d33 * k_[2][i] + d34 * k_[3][i] + d35 * k_[4][i];
  }
  dense_ready_ = true;
}

void Rodas4::interpolate(double th, double* out) const {
  if (!dense_ready_) dense_coefficients();
  const double th1 = 1.0 - th;
  for (std::size_t i = 0; i < n_; ++i)
    out[i] = th1 * y0_[i] + th * (y1_[i] + th1 * (cont3_[i] + th * cont4_[i]));
}
}  // namespace

std::unique_ptr<Integrator> make_rodas(SimState& s) {
  return std::make_unique<Rodas4>(s);
}

}  // namespace mmca::simulation::detail
