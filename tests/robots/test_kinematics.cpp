// Forward kinematics against dense DH products, the Jacobian against finite differences of FK,
// and the singularity measures against their definitions.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "fast_trig.hpp"
#include "mmca/robots/robots.hpp"
#include "reference_models.hpp"

using namespace mmca::robots;
using namespace mmca::robots::testing;

namespace {

// World-frame angular velocity from R(q + h e) R(q - h e)^T over 2h.
Vector3 angular_fd(const Matrix3& rp, const Matrix3& rm, double h) {
  const Eigen::AngleAxisd aa(rp * rm.transpose());
  return aa.axis() * aa.angle() / (2 * h);
}

ArmModel puma_with_base_and_tool(std::mt19937_64& rng) {
  return make_puma560().with_base(random_transform(rng, 1.0)).with_tool(random_transform(rng, 0.2));
}

}  // namespace

TEST_CASE("fast sin/cos agree with libm", "[robots][kinematics]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-40.0, 40.0);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    Eigen::Array<double, 6, 1> x, s, c;
    for (int i = 0; i < 6; ++i) x(i) = u(rng);
    if (k == 0)
      x << 0, std::numbers::pi / 2, -std::numbers::pi, 1e-300, -0.0, 3 * std::numbers::pi / 4;
    detail::fast_sincos(x, s, c);
    for (int i = 0; i < 6; ++i) {
      worst = std::max({worst, std::abs(s(i) - std::sin(x(i))), std::abs(c(i) - std::cos(x(i)))});
    }
  }
  CHECK(worst <= 4.5e-16);
  // Large arguments fall back to libm exactly.
  Eigen::Array2d big(1e6, -3e7), s, c;
  detail::fast_sincos(big, s, c);
  CHECK(s(0) == std::sin(1e6));
  CHECK(c(1) == std::cos(-3e7));
}

TEST_CASE("every frame equals the dense DH product, with base and tool", "[robots][kinematics]") {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const ArmModel m = trial % 2 == 0 ? make_puma560() : puma_with_base_and_tool(rng);
    ArmData d(m);
    const Vector6 q = random_vector(rng, 4.0);
    const Matrix4& ee = fk(m, d, q);
    const auto ref = reference_frames(m, q);
    for (int i = 0; i <= 6; ++i) {
      INFO("frame " << i);
      CHECK((d.frame[static_cast<std::size_t>(i)] - ref[static_cast<std::size_t>(i)])
                .cwiseAbs()
                .maxCoeff() < 1e-12);
    }
    CHECK((ee - ref[6] * m.tool()).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("Jacobian in base and tool frames against finite differences", "[robots][kinematics]") {
  std::mt19937_64 rng(12);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const ArmModel m = trial % 2 == 0 ? make_puma560() : puma_with_base_and_tool(rng);
    ArmData d(m);
    const Vector6 q = random_vector(rng, 3.0);
    const Matrix6 jb = jacobian(m, d, q, JacobianFrame::kBase);
    const Matrix6 jt = jacobian(m, d, q, JacobianFrame::kTool);
    const Matrix3 r = reference_fk(m, q).topLeftCorner<3, 3>();
    Matrix6 fd_base;
    Matrix6 fd_tool;
    for (int i = 0; i < 6; ++i) {
      Vector6 qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const Matrix4 tp = reference_fk(m, qp), tm = reference_fk(m, qm);
      const Vector3 v = (tp.topRightCorner<3, 1>() - tm.topRightCorner<3, 1>()) / (2 * h);
      const Vector3 w = angular_fd(tp.topLeftCorner<3, 3>(), tm.topLeftCorner<3, 3>(), h);
      fd_base.col(i) << v, w;
      fd_tool.col(i) << r.transpose() * v, r.transpose() * w;
    }
    CHECK((jb - fd_base).cwiseAbs().maxCoeff() < 1e-7);
    CHECK((jt - fd_tool).cwiseAbs().maxCoeff() < 1e-7);
  }
}

TEST_CASE("manipulability and singularity measures", "[robots][kinematics]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 50; ++trial) {
    const Matrix6 j = jacobian(m, d, random_vector(rng, 3.0));
    const double yoshikawa = std::sqrt(std::max(0.0, (j * j.transpose()).determinant()));
    CHECK_THAT(manipulability(j), Catch::Matchers::WithinAbs(yoshikawa, 1e-9));
    const SingularityMeasures s = singularity_measures(j);
    const Eigen::SelfAdjointEigenSolver<Matrix6> eig(j.transpose() * j);
    CHECK_THAT(s.sigma_max, Catch::Matchers::WithinAbs(std::sqrt(eig.eigenvalues()(5)), 1e-9));
    CHECK_THAT(s.manipulability, Catch::Matchers::WithinAbs(yoshikawa, 1e-9));
    CHECK(s.condition_number >= 1.0);
    CHECK_THAT(s.condition_number * s.sigma_min, Catch::Matchers::WithinRel(s.sigma_max, 1e-12));
  }
  // qz has theta5 = 0: joint axes 4 and 6 line up (wrist singularity).
  const SingularityMeasures at_qz = singularity_measures(jacobian(m, d, puma560::qz()));
  CHECK(at_qz.sigma_min < 1e-12);
  CHECK(manipulability(jacobian(m, d, puma560::qz())) < 1e-12);
  CHECK(at_qz.condition_number > 1e10);
  // qn is the toolbox's non-singular pose.
  const SingularityMeasures at_qn = singularity_measures(jacobian(m, d, puma560::qn()));
  CHECK(at_qn.sigma_min > 1e-2);
  CHECK(at_qn.condition_number < 1e3);
}

TEST_CASE("kinematics rejects non-finite joints", "[robots][kinematics]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  Vector6 q = Vector6::Zero();
  q(2) = std::nan("");
  CHECK_THROWS_WITH(fk(m, d, q), Catch::Matchers::Contains("finite"));
  q(2) = INFINITY;
  CHECK_THROWS_AS(jacobian(m, d, q), std::invalid_argument);
}

TEST_CASE("the model validates its parameters", "[robots][kinematics]") {
  const ArmModel m = make_puma560();
  auto links = m.links();
  links[2].inertia.mass_kg = -1;
  CHECK_THROWS_WITH(ArmModel("bad", links),
                    Catch::Matchers::Contains("link 3") && Catch::Matchers::Contains("mass"));
  links = m.links();
  links[0].limit = JointLimit{1.0, -1.0};
  CHECK_THROWS_WITH(ArmModel("bad", links), Catch::Matchers::Contains("limits"));
  Matrix4 skew = Matrix4::Identity();
  skew(0, 1) = 0.5;
  CHECK_THROWS_WITH(m.with_base(skew), Catch::Matchers::Contains("rigid"));
}
