// Rodas4 (simulation/src/rodas.cpp) on stiff problems, against independent oracles: Robertson's
// kinetics against the Radau IIA reference values with the sum y1 + y2 + y3 conserved, a linear
// system with the eigenvalues −1 and −1e4 against its closed form (steps, dense output and an
// event at a known time), Van der Pol at μ = 1000 against CVODE's BDF at a tight tolerance (a
// second algorithm), the difference-quotient Jacobian against the symbolic one, and the order
// (the error's fall under step halving with fixed steps, dopri5 too).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "mmca/compiler/compiler.hpp"
#include "mmca/simulation/rosenbrock.hpp"
#include "mmca/simulation/simulator.hpp"
#include "models.hpp"

using namespace mmca;
using namespace mmca::simulation;
using simulation::test::compile;

namespace {
Options with(Method m, double rtol, double atol) {
  Options o;
  o.method = m;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

// A spec of one node `Run` of the primitive `P` whose only event `Stop` ends the run.
std::string one_node(const std::string& primitive, const std::string& verify) {
  return std::string(simulation::test::kHeader) + "INITNODE = Run;\nPRIMITIVE P\n" + primitive +
         "END\nBEGIN\n  NAME = Run;\n  TYPE = P;\n  TRANSITION[Stop] = End;\nEND\nVERIFY\n" +
         verify + "END\n";
}

// y1' = −y1, y2' = −L·(y2 − y1) from (1, 0): the eigenvalues −1 and −L (L = 1e4), and
// y1 = e^(−t), y2 = A·(e^(−t) − e^(−L t)) with A = L/(L − 1). `Stop` is taken at y1 = 1/2,
// t = ln 2, when `stop` is set.
std::string linear_spec(bool stop) {
  return one_node(R"(  PARAM K : 1/s = 1;
  PARAM L : 1/s = 10000;
  VAR y1 : 1;
  VAR y2 : 1;
  FLOW y1' = -K * y1;
  FLOW y2' = -L * (y2 - y1);
  EVENT Stop WHEN y1 <= )" +
                      std::string(stop ? "0.5" : "-1") + ";\n",
                  "  INIT y1 = 1;\n  INIT y2 = 0;\n  HORIZON = 5 s;\n");
}

double y2_exact(double t) {
  const double l = 1e4;
  return l / (l - 1.0) * (std::exp(-t) - std::exp(-l * t));
}

// x'' − μ(1 − x²)x' + x = 0 (μ = 1000) from (2, 0): relaxation oscillations, the first fast
// drop through x = 0 near t ≈ (3/2 − ln 2)·μ ≈ 807 s (HNW II, §IV.1).
std::string van_der_pol_spec(bool stop) {
  return one_node(R"(  PARAM Mu : 1/s = 1000;
  PARAM W : 1/s = 1;
  VAR x : 1;
  VAR v : 1/s;
  FLOW x' = v;
  FLOW v' = Mu * (1 - x * x) * v - W * W * x;
  EVENT Stop WHEN x <= )" +
                      std::string(stop ? "0" : "-5") + ";\n",
                  "  INIT x = 2;\n  INIT v = 0;\n  HORIZON = 1200 s;\n");
}
}  // namespace

