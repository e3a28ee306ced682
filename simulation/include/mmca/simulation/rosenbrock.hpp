// The coefficients of the two Rosenbrock methods of simulation/src/rodas.cpp, in the
// transformed form of Hairer & Wanner (Solving ODEs II, 2nd ed., §IV.7, (7.25)-(7.27)): with
// E = I/(γh) − J, the stages are E·u_i = f(y0 + Σ_{j<i} a_ij u_j) + Σ_{j<i} c_ij u_j / h,
// y1 = y0 + Σ m_i u_i, and the error estimate is Σ e_i u_i (y1 minus the embedded solution).
// In the original form (k_i = h f(y0 + Σ α_ij k_j) + h J Σ γ_ij k_j, y1 = y0 + Σ b_i k_i):
// Γ = (diag(1/γ) − C)⁻¹, α = A·Γ, b = m·Γ (tests/simulation/test_rodas.cpp checks the order
// conditions of HNW II, Table IV.7.1 on that form).
// Here so that the tests read the very numbers the integrator uses.
#pragma once

namespace mmca::simulation::rosenbrock {

/// Rodas4 (HNW II §IV.7; Hairer's rodas.f, subroutine RODCOE, METH = 1): 6 stages, order 4,
/// embedded order 3, stiffly accurate (m = row 6 of A with m_6 = 1; e = (0,…,0,1)), L-stable;
/// d2*, d3*: its continuous extension of order 3.
struct Rodas4 {
  static constexpr double gamma = 0.25;
  static constexpr double a21 = 0.1544000000000000e+01;
  static constexpr double a31 = 0.9466785280815826e+00, a32 = 0.2557011698983284e+00;
  static constexpr double a41 = 0.3314825187068521e+01, a42 = 0.2896124015972201e+01,
                          a43 = 0.9986419139977817e+00;
  static constexpr double a51 = 0.1221224509226641e+01, a52 = 0.6019134481288629e+01,
                          a53 = 0.1253708332932087e+02, a54 = -0.6878860361058950e+00;
  static constexpr double c21 = -0.5668800000000000e+01;
  static constexpr double c31 = -0.2430093356833875e+01, c32 = -0.2063599157091915e+00;
  static constexpr double c41 = -0.1073529058151375e+00, c42 = -0.9594562251023355e+01,
                          c43 = -0.2047028614809616e+02;
  static constexpr double c51 = 0.7496443313967647e+01, c52 = -0.1024680431464352e+02,
                          c53 = -0.3399990352819905e+02, c54 = 0.1170890893206160e+02;
  static constexpr double c61 = 0.8083246795921522e+01, c62 = -0.7981132988064893e+01,
                          c63 = -0.3152159432874371e+02, c64 = 0.1631930543123136e+02,
                          c65 = -0.6058818238834054e+01;
  static constexpr double d21 = 0.1012623508344586e+02, d22 = -0.7487995877610167e+01,
                          d23 = -0.3480091861555747e+02, d24 = -0.7992771707568823e+01,
                          d25 = 0.1025137723295662e+01;
  static constexpr double d31 = -0.6762803392801253e+00, d32 = 0.6087714651680015e+01,
                          d33 = 0.1643084320892478e+02, d34 = 0.2476722511418386e+02,
                          d35 = -0.6594389125716872e+01;
};

/// The L-stable 4-stage method of order 4 with an embedded method of order 3 of Hairer &
/// Wanner (HNW II §IV.7, the "L-stable" entry of its table of 4th-order Rosenbrock methods,
/// γ = 0.57282; Hairer's ros4.f, subroutine LSTAB, selected by IWORK(2) = 6;
/// METH = 5 is van Veldhuizen's D-stable method). Its
/// 4th stage takes its argument from the 3rd (a_4j = a_3j, a_43 = 0): three right-hand sides a
/// step (one of them with the Jacobian) instead of Rodas4's six.
///
/// Its continuous extension (none is published; derived here, docs/simulation.md, ros4):
/// y(θ) = (1−θ)·y0 + θ·(y1 + (1−θ)·(c3 + θ·c4)), c3 = Σ d2j u_j + d2w·w,
/// c4 = Σ d3j u_j + d3w·w, with w = (hE)⁻¹ u_1 an auxiliary stage: a 5th stage built like the
/// 4th (the 3rd stage's flow, a_5j = a_3j; c_5j = c_4j + δ_1j, so u_5 = u_4 + w), one
/// substitution with the step's LU and no right-hand side. The derivation, in the original
/// form (β_ij = α_ij + γ_ij with β_ii = γ, β_i = Σ_j β_ij, B = (β_ij)): the four stages cannot
/// give order 3 for θ ∉ {0, ½, 1}: the rows 𝟙, β, α², Bβ of the conditions Σb_i(θ) = θ,
/// Σb_i(θ)β_i = θ²/2, Σb_i(θ)α_i² = θ³/3, Σb_i(θ)(Bβ)_i = θ³/6 are dependent for these
/// coefficients (singular values 2.6, 2.1, 0.47, 2.8e-16; not for every method with a_4j = a_3j)
/// with a left null vector v, vᵀ(θ, θ²/2, θ³/3, θ³/6) ∝ θ(1−θ)(1−2θ) ≠ 0. With the 5th stage the
/// four conditions hold for every θ, and the one freedom left fixes the stiff limit:
/// R(θ, z) = 1 + z b(θ)ᵀ(I − zB)⁻¹𝟙 → r(θ) = (1−θ)³ + R(∞)·θ³ as z → −∞ (R(∞) ≈ −1.5e-5, the
/// step's), which is monotone in θ: in the stiff limit a fast component off its slow manifold
/// decays through the step instead of being magnified by h·|λ| as by a Hermite interpolant. For
/// finite z < 0, |R(θ, z)| ≤ 1 but R is not monotone in θ nor ≥ 0: its minimum, −0.102 at θ = 1,
/// z ≈ −8.4, is the step's own R(z), which every extension inherits at θ = 1.
/// b(θ) = θ·b + θ(1−θ)(d1 + θ·d2) is cubic and equals b at θ = 1 by construction; the d are the
/// exact solution of the five conditions (sympy, from the decimals below), rounded.
struct Ros4 {
  static constexpr double gamma = 0.57282;
  static constexpr double a21 = 0.2000000000000000e+01;
  static constexpr double a31 = 0.1867943637803922e+01, a32 = 0.2344449711399156e+00;
  static constexpr double c21 = -0.7137615036412310e+01;
  static constexpr double c31 = 0.2580708087951457e+01, c32 = 0.6515950076447975e+00;
  static constexpr double c41 = -0.2137148994382534e+01, c42 = -0.3214669691237626e+00,
                          c43 = -0.6949742501781779e+00;
  static constexpr double m1 = 0.2255570073418735e+01, m2 = 0.2870493262186792e+00,
                          m3 = 0.4353179431840180e+00, m4 = 0.1093502252409163e+01;
  static constexpr double e1 = -0.2815431932141155e+00, e2 = -0.7276199124938920e-01,
                          e3 = -0.1082196201495311e+00, e4 = -0.1093502252409163e+01;
  // the dense output: c3's and c4's weights of u_1..u_4 and of w = (hE)⁻¹ u_1
  static constexpr double d21 = 4.2136583163258987, d22 = 9.7087866713222581e-1,
                          d23 = -1.3725746937978777, d24 = 3.3343702054774528,
                          d2w = 2.1209530965050683;
  static constexpr double d31 = -1.3190795956006273, d32 = -9.1774619420749842e-1,
                          d33 = 7.2084213815939878e-1, d34 = 2.2419819394151907e-1,
                          d3w = -4.2419061930101479;
};

}  // namespace mmca::simulation::rosenbrock
