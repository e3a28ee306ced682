// Published numbers for Corke's p560 (Robotics Toolbox for MATLAB, mdl_puma560.m, standard DH,
// d1 = 0) and the named configurations of that model.
#include <catch2/catch.hpp>
#include <numbers>

#include "mmca/robots/robots.hpp"
#include "reference_models.hpp"

using namespace mmca::robots;
using Catch::Matchers::WithinAbs;

namespace {
constexpr double kPi = std::numbers::pi;
}

TEST_CASE("p560 DH parameters, limits and dynamics are the toolbox's", "[robots][published]") {
  const ArmModel m = make_puma560();
  const double d[] = {0, 0, 0.15005, 0.4318, 0, 0};
  const double a[] = {0, 0.4318, 0.0203, 0, 0, 0};
  const double alpha[] = {kPi / 2, 0, -kPi / 2, kPi / 2, -kPi / 2, 0};
  const double mass[] = {0, 17.4, 4.8, 0.82, 0.34, 0.09};
  const double lo_deg[] = {-160, -45, -225, -110, -100, -266};
  const double hi_deg[] = {160, 225, 45, 170, 100, 266};
  const double jm[] = {200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6};
  const double gear[] = {-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686};
  for (int i = 0; i < 6; ++i) {
    CHECK(m.link(i).dh.d_m == d[i]);
    CHECK(m.link(i).dh.a_m == a[i]);
    CHECK(m.link(i).dh.alpha_rad == alpha[i]);
    CHECK(m.link(i).dh.offset_rad == 0);
    CHECK(m.link(i).inertia.mass_kg == mass[i]);
    CHECK_THAT(m.link(i).limit.lower_rad, WithinAbs(lo_deg[i] * kPi / 180, 1e-15));
    CHECK_THAT(m.link(i).limit.upper_rad, WithinAbs(hi_deg[i] * kPi / 180, 1e-15));
    CHECK(m.link(i).drive.motor_inertia_kgm2 == jm[i]);
    CHECK(m.link(i).drive.gear_ratio == gear[i]);
    CHECK_THAT(m.reflected_motor_inertia(i), WithinAbs(gear[i] * gear[i] * jm[i], 1e-15));
  }
  // The centres of mass (m) and principal inertias (kg m^2) are the toolbox's literals, carried
  // unchanged like d, a and the masses above: equal, not approximately equal.
  CHECK(m.link(1).inertia.com_m == Vector3(-0.3638, 0.006, 0.2275));
  CHECK(m.link(2).inertia.com_m == Vector3(-0.0203, -0.0141, 0.070));
  CHECK(m.link(1).inertia.inertia_kgm2.diagonal() == Vector3(0.13, 0.524, 0.539));
  CHECK(m.link(0).drive.coulomb_pos_Nm == 0.395);
  CHECK(m.link(0).drive.coulomb_neg_Nm == -0.435);
  CHECK(m.gravity() == Vector3(0, 0, -9.81));
}

TEST_CASE("named configurations", "[robots][published]") {
  Vector6 q;
  REQUIRE(puma560::named_configuration("qn", q));
  CHECK(q == (Vector6() << 0, kPi / 4, kPi, 0, kPi / 4, 0).finished());
  REQUIRE(puma560::named_configuration("qr", q));
  CHECK(q == (Vector6() << 0, kPi / 2, -kPi / 2, 0, 0, 0).finished());
  REQUIRE(puma560::named_configuration("qs", q));
  CHECK(q == (Vector6() << 0, 0, -kPi / 2, 0, 0, 0).finished());
  REQUIRE(puma560::named_configuration("qz", q));
  CHECK(q == Vector6::Zero());
  CHECK_FALSE(puma560::named_configuration("qx", q));
}

TEST_CASE("flange at qz and qn (published)", "[robots][published]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  const Matrix4 tz = fk(m, d, puma560::qz());
  CHECK_THAT(tz(0, 3), WithinAbs(0.4521, 1e-12));
  CHECK_THAT(tz(1, 3), WithinAbs(-0.15005, 1e-12));
  CHECK_THAT(tz(2, 3), WithinAbs(0.4318, 1e-12));
  CHECK((tz.topLeftCorner<3, 3>() - Matrix3::Identity()).cwiseAbs().maxCoeff() < 1e-12);

  const Matrix4 tn = fk(m, d, puma560::qn());
  // Published to the digits given: (0.5963, -0.15005, -0.01435).
  CHECK_THAT(tn(0, 3), WithinAbs(0.5963, 5e-5));
  CHECK_THAT(tn(1, 3), WithinAbs(-0.15005, 1e-12));
  CHECK_THAT(tn(2, 3), WithinAbs(-0.01435, 5e-6));
  Matrix3 r;
  r << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  CHECK((tn.topLeftCorner<3, 3>() - r).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("gravity load at qn (published)", "[robots][published]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  const Vector6 g = gravity_torque(m, d, puma560::qn());
  const double expected[] = {0, 31.6399, 6.0351, 0, 0.0283, 0};
  for (int i = 0; i < 6; ++i) CHECK_THAT(g(i), WithinAbs(expected[i], 5e-5));
}

TEST_CASE("inertia matrix at qn matches the toolbox's printout", "[robots][published]") {
  // p560.inertia(qn) as printed (4 decimals) in P. Corke, Robotics, Vision and Control (2011),
  // section 9.2.2.
  const ArmModel m = make_puma560();
  ArmData d(m);
  const Matrix6 mq = inertia(m, d, puma560::qn());
  Matrix6 printed;
  printed << 3.6594, -0.4044, 0.1006, -0.0025, 0.0000, -0.0000,  //
      -0.4044, 4.4137, 0.3509, 0.0000, 0.0024, 0.0000,           //
      0.1006, 0.3509, 0.9378, 0.0000, 0.0015, 0.0000,            //
      -0.0025, 0.0000, 0.0000, 0.1925, 0.0000, 0.0000,           //
      0.0000, 0.0024, 0.0015, 0.0000, 0.1713, 0.0000,            //
      -0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941;
  CHECK((mq - printed).cwiseAbs().maxCoeff() < 5e-5 + 1e-9);
}

TEST_CASE("left-arm IK solution for the qn pose matches the toolbox's", "[robots][published]") {
  // p560.ikine6s(p560.fkine(qn)) with the default 'lun' configuration, as printed in Robotics,
  // Vision and Control (2011), section 7.3.1: (2.6486, -3.9270, 0.0940, 2.5326, 0.9743, 0.3734).
  // Joint 2's -3.9270 is the same angle as our 2.3562 = -3.9270 + 2 pi, inside its range
  // [-45, 225] deg.
  const ArmModel m = make_puma560();
  ArmData d(m);
  IkSolutions sols;
  ik(m, fk(m, d, puma560::qn()), sols);
  REQUIRE(sols.status == IkStatus::kOk);
  const IkSolution& lun = sols.solutions[0];
  REQUIRE(lun.branch.name() == "left-up-noflip");
  const double printed[] = {2.6486, -3.9270, 0.0940, 2.5326, 0.9743, 0.3734};
  for (int i = 0; i < 6; ++i) {
    const double diff = std::remainder(lun.q(i) - printed[i], 2 * kPi);
    CHECK_THAT(diff, WithinAbs(0.0, 5e-5));
  }
  // And 'run' returns qn itself.
  const IkSolution& run = sols.solutions[4];
  REQUIRE(run.branch.name() == "right-up-noflip");
  for (int i = 0; i < 6; ++i) {
    CHECK_THAT(std::remainder(run.q(i) - puma560::qn()(i), 2 * kPi), WithinAbs(0.0, 1e-12));
  }
}