namespace {
// A Rosenbrock method in the transformed form of mmca/simulation/rosenbrock.hpp (s ≤ 6 stages).
struct Tableau {
  int s = 0;
  double gamma = 0.0;
  std::array<std::array<double, 6>, 6> a{}, c{};
  std::array<double, 6> m{}, e{};
};

Tableau rodas4() {
  using R = rosenbrock::Rodas4;
  Tableau t;
  t.s = 6;
  t.gamma = R::gamma;
  t.a[1] = {R::a21};
  t.a[2] = {R::a31, R::a32};
  t.a[3] = {R::a41, R::a42, R::a43};
  t.a[4] = {R::a51, R::a52, R::a53, R::a54};
  t.a[5] = {R::a51, R::a52, R::a53, R::a54, 1.0};  // stiffly accurate
  t.c[1] = {R::c21};
  t.c[2] = {R::c31, R::c32};
  t.c[3] = {R::c41, R::c42, R::c43};
  t.c[4] = {R::c51, R::c52, R::c53, R::c54};
  t.c[5] = {R::c61, R::c62, R::c63, R::c64, R::c65};
  t.m = {R::a51, R::a52, R::a53, R::a54, 1.0, 1.0};
  t.e = {0, 0, 0, 0, 0, 1.0};
  return t;
}

Tableau ros4() {
  using L = rosenbrock::Ros4;
  Tableau t;
  t.s = 4;
  t.gamma = L::gamma;
  t.a[1] = {L::a21};
  t.a[2] = {L::a31, L::a32};
  t.a[3] = {L::a31, L::a32, 0.0};  // the 4th stage's argument is the 3rd's
  t.c[1] = {L::c21};
  t.c[2] = {L::c31, L::c32};
  t.c[3] = {L::c41, L::c42, L::c43};
  t.m = {L::m1, L::m2, L::m3, L::m4};
  t.e = {L::e1, L::e2, L::e3, L::e4};
  return t;
}

// ros4 with its dense output's auxiliary stage as a 5th stage of the same tableau: the 3rd
// stage's argument (a_5j = a_3j) and c_5j = c_4j + δ_1j, so that u_5 = u_4 + (hE)⁻¹u_1 (what
// rodas.cpp computes as w = E⁻¹(u_1/h)); no weight in the step (m_5 = 0).
Tableau ros4_dense() {
  Tableau t = ros4();
  t.s = 5;
  t.a[4] = t.a[3];
  t.c[4] = t.c[3];
  t.c[4][0] += 1.0;
  return t;
}

// The weights of u_1..u_5 of ros4's dense output at θ: y(θ) − y0 = θ·(y1 − y0) +
// θ(1−θ)(c3 + θ·c4) with c3 = Σ d2j u_j + d2w·(u_5 − u_4), c4 likewise.
std::array<double, 6> ros4_dense_weights(double th) {
  using L = rosenbrock::Ros4;
  const std::array<double, 5> c3 = {L::d21, L::d22, L::d23, L::d24 - L::d2w, L::d2w};
  const std::array<double, 5> c4 = {L::d31, L::d32, L::d33, L::d34 - L::d3w, L::d3w};
  const std::array<double, 5> m = {L::m1, L::m2, L::m3, L::m4, 0.0};
  std::array<double, 6> w{};
  for (std::size_t j = 0; j < 5; ++j) w[j] = th * m[j] + th * (1.0 - th) * (c3[j] + th * c4[j]);
  return w;
}

// The residuals of the eight order conditions up to order 4 of HNW II, Table IV.7.1 (autonomous
// problems) for the weights w: back in the original form, Γ = (diag(1/γ) − C)⁻¹ (lower
// triangular, forward substitution), α = A·Γ, β = α + Γ, b = w·Γ; α_i = Σ_j α_ij,
// β'_i = Σ_{j<i} β_ij. For a continuous extension's weights at θ (th): the same trees over
// [0, θh], i.e. with the diagonal, Φ(t) = θ^|t|/γ(t), written in β' = β − γI (th = 1: the
// table's right-hand sides).
std::array<double, 8> order_residuals(const Tableau& t, const std::array<double, 6>& w,
                                      double th = 1.0) {
  const int s = t.s;
  const double g = t.gamma;
  std::array<std::array<double, 6>, 6> gam{}, al{}, be{};
  for (int j = 0; j < s; ++j)  // column j of Γ: (diag(1/γ) − C)·x = e_j
    for (int i = j; i < s; ++i) {
      double r = i == j ? 1.0 : 0.0;
      for (int k = j; k < i; ++k) r += t.c[i][k] * gam[k][j];
      gam[i][j] = r * g;
    }
  std::array<double, 6> b{}, alpha{}, bp{};
  for (int i = 0; i < s; ++i)
    for (int j = 0; j <= i; ++j) {
      for (int k = j; k < i; ++k) al[i][j] += t.a[i][k] * gam[k][j];
      be[i][j] = al[i][j] + (j < i ? gam[i][j] : 0.0);  // the strict lower part of α + Γ
      b[j] += w[i] * gam[i][j];
      alpha[i] += al[i][j];
      bp[i] += be[i][j];
    }
  const auto sum = [&](auto f) {
    double r = 0.0;
    for (int i = 0; i < s; ++i) r += f(i);
    return r;
  };
  const auto bsum = [&](const std::array<double, 6>& v, int i) {
    double r = 0.0;
    for (int j = 0; j < i; ++j) r += be[i][j] * v[j];
    return r;
  };
  const auto asum = [&](const std::array<double, 6>& v, int i) {
    double r = 0.0;
    for (int j = 0; j < i; ++j) r += al[i][j] * v[j];
    return r;
  };
  std::array<double, 6> a2{}, bbp{};
  for (int i = 0; i < s; ++i) a2[i] = alpha[i] * alpha[i];
  for (int i = 0; i < s; ++i) bbp[i] = bsum(bp, i);
  const double t2 = th * th, t3 = t2 * th, t4 = t3 * th;
  return {sum([&](int i) { return b[i]; }) - th,
          sum([&](int i) { return b[i] * bp[i]; }) - (t2 / 2.0 - g * th),
          sum([&](int i) { return b[i] * a2[i]; }) - t3 / 3.0,
          sum([&](int i) { return b[i] * bbp[i]; }) - (t3 / 6.0 - g * t2 + g * g * th),
          sum([&](int i) { return b[i] * a2[i] * alpha[i]; }) - t4 / 4.0,
          sum([&](int i) { return b[i] * alpha[i] * asum(bp, i); }) - (t4 / 8.0 - g * t3 / 3.0),
          sum([&](int i) { return b[i] * bsum(a2, i); }) - (t4 / 12.0 - g * t3 / 3.0),
          sum([&](int i) { return b[i] * bsum(bbp, i); }) -
              (t4 / 24.0 - g * t3 / 2.0 + 1.5 * g * g * t2 - g * g * g * th)};
}
}  // namespace

