// The CVODE-integrated arm against conservation laws: with no torque and no friction the total
// energy T + V (kinetic from M(q), potential from the links' centres of mass) is constant.
#include <catch2/catch.hpp>

#include <cmath>

#include "mmca/robots/arm_model.hpp"
#include "mmca/sim/arm_plant.hpp"

using namespace mmca;
using namespace mmca::sim;

TEST_CASE("arm plant: unforced, frictionless swing under gravity conserves energy", "[plant]") {
  const robots::ArmModel model = robots::make_puma560();
  ArmPlantOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  ArmPlant plant(model, o);
  Vector6 q0;
  q0 << 0.2, 0.9, -3.0, 0.4, -0.7, 0.3;
  Vector6 qd0;
  qd0 << 0.5, -0.3, 0.4, 1.0, -0.8, 2.0;
  plant.reset(0.0, q0, qd0);
  plant.set_torque(Vector6::Zero());
  const double e0 = plant.kinetic_energy() + plant.potential_energy();
  double max_rel = 0.0;
  for (int k = 1; k <= 150; ++k) {
    plant.advance_to(0.01 * k);
    const double e = plant.kinetic_energy() + plant.potential_energy();
    max_rel = std::max(max_rel, std::abs(e - e0) / std::abs(e0));
  }
  // The arm fell: a large exchange between potential and kinetic energy took place...
  CHECK((plant.q() - q0).norm() > 0.5);
  // ...and the sum stayed put to the integrator's tolerance.
  CHECK(max_rel < 1e-6);
}

TEST_CASE("arm plant: without gravity the kinetic energy is conserved", "[plant]") {
  const robots::ArmModel model = robots::make_puma560().with_gravity(robots::Vector3::Zero());
  ArmPlantOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  ArmPlant plant(model, o);
  Vector6 q0;
  q0 << 0.0, 0.5, -2.5, 0.0, 0.5, 0.0;
  Vector6 qd0;
  qd0 << 1.0, 0.5, -0.5, 2.0, 1.0, -1.0;
  plant.reset(0.0, q0, qd0);
  const double t0 = plant.kinetic_energy();
  CHECK_THAT(plant.potential_energy(), Catch::Matchers::WithinAbs(0.0, 1e-12));
  plant.advance_to(1.0);
  CHECK(plant.kinetic_energy() == Approx(t0).epsilon(1e-7));
  CHECK((plant.q() - q0).norm() > 0.5);
}

TEST_CASE("arm plant: a held torque does the work it should (power balance)", "[plant]") {
  // dE/dt = qd . tau: with a constant torque, E(t) - E(0) = integral of qd . tau, approximated by
  // the trapezoidal rule over fine steps.
  const robots::ArmModel model = robots::make_puma560();
  ArmPlantOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  ArmPlant plant(model, o);
  Vector6 q0;
  q0 << 0.0, 0.9, -3.3, 0.0, -0.7, 0.0;
  plant.reset(0.0, q0, Vector6::Zero());
  Vector6 tau;
  tau << 5.0, -10.0, 4.0, 0.5, -0.3, 0.2;
  plant.set_torque(tau);
  const double e0 = plant.kinetic_energy() + plant.potential_energy();
  double work = 0.0;
  double p_prev = plant.qd().dot(tau);
  for (int k = 1; k <= 2000; ++k) {
    plant.advance_to(0.0005 * k);
    const double p = plant.qd().dot(tau);
    work += 0.5 * (p + p_prev) * 0.0005;
    p_prev = p;
  }
  const double e1 = plant.kinetic_energy() + plant.potential_energy();
  CHECK(std::abs(work) > 1.0);
  CHECK(e1 - e0 == Approx(work).epsilon(1e-4));
}
