// The Puma 560 of Peter Corke's Robotics Toolbox for MATLAB, models/mdl_puma560.m ("p560",
// standard DH, "viscous friction; params of 8/95"), which takes its numbers from
//   [CA94] P. Corke and B. Armstrong-Helouvry, "A search for consensus among model parameters
//          reported for the PUMA 560 robot", Proc. IEEE ICRA 1994, pp. 1608-1613;
//   [AKB86] B. Armstrong, O. Khatib and J. Burdick, "The explicit dynamic model and inertial
//          parameters of the PUMA 560 arm", Proc. IEEE ICRA 1986, pp. 510-518;
//   [WC91] L.-C. T. Wang and C. C. Chen, "A combined optimization method for solving the inverse
//          kinematics problem of mechanical manipulators", IEEE Trans. RA 7(4), 1991 (joint
//          limits).
// The toolbox's values are kept digit for digit (its d3 = 0.15005 m is its 2/8/95 update "closer
// to data from Lee, AKB86 and Tarn"); no pedestal, so d1 = 0 as in p560. Link 1's mass is 0 as in
// the toolbox (Armstrong found no value; only its Izz about the joint axis matters). Inertias are
// about the centre of mass in link frame i, diagonal (the toolbox gives no products of inertia).
#include <numbers>

#include "internal.hpp"
#include "mmca/robots/arm_model.hpp"

namespace mmca::robots {

namespace {

using detail::kPi;
constexpr double kDeg = kPi / 180.0;

ArmLink link(double d, double a, double alpha, double mass, const Vector3& com,
             const Vector3& principal, double jm, double g, double b, double tc_pos, double tc_neg,
             double lo_deg, double hi_deg) {
  ArmLink l;
  l.dh = DhLink{a, alpha, d, 0.0};
  l.inertia.mass_kg = mass;
  l.inertia.com_m = com;
  l.inertia.inertia_kgm2 = principal.asDiagonal();
  l.drive = Drive{jm, g, b, tc_pos, tc_neg};
  l.limit = JointLimit{lo_deg * kDeg, hi_deg * kDeg};
  return l;
}

}  // namespace

ArmModel make_puma560() {
  // Columns: DH d, a, alpha [toolbox / CA94 standard DH]; mass kg [AKB86 via CA94]; centre of mass
  // r in frame i, m [CA94, 8/95 COG fixes]; principal inertias Ixx Iyy Izz about the COM, kg m^2
  // [AKB86 via CA94]; motor inertia Jm kg m^2, gear ratio G, viscous B N m s/rad and Coulomb
  // Tc+/Tc- N m at the motor [CA94]; joint limits deg [WC91].
  const std::array<ArmLink, kArmDof> links = {
      link(0.0, 0.0, kPi / 2, 0.0, {0, 0, 0}, {0, 0.35, 0}, 200e-6, -62.6111, 1.48e-3, 0.395,
           -0.435, -160, 160),
      link(0.0, 0.4318, 0.0, 17.4, {-0.3638, 0.006, 0.2275}, {0.13, 0.524, 0.539}, 200e-6, 107.815,
           0.817e-3, 0.126, -0.071, -45, 225),
      link(0.15005, 0.0203, -kPi / 2, 4.8, {-0.0203, -0.0141, 0.070}, {0.066, 0.086, 0.0125},
           200e-6, -53.7063, 1.38e-3, 0.132, -0.105, -225, 45),
      link(0.4318, 0.0, kPi / 2, 0.82, {0, 0.019, 0}, {1.8e-3, 1.3e-3, 1.8e-3}, 33e-6, 76.0364,
           71.2e-6, 11.2e-3, -16.9e-3, -110, 170),
      link(0.0, 0.0, -kPi / 2, 0.34, {0, 0, 0}, {0.3e-3, 0.4e-3, 0.3e-3}, 33e-6, 71.923, 82.6e-6,
           9.26e-3, -14.5e-3, -100, 100),
      link(0.0, 0.0, 0.0, 0.09, {0, 0, 0.032}, {0.15e-3, 0.15e-3, 0.04e-3}, 33e-6, 76.686, 36.7e-6,
           3.96e-3, -10.5e-3, -266, 266),
  };
  // Gravity as the toolbox's default: 9.81 m/s^2 along -z of the world.
  return ArmModel("puma560", links, Vector3(0, 0, -9.81));
}

namespace puma560 {

// The named configurations of mdl_puma560.m.
Vector6 qz() {
  return Vector6::Zero();
}
Vector6 qr() {
  return (Vector6() << 0, kPi / 2, -kPi / 2, 0, 0, 0).finished();
}
Vector6 qs() {
  return (Vector6() << 0, 0, -kPi / 2, 0, 0, 0).finished();
}
Vector6 qn() {
  return (Vector6() << 0, kPi / 4, kPi, 0, kPi / 4, 0).finished();
}

bool named_configuration(const std::string& name, Vector6& q) {
  if (name == "qz")
    q = qz();
  else if (name == "qr")
    q = qr();
  else if (name == "qs")
    q = qs();
  else if (name == "qn")
    q = qn();
  else
    return false;
  return true;
}

}  // namespace puma560

}  // namespace mmca::robots