TEST_CASE("rosenbrock: the coefficients satisfy the order conditions", "[integrators][rodas]") {
  for (const bool four_stages : {false, true}) {
    const Tableau t = four_stages ? ros4() : rodas4();
    INFO((four_stages ? "ros4" : "rodas4"));
    const std::array<double, 8> r = order_residuals(t, t.m);
    for (std::size_t k = 0; k < r.size(); ++k) {
      INFO("condition " << k + 1);
      CHECK(std::abs(r[k]) < 1e-12);  // order 4
    }
    std::array<double, 6> embedded{};
    for (std::size_t i = 0; i < 6; ++i) embedded[i] = t.m[i] - t.e[i];
    const std::array<double, 8> re = order_residuals(t, embedded);
    double worst4 = 0.0;
    for (std::size_t k = 0; k < re.size(); ++k) {
      INFO("embedded, condition " << k + 1);
      if (k < 4) CHECK(std::abs(re[k]) < 1e-12);  // order 3
      if (k >= 4) worst4 = std::max(worst4, std::abs(re[k]));
    }
    CHECK(worst4 > 1e-3);  // exactly order 3: the estimate is the 4th-order term
  }
}

// R(z) of the transformed form on y' = λy (z = hλ, y0 = 1): (1/γ − z)·u_i =
// z·(1 + Σ_j a_ij u_j) + Σ_j c_ij u_j, R(z) = 1 + Σ_j m_j u_j (other weights w: a continuous
// extension's R(θ, z)).
std::complex<double> stability(const Tableau& t, std::complex<double> z,
                               const std::array<double, 6>* w = nullptr) {
  std::array<std::complex<double>, 6> u{};
  std::complex<double> r = 1.0;
  for (int i = 0; i < t.s; ++i) {
    std::complex<double> arg = 1.0, cu = 0.0;
    for (int j = 0; j < i; ++j) {
      arg += t.a[i][j] * u[j];
      cu += t.c[i][j] * u[j];
    }
    u[i] = (z * arg + cu) / (1.0 / t.gamma - z);
    r += (w ? (*w)[static_cast<std::size_t>(i)] : t.m[i]) * u[i];
  }
  return r;
}

TEST_CASE("rosenbrock: both methods are L-stable", "[integrators][rodas]") {
  for (const bool four_stages : {false, true}) {
    const Tableau t = four_stages ? ros4() : rodas4();
    INFO((four_stages ? "ros4" : "rodas4"));
    // R(∞) = 0: Rodas4 exactly (stiffly accurate); ros4 up to its γ = 0.57282, rounded to 5
    // digits (R(∞) ≈ −1.5e-5)
    CHECK(std::abs(stability(t, -1e12)) < (four_stages ? 5e-5 : 1e-9));
    CHECK(std::abs(stability(t, {0.0, 1e12})) < (four_stages ? 5e-5 : 1e-9));
    // A-stable: |R| ≤ 1 on the imaginary axis and the negative real axis
    for (double y = 1e-3; y < 1e9; y *= 1.7) {
      CHECK(std::abs(stability(t, {0.0, y})) <= 1.0 + 1e-12);
      CHECK(std::abs(stability(t, -y)) <= 1.0 + 1e-12);
    }
    CHECK(std::abs(stability(t, -1e-3) - std::exp(-1e-3)) < 1e-15);  // order ≥ 4 near 0
  }
}

TEST_CASE("ros4: the dense output satisfies the continuous order conditions",
          "[integrators][rodas]") {
  // Order 3 for every θ (the conditions of Table IV.7.1 over [0, θh]); the 4th-order ones fail
  // (a cubic in θ), so exactly order 3, as Rodas4's extension. At θ = 1 the weights are the
  // step's (continuity with y1): 1e-15 is their rounding.
  const Tableau t = ros4_dense();
  for (const double th : {0.1, 0.25, 1.0 / 3.0, 0.5, 0.7, 0.9, 1.0}) {
    INFO("theta " << th);
    const std::array<double, 8> r = order_residuals(t, ros4_dense_weights(th), th);
    double worst4 = 0.0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      INFO("condition " << k + 1);
      if (k < 4) CHECK(std::abs(r[k]) < 1e-12);
      if (k >= 4) worst4 = std::max(worst4, std::abs(r[k]));
    }
    if (th < 1.0) CHECK(worst4 > 1e-3);
  }
  const std::array<double, 6> w1 = ros4_dense_weights(1.0);
  for (std::size_t j = 0; j < 5; ++j) CHECK(std::abs(w1[j] - (j < 4 ? t.m[j] : 0.0)) <= 1e-15);
}

