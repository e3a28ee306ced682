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
/// γ = 0.57282; Hairer's ros4.f, subroutine LSTAB, METH = 5). Its
/// 4th stage takes its argument from the 3rd (a_4j = a_3j, a_43 = 0): three right-hand sides a
/// step (one of them with the Jacobian) instead of Rodas4's six. No continuous extension is
/// published: rodas.cpp interpolates by cubic Hermite on y0, f(y0), y1, f(y1).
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
};

}  // namespace mmca::simulation::rosenbrock
