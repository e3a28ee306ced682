// Dynamics against an independent Lagrangian formulation (reference_models.hpp: M from link
// Jacobians, Coriolis from the Christoffel symbols of M by finite differences, gravity from the
// gradient of the potential energy), against the energy balance along a simulated motion, and
// forward against inverse dynamics.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <functional>
#include <random>

#include "mmca/robots/robots.hpp"
#include "reference_models.hpp"

using namespace mmca::robots;
using namespace mmca::robots::testing;

TEST_CASE("M is symmetric positive definite and equals the Lagrangian M", "[robots][dynamics]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 300; ++trial) {
    const Vector6 q = random_vector(rng, 3.5);
    const Matrix6 mq = inertia(m, d, q);
    CHECK((mq - mq.transpose()).cwiseAbs().maxCoeff() == 0.0);
    const Eigen::SelfAdjointEigenSolver<Matrix6> eig(mq);
    CHECK(eig.eigenvalues().minCoeff() > 0.0);
    CHECK((mq - lagrangian_inertia(m, q)).cwiseAbs().maxCoeff() < 1e-9);
    // The motor inertia G^2 Jm is on the diagonal: removing it leaves the link-only M.
    const ArmModel no_motor = [&] {
      auto links = m.links();
      for (auto& l : links) l.drive.motor_inertia_kgm2 = 0;
      return ArmModel("no-motor", links);
    }();
    ArmData d2(no_motor);
    const Matrix6 diff = mq - inertia(no_motor, d2, q);
    for (int i = 0; i < 6; ++i) {
      CHECK_THAT(diff(i, i), Catch::Matchers::WithinAbs(m.reflected_motor_inertia(i), 1e-12));
    }
    CHECK((diff - Matrix6(diff.diagonal().asDiagonal())).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("RNE equals the Lagrangian form M qdd + C qd + g", "[robots][dynamics]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  std::mt19937_64 rng(22);
  for (int trial = 0; trial < 60; ++trial) {
    const Vector6 q = random_vector(rng, 3.5);
    const Vector6 qd = random_vector(rng, 2.0);
    const Vector6 qdd = random_vector(rng, 3.0);
    const Vector6 g_ref = lagrangian_gravity(m, q);
    const Vector6 c_ref = lagrangian_coriolis(m, q, qd);
    const Vector6 tau_ref = lagrangian_inertia(m, q) * qdd + c_ref + g_ref;
    CHECK((gravity_torque(m, d, q) - g_ref).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((coriolis(m, d, q, qd) - c_ref).cwiseAbs().maxCoeff() < 1e-6);
    CHECK((rne(m, d, q, qd, qdd) - tau_ref).cwiseAbs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("gravity follows the base transform", "[robots][dynamics]") {
  // A base turned upside down sees gravity along +z of its own frame.
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 20; ++trial) {
    const ArmModel m = make_puma560().with_base(random_transform(rng, 1.0));
    ArmData d(m);
    const Vector6 q = random_vector(rng, 3.0);
    CHECK((gravity_torque(m, d, q) - lagrangian_gravity(m, q)).cwiseAbs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("forward dynamics inverts RNE", "[robots][dynamics]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  std::mt19937_64 rng(24);
  for (const bool friction : {false, true}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Vector6 q = random_vector(rng, 3.0);
      const Vector6 qd = random_vector(rng, 2.0);
      const Vector6 tau = random_vector(rng, 20.0);
      DynamicsOptions opt;
      opt.friction = friction;
      const Vector6 qdd = forward_dynamics(m, d, q, qd, tau, opt);
      CHECK((rne(m, d, q, qd, qdd, opt) - tau).cwiseAbs().maxCoeff() < 1e-9);
    }
  }
}

TEST_CASE("friction is the toolbox's, only on request", "[robots][dynamics]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  const Vector6 q = puma560::qn();
  Vector6 qd;
  qd << 1.0, -0.5, 0.0, 2.0, -1.0, 0.3;
  const Vector6 qdd = Vector6::Zero();
  DynamicsOptions with;
  with.friction = true;
  const Vector6 plain = rne(m, d, q, qd, qdd);
  const Vector6 extra = rne(m, d, q, qd, qdd, with) - plain;
  // Joint 1 at +1 rad/s: G^2 B qd + |G| Tc+ with G = -62.6111, B = 1.48e-3, Tc+ = 0.395.
  CHECK_THAT(extra(0),
             Catch::Matchers::WithinAbs(62.6111 * 62.6111 * 1.48e-3 + 62.6111 * 0.395, 1e-9));
  // Joint 2 at -0.5 rad/s: G^2 B qd + |G| Tc- with G = 107.815, B = 0.817e-3, Tc- = -0.071.
  CHECK_THAT(extra(1), Catch::Matchers::WithinAbs(
                           107.815 * 107.815 * 0.817e-3 * -0.5 + 107.815 * -0.071, 1e-9));
  CHECK(extra(2) == 0.0);  // at rest: no Coulomb term
  CHECK((extra - friction_torque(m, qd)).cwiseAbs().maxCoeff() < 1e-12);
}

namespace {

struct State {
  Vector6 q, qd;
};

// One classical RK4 step of qdd = forward_dynamics(q, qd, tau(t, q)).
State rk4_step(const ArmModel& m, ArmData& d, const State& s, double t, double dt,
               const std::function<Vector6(double, const Vector6&)>& tau) {
  auto acc = [&](double tt, const Vector6& q, const Vector6& qd) -> Vector6 {
    return forward_dynamics(m, d, q, qd, tau(tt, q));
  };
  const Vector6 k1q = s.qd;
  const Vector6 k1v = acc(t, s.q, s.qd);
  const Vector6 k2q = s.qd + 0.5 * dt * k1v;
  const Vector6 k2v = acc(t + 0.5 * dt, s.q + 0.5 * dt * k1q, k2q);
  const Vector6 k3q = s.qd + 0.5 * dt * k2v;
  const Vector6 k3v = acc(t + 0.5 * dt, s.q + 0.5 * dt * k2q, k3q);
  const Vector6 k4q = s.qd + dt * k3v;
  const Vector6 k4v = acc(t + dt, s.q + dt * k3q, k4q);
  return State{s.q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q),
               s.qd + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)};
}

}  // namespace

TEST_CASE("energy balance d/dt(1/2 qd' M qd) = qd' (tau - g) along a simulated motion",
          "[robots][dynamics]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  ArmData work(m);
  // Gravity compensation plus a smooth excitation of every joint.
  const auto tau = [&](double t, const Vector6& q) -> Vector6 {
    Vector6 u;
    for (int i = 0; i < 6; ++i) u(i) = (i < 3 ? 8.0 : 0.4) * std::sin((1.0 + 0.7 * i) * t + i);
    return gravity_torque(m, work, q) + u;
  };
  const double dt = 5e-4;
  const int steps = 2000;  // 1 s
  State s{puma560::qn(), Vector6::Zero()};
  std::vector<double> kinetic, power;
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    kinetic.push_back(0.5 * s.qd.dot(inertia(m, d, s.q) * s.qd));
    power.push_back(s.qd.dot(tau(t, s.q) - gravity_torque(m, d, s.q)));
    if (k < steps) s = rk4_step(m, d, s, t, dt, tau);
  }
  // Integral form: K(T) - K(0) = int_0^T qd' (tau - g) dt (Simpson's rule).
  double integral = power[0] + power[steps];
  for (int k = 1; k < steps; ++k)
    integral += (k % 2 == 1 ? 4.0 : 2.0) * power[static_cast<std::size_t>(k)];
  integral *= dt / 3;
  const double change = kinetic[steps] - kinetic[0];
  REQUIRE(std::abs(change) > 0.1);  // the arm really moved
  CHECK_THAT(integral, Catch::Matchers::WithinRel(change, 1e-6));
  // Differential form at every interior sample: central difference of K against the power.
  double worst = 0;
  double scale = 0;
  for (int k = 1; k < steps; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double dk = (kinetic[i + 1] - kinetic[i - 1]) / (2 * dt);
    worst = std::max(worst, std::abs(dk - power[i]));
    scale = std::max(scale, std::abs(power[i]));
  }
  CHECK(worst < 1e-5 * scale);
}

TEST_CASE("without torques total energy is conserved", "[robots][dynamics]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  const auto zero = [](double, const Vector6&) -> Vector6 { return Vector6::Zero(); };
  const double dt = 5e-4;
  State s{puma560::qn(), Vector6::Zero()};
  s.qd << 0.5, -0.3, 0.2, 1.0, -0.5, 0.8;
  const auto energy = [&](const State& st) {
    return 0.5 * st.qd.dot(lagrangian_inertia(m, st.q) * st.qd) + potential_energy(m, st.q);
  };
  const double e0 = energy(s);
  double kinetic_max = 0;
  for (int k = 0; k < 1000; ++k) {
    s = rk4_step(m, d, s, k * dt, dt, zero);
    kinetic_max = std::max(kinetic_max, 0.5 * s.qd.dot(inertia(m, d, s.q) * s.qd));
  }
  REQUIRE(kinetic_max > 1.0);  // it fell and swung
  CHECK(std::abs(energy(s) - e0) < 1e-7 * kinetic_max);
}

TEST_CASE("dynamics rejects non-finite input", "[robots][dynamics]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  Vector6 bad = Vector6::Zero();
  bad(1) = NAN;
  CHECK_THROWS_WITH(rne(m, d, Vector6::Zero(), bad, Vector6::Zero()),
                    Catch::Matchers::Contains("qd"));
  CHECK_THROWS_AS(forward_dynamics(m, d, Vector6::Zero(), Vector6::Zero(), bad),
                  std::invalid_argument);
  CHECK_THROWS_AS(inertia(m, d, bad), std::invalid_argument);
}