TEST_CASE("ros4: the dense output's stiff limit is (1 - theta)^3", "[integrators][rodas]") {
  // y' = λy, z = hλ: R(θ, z) → r(θ) = (1−θ)³ + R(∞)·θ³ as |z| → ∞ (the derivation,
  // mmca/simulation/rosenbrock.hpp), with |R(θ, z) − r(θ)| ≈ 2.21/|z| (measured, every
  // direction); a cubic Hermite's grows like θ(1−θ)²·|z| (its slope h·f(y0) = z). On z < 0 it
  // stays in [−0.11, 1]: the fast component decays through the step, never magnified.
  const Tableau t = ros4_dense();
  const double r_inf = stability(ros4(), -1e15).real();  // the step's R(∞) ≈ −1.5e-5
  for (int k = 0; k <= 20; ++k) {
    const double th = k / 20.0;
    INFO("theta " << th);
    const std::array<double, 6> w = ros4_dense_weights(th);
    const double r = std::pow(1.0 - th, 3) + r_inf * th * th * th;
    for (const double mag : {1e4, 1e6, 1e9})
      for (const std::complex<double> dir : {std::complex<double>(-1.0, 0.0),
                                             {0.0, 1.0},
                                             std::complex<double>(-1.0, 1.0) / std::sqrt(2.0)}) {
        INFO("z = " << mag << " * (" << dir.real() << ", " << dir.imag() << ")");
        CHECK(std::abs(stability(t, mag * dir, &w) - r) * mag < 2.5);
      }
    for (double y = 1e-3; y < 1e9; y *= 1.7) {
      const std::complex<double> rz = stability(t, -y, &w);
      CHECK(std::abs(rz) <= 1.0 + 1e-12);
      CHECK(rz.real() >= -0.11);
      CHECK(std::abs(stability(t, {0.0, y}, &w)) <= 1.006);  // measured sup 1.0052
    }
    // order 3 near 0: R(θ, z) − e^(θz) = O(z⁴)
    CHECK(std::abs(stability(t, -1e-2, &w) - std::exp(-1e-2 * th)) < 1e-9);  // measured 8.1e-10
  }
}

TEST_CASE("ros4: the simulator's dense output is the tableau's R(theta z) on y' = lambda y",
          "[integrators][rodas]") {
  // One step of y' = −L·y over exactly h = 5e-5 s, traced at θ = 0.3, 0.6, 0.9. The first step
  // of a run is hinit's (one_step.cpp): from y0 = 1e-6 (under 1e-5 of atol = 1) its h0 is 1e-6
  // and it returns at most 100·h0 = 1e-4 (its second-derivative bound is larger for both L
  // here), so the stop time at h clips that step to [0, h]; then one step of 2h to the
  // horizon. The oracle is R(θ, z)·y0, z = −L·h, from the coefficient tables (stability() on
  // ros4_dense(), a code path of its own): it exposes a w off the tableau in rodas.cpp (w =
  // E⁻¹u_1 without the 1/h — h ≠ 1 —, the next step's 1/h or LU instead of the accepted
  // step's, a wrong d).
  const double h = 5e-5, y0 = 1e-6;
  for (const double lh : {-1e3, -2.0}) {
    INFO("lambda h = " << lh);
    std::ostringstream params;
    params << std::setprecision(17) << "  PARAM L : 1/s = " << -lh / h << ";\n";
    const ir::Program p = compile(one_node(params.str() + R"(  VAR y : 1;
  FLOW y' = -L * y;
  EVENT Stop WHEN y <= -1;
)",
                                           "  INIT y = 0.000001;\n  HORIZON = 0.00015 s;\n"));
    Options o = with(Method::Ros4, 1.0, 1.0);
    o.schedule.push_back({h, "Tick"});
    o.trace = true;
    o.trace_dt_s = 0.3 * h;
    Simulator sim(p, o);
    const Result r = sim.run(initial_state(p));
    REQUIRE(r.outcome == Outcome::Horizon);
    REQUIRE(r.stats.steps == 2);  // [0, h], then [h, 3h]: the first step is exactly h
    const double z = -(-lh / h) * h;
    int inside = 0;
    for (std::size_t k = 0; k < r.trace.time.size(); ++k) {
      const double th = r.trace.time[k] / h;
      if (th <= 0.0 || th >= 1.0) continue;
      ++inside;
      INFO("theta " << th);
      const std::array<double, 6> w = ros4_dense_weights(th);
      const double want = stability(ros4_dense(), z, &w).real();
      CHECK(std::abs(r.trace.x[k] / y0 - want) <= 1e-12);
    }
    REQUIRE(inside == 3);
  }
}

TEST_CASE("rodas: Robertson's kinetics match the Radau reference with the sum conserved",
          "[integrators][rodas]") {
  // Reference (Hairer & Wanner's stiff test problem; Radau IIA at rtol 1e-12): y1 = 0.715827069,
  // y2 = 9.18553476e-6, y3 = 0.284163746 at t = 40 s.
  auto c = compiler::compile_file(std::string(MMCA_SOURCE_DIR) + "/bench/sweep/robertson.mmca");
  REQUIRE(c.program);
  const ir::Program& p = *c.program;
  const Method m = GENERATE(Method::Rodas, Method::Ros4);
  INFO("method " << method_name(m));
  for (const bool analytic : {true, false}) {
    INFO((analytic ? "symbolic Jacobian" : "difference quotients"));
    Options o = with(m, 1e-8, 1e-10);
    o.analytic_jacobian = analytic;
    Simulator sim(p, o);
    const Result r = sim.run(initial_state(p));
    REQUIRE(r.outcome == Outcome::Horizon);
    CHECK(r.time_s == 40.0);
    CHECK(r.x[0] == Approx(0.715827069).epsilon(1e-6));
    // y2 ≈ 9e-6 is below atol/rtol = 1e-2: its error is bounded by atol's scale. Rodas4 stays
    // within 1e-5 relative (1e-10); the 4-stage method within 5e-5 (4.6e-10, under 5·atol).
    CHECK(r.x[1] == Approx(9.18553476e-6).epsilon(m == Method::Rodas ? 1e-5 : 5e-5));
    CHECK(r.x[2] == Approx(0.284163746).epsilon(1e-6));
    CHECK(std::abs(r.x[0] + r.x[1] + r.x[2] - 1.0) <= 1e-9);  // a linear invariant
    CHECK(r.stats.jac_evals == r.stats.steps);  // rejected tries reuse the step's Jacobian
    CHECK(r.stats.steps < 2000);
  }
}

TEST_CASE("rodas: a linear system with eigenvalues -1 and -1e4 follows its closed form",
          "[integrators][rodas]") {
  const ir::Program p = compile(linear_spec(false));
  const Method m = GENERATE(Method::Rodas, Method::Ros4);
  INFO("method " << method_name(m));
  Options o = with(m, 1e-8, 1e-10);
  o.trace = true;
  o.trace_dt_s = 0.01;  // the dense output between the steps
  Simulator sim(p, o);
  const Result r = sim.run(initial_state(p));
  REQUIRE(r.outcome == Outcome::Horizon);
  CHECK(r.x[0] == Approx(std::exp(-5.0)).epsilon(1e-6));
  CHECK(r.x[1] == Approx(y2_exact(5.0)).epsilon(1e-6));
  REQUIRE(r.trace.time.size() > 400);
  for (std::size_t k = 0; k < r.trace.time.size(); ++k) {
    const double t = r.trace.time[k];
    CHECK(std::abs(r.trace.x[2 * k] - std::exp(-t)) <= 1e-7);
    CHECK(std::abs(r.trace.x[2 * k + 1] - y2_exact(t)) <= 1e-7);
  }
  // Stability, not accuracy, limits an explicit method here (h·1e4 ≤ 3.3): Rodas4 is L-stable.
  Simulator explicit_only(p, with(Method::Dopri5, 1e-8, 1e-10));
  const Result e = explicit_only.run(initial_state(p));
  CHECK(e.x[1] == Approx(y2_exact(5.0)).epsilon(1e-6));
  CHECK(e.stats.steps > 20 * r.stats.steps);
  // auto detects it and finishes with Rodas4 (2 variables).
  Simulator automatic(p, with(Method::Auto, 1e-8, 1e-10));
  const Result a = automatic.run(initial_state(p));
  REQUIRE(a.stiff_switch_s);
  CHECK(a.x[1] == Approx(y2_exact(5.0)).epsilon(1e-6));
  CHECK(a.stats.jac_evals > 0);
  CHECK(a.stats.steps < e.stats.steps / 10);
}

namespace {

// Runs p (its event: y1 falls through 1/2 at t = ln 2) and checks the located time and the
// guard's root: the time error is the state error over |y1'| = 1/2, the root to 1e-12.
Result stop_at_ln2(const ir::Program& p, Method m, double rtol) {
  Simulator sim(p, with(m, rtol, rtol * 1e-2));
  Result r = sim.run(initial_state(p));
  REQUIRE(r.outcome == Outcome::End);
  REQUIRE(r.t_end);
  CHECK(std::abs(*r.t_end - std::log(2.0)) <= 20.0 * rtol);
  CHECK(std::abs(r.x[0] - 0.5) <= 1e-12);
  return r;
}

}  // namespace

TEST_CASE("rodas: an event is located on the dense output at its analytic time",
          "[integrators][rodas]") {
  const ir::Program p = compile(linear_spec(true));
  const Method m = GENERATE(Method::Rodas, Method::Ros4);
  INFO("method " << method_name(m));
  for (const double rtol : {1e-6, 1e-10}) {
    INFO("rtol " << rtol);
    const Result r = stop_at_ln2(p, m, rtol);
    CHECK(std::abs(r.x[1] - y2_exact(std::log(2.0))) <= 20.0 * rtol);
  }
}

TEST_CASE("rodas: an event among seven variables is located at its analytic time",
          "[integrators][rodas]") {
  // Above six variables the step runs its generic-n path (the stages in k_, no unrolling):
  // the dense output there too. y_i' = −i·K·y_i from 1 (eigenvalues −1 … −7000); `Stop` at
  // y_1 = 1/2, t = ln 2.
  std::string vars, flows, init;
  for (int i = 1; i <= 7; ++i) {
    const std::string y = "y" + std::to_string(i);
    vars += "  VAR " + y + " : 1;\n";
    flows += "  FLOW " + y + "' = -";
    flows += std::to_string(i == 1 ? 1 : 1000 * i) + " * K * " + y + ";\n";
    init += "  INIT " + y + " = 1;\n";
  }
  const ir::Program p =
      compile(one_node("  PARAM K : 1/s = 1;\n" + vars + flows + "  EVENT Stop WHEN y1 <= 0.5;\n",
                       init + "  HORIZON = 5 s;\n"));
  const Method m = GENERATE(Method::Rodas, Method::Ros4);
  INFO("method " << method_name(m));
  for (const double rtol : {1e-6, 1e-10}) {
    INFO("rtol " << rtol);
    stop_at_ln2(p, m, rtol);
  }
}

TEST_CASE("rodas: an event on the stiff component is located at its analytic time",
          "[integrators][rodas]") {
  // From y2 = 1.5 (off the slow manifold y2 ≈ A·e^(−t)) the guard y2 <= 1/2 is met on the
  // manifold at t = ln(2A) (e^(−L t) < 1e-3000 there): the dense output's stiff component.
  std::string spec = linear_spec(false);
  spec.replace(spec.find("y1 <= -1"), 8, "y2 <= 0.5");
  spec.replace(spec.find("INIT y2 = 0"), 11, "INIT y2 = 1.5");
  const ir::Program p = compile(spec);
  const double a = 1e4 / (1e4 - 1.0);
  const Method m = GENERATE(Method::Rodas, Method::Ros4);
  INFO("method " << method_name(m));
  for (const double rtol : {1e-6, 1e-8, 1e-10}) {
    INFO("rtol " << rtol);
    Simulator sim(p, with(m, rtol, rtol * 1e-2));
    const Result r = sim.run(initial_state(p));
    REQUIRE(r.outcome == Outcome::End);
    REQUIRE(r.t_end);
    // measured: |Δt| ≤ 0.3·rtol for both (the error of y1, which y2 follows on the manifold)
    CHECK(std::abs(*r.t_end - std::log(2.0 * a)) <= 5.0 * rtol);
  }
}

TEST_CASE("rodas: Robertson's y2 falls through a level at CVODE's time", "[integrators][rodas]") {
  // y2 from 2e-5 rises to 3.6e-5, then falls (quasi-steady: y2 is the stiff component, its
  // eigenvalue ≈ −3400/s there) through 1e-5 near t = 32.775 s. The reference: CVODE's BDF at
  // rtol 1e-12, atol 1e-16 (a second algorithm), 32.7750930958618 s.
  std::ifstream in(std::string(MMCA_SOURCE_DIR) + "/bench/sweep/robertson.mmca");
  std::string spec((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto swap = [&spec](const std::string& from, const std::string& to) {
    REQUIRE(spec.find(from) != std::string::npos);
    spec.replace(spec.find(from), from.size(), to);
  };
  swap("EVENT Never WHEN y3 >= 2;", "EVENT Fell WHEN y2 <= 1e-5;");
  swap("TYPE = Kinetics;", "TYPE = Kinetics;\n  TRANSITION[Fell] = End;");
  swap("INIT y2 = 0;", "INIT y2 = 2e-5;");
  const ir::Program p = compile(spec);
  Simulator bdf(p, with(Method::Bdf, 1e-12, 1e-16));
  const Result ref = bdf.run(initial_state(p));
  REQUIRE(ref.t_end);
  // (explicit differences: Approx's default relative epsilon, 1.2e-5 · 32.8 s = 3.9e-4 s, would
  // swallow every margin below)
  CHECK(std::abs(*ref.t_end - 32.7750930958618) < 1e-6);  // CVODE against itself, once
  const double t_ref = *ref.t_end;  // scipy's Radau at rtol 1e-13: 32.7750930945273 (1.3e-9)
  // Rodas4's stage-based dense output: −4.9e-6 s measured, i.e. y2 within ~1.5e-12
  // (y2' ≈ −3e-7/s).
  Simulator rodas(p, with(Method::Rodas, 1e-8, 1e-12));
  const Result r = rodas.run(initial_state(p));
  REQUIRE(r.t_end);
  CHECK(std::abs(*r.t_end - t_ref) < 1e-5);
  // ros4's stage-based extension (rodas.cpp; a cubic Hermite on y0, f(y0), y1, f(y1) was 3.3e-3 s
  // late: its end slopes h·f(y1) multiply the step's offset from the slow manifold by h·|λ|).
  // Measured: 2.1e-5 s early. What is left is the integration's, not the interpolation's: at
  // the step ends before the crossing (h ≈ 0.15 s) the integrated y2 is 1.04e-11 below the
  // solution (Radau at rtol 1e-13), 8e-5 s in time, ros4's stiff error (it is not stiffly
  // accurate); the extension stays within that offset inside the step. The bound: 2.4× the
  // measured error, under the step ends' offset.
  Simulator ros(p, with(Method::Ros4, 1e-8, 1e-12));
  const Result q = ros.run(initial_state(p));
  REQUIRE(q.t_end);
  INFO("ros4 " << std::setprecision(15) << *q.t_end - t_ref << " s, rodas " << *r.t_end - t_ref);
  CHECK(std::abs(*q.t_end - t_ref) < 5e-5);
}

TEST_CASE("rodas: Van der Pol at mu 1000 agrees with CVODE's BDF", "[integrators][rodas]") {
  for (const bool stop : {false, true}) {
    const ir::Program p = compile(van_der_pol_spec(stop));
    INFO((stop ? "the first crossing of x = 0" : "the state at t = 1200 s"));
    Simulator bdf(p, with(Method::Bdf, 1e-11, 1e-13));
    const Result ref = bdf.run(initial_state(p));
    for (const Method m : {Method::Rodas, Method::Ros4, Method::Auto}) {
      INFO("method " << method_name(m));
      Simulator sim(p, with(m, 1e-9, 1e-11));
      const Result r = sim.run(initial_state(p));
      REQUIRE(r.outcome == ref.outcome);
      if (stop) {
        REQUIRE(r.t_end);
        CHECK(*ref.t_end == Approx(807.0).epsilon(0.01));  // the asymptotic estimate
        CHECK(*r.t_end == Approx(*ref.t_end).epsilon(1e-6));
        // The root to the time tolerance 100·ε·(|t| + |h|), h ≤ t, on the steep drop (x' = v).
        CHECK(std::abs(r.x[0]) <= std::abs(r.x[1]) * 200.0 * 2.3e-16 * *r.t_end);
      } else {
        CHECK(r.x[0] == Approx(ref.x[0]).epsilon(1e-5));
        CHECK(r.x[1] == Approx(ref.x[1]).epsilon(1e-4).margin(1e-6));
      }
      if (m == Method::Auto) CHECK(r.stiff_switch_s);
    }
  }
}

TEST_CASE("rodas and dopri5: the global error falls with the order under step halving",
          "[integrators][rodas]") {
  // x' = -K x^2 from 1: x = 1/(1 + t) (nonlinear, so the Jacobian's use is tested). A stop time
  // every h (an injected event the node does not declare: recorded as ignored, the integrator
  // restarts there) with loose tolerances makes every step exactly h; the error at t = 1 then
  // falls as h^p: by 2^4 = 16 per halving for Rodas4 (13, 16.5, 16.8, 16.6 from h = 1/4 on),
  // 2^5 = 32 for Dormand–Prince.
  const ir::Program p = compile(one_node(R"(  PARAM K : 1/s = 1;
  VAR x : 1;
  FLOW x' = -K * x * x;
  EVENT Stop WHEN x <= -1;
)",
                                         "  INIT x = 1;\n  HORIZON = 1 s;\n"));
  const auto errors = [&](Method m) {
    std::vector<double> err;
    for (const int steps : {8, 16, 32, 64}) {
      Options o = with(m, 1.0, 1.0);
      for (int k = 1; k < steps; ++k)
        o.schedule.push_back({k / static_cast<double>(steps), "Tick"});
      Simulator sim(p, o);
      const Result r = sim.run(initial_state(p));
      REQUIRE(r.outcome == Outcome::Horizon);
      REQUIRE(r.stats.steps == steps);  // one step per interval: fixed steps
      err.push_back(std::abs(r.x[0] - 0.5));
    }
    return err;
  };
  const std::vector<double> rodas = errors(Method::Rodas);  // 1.5e-7 at h = 1/8
  for (std::size_t k = 0; k + 1 < rodas.size(); ++k)
    CHECK(rodas[k] / rodas[k + 1] == Approx(16.0).epsilon(0.15));
  // The 4-stage L-stable method: order 4 as well.
  const std::vector<double> ros4 = errors(Method::Ros4);
  for (std::size_t k = 0; k + 1 < ros4.size(); ++k) {
    INFO("ros4 halving " << k << ": " << ros4[k] << " / " << ros4[k + 1]);
    CHECK(ros4[k] / ros4[k + 1] == Approx(16.0).epsilon(0.15));
  }
  // Dormand–Prince: 93, 65, 50, 42 from h = 1/4 on (the h^6 term still counts): at least h^5.
  const std::vector<double> rk = errors(Method::Dopri5);
  CHECK(rk[2] / rk[3] > 0.9 * 32.0);
  CHECK(rk[2] / rk[3] < 2.0 * 32.0);
}

TEST_CASE("ros4: the dense output converges with order 3 inside the steps",
          "[integrators][rodas]") {
  // x' = −K x² from 1 (x = 1/(1 + t), nonlinear) and y' = −L y from 1 (y = e^(−2t)), fixed
  // steps h as in the test above, but with the stop times at (k + s)·h: the trace points j·h
  // then all lie at θ = 1 − s inside a step. The error there is the step ends' global error
  // (order 4) plus the extension's local error (order 3: h⁴), so it falls by 2^4 = 16 per
  // halving; an order-2 extension (the four stages alone can give no more) by 8. What this can
  // tell apart: the extension's order 3 from order 2 (a missing 1/h in w or a wrong LU break the
  // order conditions). What it cannot: a cubic Hermite on y0, f0, y1, f1, the code this replaced,
  // is locally O(h⁴) on these non-stiff problems too and would pass; the regression test against
  // the Hermite is the Robertson event bound (5e-5 s; Hermite 3.3e-3 s) above. Measured
  // from h = 1/16: 12.0, 13.8, 14.8, 15.4 (x, θ = ½), 13.3 … 15.6 (x, θ = 0.7), 13.4 … 15.6 (y);
  // x is 3.2e-7 off at h = 1/16, θ = ½ (a Hermite interpolant: 8.5e-7; on y 1.4e-5 against
  // Hermite's 2.3e-6, docs/simulation.md, ros4).
  const ir::Program p = compile(one_node(R"(  PARAM K : 1/s = 1;
  PARAM L : 1/s = 2;
  VAR x : 1;
  VAR y : 1;
  FLOW x' = -K * x * x;
  FLOW y' = -L * y;
  EVENT Stop WHEN x <= -1;
)",
                                         "  INIT x = 1;\n  INIT y = 1;\n  HORIZON = 1 s;\n"));
  for (const double s : {0.5, 0.3}) {
    INFO("theta " << 1.0 - s);
    std::array<std::vector<double>, 2> err;
    for (const int steps : {16, 32, 64, 128, 256}) {
      const double h = 1.0 / steps;
      Options o = with(Method::Ros4, 1.0, 1.0);
      for (int k = 0; k < steps; ++k) o.schedule.push_back({(k + s) * h, "Tick"});
      o.trace = true;
      o.trace_dt_s = h;
      Simulator sim(p, o);
      const Result r = sim.run(initial_state(p));
      REQUIRE(r.outcome == Outcome::Horizon);
      REQUIRE(r.stats.steps == steps + 1);  // s·h, then h, …, then (1 − s)·h
      std::array<double, 2> worst{};
      int points = 0;
      for (std::size_t k = 0; k < r.trace.time.size(); ++k) {
        const double t = r.trace.time[k], j = std::round(t / h);
        if (std::abs(t - j * h) > 1e-12 || j < 1 || j >= steps) continue;  // a step's end
        ++points;
        worst[0] = std::max(worst[0], std::abs(r.trace.x[2 * k] - 1.0 / (1.0 + t)));
        worst[1] = std::max(worst[1], std::abs(r.trace.x[2 * k + 1] - std::exp(-2.0 * t)));
      }
      REQUIRE(points == steps - 1);
      err[0].push_back(worst[0]);
      err[1].push_back(worst[1]);
    }
    for (std::size_t v = 0; v < 2; ++v)
      for (std::size_t k = 0; k + 1 < err[v].size(); ++k) {
        INFO((v == 0 ? "x' = -x^2" : "y' = -2y")
             << ", halving " << k << ": " << err[v][k] << " / " << err[v][k + 1]);
        if (k == 0) CHECK(err[v][k] / err[v][k + 1] > 11.0);  // a stage-only (order-2) extension: 8
        if (k > 0) CHECK(err[v][k] / err[v][k + 1] == Approx(16.0).epsilon(0.15));
      }
  }
}

TEST_CASE("rodas: an infinite slope at the start falls back to difference quotients",
          "[integrators][rodas]") {
  // x' = 1 - sqrt(x) from 0: ∂f/∂x = -1/(2 sqrt(x)) is -inf at the start. Separating the
  // variables, t = -2 sqrt(x) - 2 ln(1 - sqrt(x)); x = 1/4 at t = 2 ln 2 - 1.
  const ir::Program p = compile(one_node(R"(  PARAM R : 1/s = 1;
  VAR x : 1;
  FLOW x' = R * (1 - sqrt(x));
  EVENT Stop WHEN x >= 0.25;
)",
                                         "  INIT x = 0;\n  HORIZON = 2 s;\n"));
  Simulator sim(p, with(Method::Rodas, 1e-10, 1e-12));
  const Result r = sim.run(initial_state(p));
  INFO(r.message);
  REQUIRE(r.outcome == Outcome::End);
  CHECK(std::abs(*r.t_end - (2.0 * std::log(2.0) - 1.0)) <= 1e-8);
}
