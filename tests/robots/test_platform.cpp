// The XR4000 base and the coupled 9-DOF platform: composition T1 T2 T3, the 6x9 Jacobian against
// finite differences, the coupled inertia against the kinetic energy, and the dynamically
// consistent inverse by the identities that define it.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <random>

#include "mmca/robots/robots.hpp"
#include "reference_models.hpp"

using namespace mmca::robots;
using namespace mmca::robots::testing;

namespace {

Vector3 random_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  return Vector3(u(rng), u(rng), u(rng));
}

// T1 T2 T3 by dense products of independently built matrices.
Matrix4 reference_platform_fk(const PlatformModel& p, const Vector3& pose, const Vector6& q) {
  Matrix4 t1 = Matrix4::Identity();
  t1.topLeftCorner<3, 3>() = Eigen::AngleAxisd(pose.z(), Vector3::UnitZ()).toRotationMatrix();
  t1(0, 3) = pose.x();
  t1(1, 3) = pose.y();
  const Vector3 mount = p.base().params().mount_m;
  return t1 * make_translation(mount.x(), mount.y(), mount.z()) * reference_fk(p.arm(), q);
}

}  // namespace

TEST_CASE("XR4000 parameters, transforms and limits", "[robots][platform]") {
  const Xr4000Model base;
  const Xr4000Params& p = base.params();
  CHECK(p.mass_kg > 0);
  CHECK(base.mount() == make_translation(p.mount_m.x(), p.mount_m.y(), p.mount_m.z()));
  CHECK(base.mount().topLeftCorner<3, 3>() == Matrix3::Identity());  // purely translational
  const Matrix4 t1 = Xr4000Model::base_transform(Vector3(1.0, 2.0, std::numbers::pi / 2));
  CHECK((t1 * Eigen::Vector4d(1, 0, 0, 1) - Eigen::Vector4d(1, 3, 0, 1)).norm() < 1e-12);
  const Vector3 pose(0, 0, 0.7);
  const Vector3 v(0.3, -0.2, 0.1);
  CHECK(
      (Xr4000Model::base_to_world_velocity(pose, Xr4000Model::world_to_base_velocity(pose, v)) - v)
          .norm() < 1e-15);
  CHECK(base.within_velocity_limits(Vector3(0.5, -0.5, 1.0)));
  CHECK_FALSE(base.within_velocity_limits(Vector3(1.5, 0, 0)));
  CHECK_FALSE(base.within_acceleration_limits(Vector3(0, 0, 5)));
  const Vector3 sat = base.saturate_velocity(Vector3(2.0, 1.0, 0.0));
  CHECK(base.within_velocity_limits(sat, 1e-12));
  // A uniform scaling keeps the direction to rounding (Eigen's default precision, written out).
  CHECK(sat.normalized().isApprox(Vector3(2.0, 1.0, 0.0).normalized(), 1e-12));
  Xr4000Params bad;
  bad.mass_kg = -1;
  CHECK_THROWS_WITH(Xr4000Model(bad), Catch::Matchers::Contains("mass_kg"));
  CHECK_THROWS_AS(Xr4000Model::base_transform(Vector3(NAN, 0, 0)), std::invalid_argument);
}

TEST_CASE("platform FK is T1 T2 T3", "[robots][platform]") {
  const PlatformModel p = make_puma560_xr4000();
  PlatformData d(p);
  std::mt19937_64 rng(41);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3 pose = random_pose(rng);
    const Vector6 q = random_vector(rng, 3.0);
    CHECK((fk(p, d, pose, q) - reference_platform_fk(p, pose, q)).cwiseAbs().maxCoeff() < 1e-12);
  }
  // The Stay primitive's use: T3 = (T1 T2)^-1 T0 recovers the arm pose.
  const Vector3 pose(0.5, -1.0, 0.3);
  const Matrix4 t0 = fk(p, d, pose, puma560::qn());
  const Matrix4 t3 = inverse_transform(Xr4000Model::base_transform(pose) * p.base().mount()) * t0;
  ArmData ad(p.arm());
  CHECK((t3 - fk(p.arm(), ad, puma560::qn())).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("6x9 Jacobian against finite differences", "[robots][platform]") {
  const PlatformModel p = make_puma560_xr4000();
  PlatformData d(p);
  std::mt19937_64 rng(42);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const Vector3 pose = random_pose(rng);
    const Vector6 q = random_vector(rng, 3.0);
    const Matrix69 j = jacobian(p, d, pose, q);
    const Vector9 xi = platform_coordinates(pose, q);
    Matrix69 fd;
    for (int i = 0; i < 9; ++i) {
      Vector9 xp = xi, xm = xi;
      xp(i) += h;
      xm(i) -= h;
      const Matrix4 tp = reference_platform_fk(p, xp.head<3>(), xp.tail<6>());
      const Matrix4 tm = reference_platform_fk(p, xm.head<3>(), xm.tail<6>());
      const Eigen::AngleAxisd aa(tp.topLeftCorner<3, 3>() * tm.topLeftCorner<3, 3>().transpose());
      fd.col(i) << (tp.topRightCorner<3, 1>() - tm.topRightCorner<3, 1>()) / (2 * h),
          aa.axis() * aa.angle() / (2 * h);
    }
    CHECK((j - fd).cwiseAbs().maxCoeff() < 1e-7);
  }
}

TEST_CASE("coupled inertia: kinetic energy, arm block, base block", "[robots][platform]") {
  const PlatformModel p = make_puma560_xr4000();
  PlatformData d(p);
  ArmData ad(p.arm());
  std::mt19937_64 rng(43);
  const double h = 1e-6;
  double total_mass = p.base().params().mass_kg;
  for (const auto& l : p.arm().links()) total_mass += l.inertia.mass_kg;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector3 pose = random_pose(rng);
    const Vector6 q = random_vector(rng, 3.0);
    const Matrix9 mm = inertia(p, d, pose, q);
    CHECK((mm - mm.transpose()).cwiseAbs().maxCoeff() == 0.0);
    CHECK(Eigen::SelfAdjointEigenSolver<Matrix9>(mm).eigenvalues().minCoeff() > 0);
    // The arm block is the arm's own M (computed by RNE, a different algorithm).
    CHECK((mm.bottomRightCorner<6, 6>() - inertia(p.arm(), ad, q)).cwiseAbs().maxCoeff() < 1e-9);
    // Translating the base moves every mass.
    CHECK_THAT(mm(0, 0), Catch::Matchers::WithinRel(total_mass, 1e-12));
    CHECK_THAT(mm(1, 1), Catch::Matchers::WithinRel(total_mass, 1e-12));
    CHECK(std::abs(mm(0, 1)) < 1e-12);

    // 1/2 xid' M xid against the kinetic energy from finite differences of the link poses.
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Vector9 xid;
    for (int i = 0; i < 9; ++i) xid(i) = u(rng);
    const Vector9 xi = platform_coordinates(pose, q);
    const Vector9 xp = xi + h * xid, xm = xi - h * xid;
    const auto frames_at = [&](const Vector9& x) {
      Matrix4 t1 = Matrix4::Identity();
      t1.topLeftCorner<3, 3>() = Eigen::AngleAxisd(x(2), Vector3::UnitZ()).toRotationMatrix();
      t1(0, 3) = x(0);
      t1(1, 3) = x(1);
      const Matrix4 world_arm = t1 * p.base().mount();
      auto f = reference_frames(p.arm(), x.tail<6>());
      for (auto& fi : f) fi = (world_arm * fi).eval();
      return f;
    };
    const auto fp = frames_at(xp), fm = frames_at(xm), f0 = frames_at(xi);
    const Xr4000Params& bp = p.base().params();
    double kinetic = 0.5 * bp.mass_kg * (xid(0) * xid(0) + xid(1) * xid(1)) +
                     0.5 * bp.yaw_inertia_kgm2 * xid(2) * xid(2);
    for (int i = 1; i <= 6; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const ArmLink& l = p.arm().link(i - 1);
      const Vector3 cp = (fp[k] * l.inertia.com_m.homogeneous()).head<3>();
      const Vector3 cm = (fm[k] * l.inertia.com_m.homogeneous()).head<3>();
      const Vector3 v = (cp - cm) / (2 * h);
      const Eigen::AngleAxisd aa(fp[k].topLeftCorner<3, 3>() *
                                 fm[k].topLeftCorner<3, 3>().transpose());
      const Vector3 w = aa.axis() * aa.angle() / (2 * h);
      const Matrix3 r = f0[k].topLeftCorner<3, 3>();
      kinetic += 0.5 * l.inertia.mass_kg * v.squaredNorm() +
                 0.5 * w.dot(r * l.inertia.inertia_kgm2 * r.transpose() * w);
      kinetic += 0.5 * p.arm().reflected_motor_inertia(i - 1) * xid(2 + i) * xid(2 + i);
    }
    CHECK_THAT(0.5 * xid.dot(mm * xid), Catch::Matchers::WithinRel(kinetic, 1e-7));
  }
}

TEST_CASE("dynamically consistent inverse and null-space projectors", "[robots][platform]") {
  const PlatformModel p = make_puma560_xr4000();
  PlatformData d(p);
  std::mt19937_64 rng(44);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3 pose = random_pose(rng);
    const Vector6 q = random_within_limits(p.arm(), rng);
    const Matrix96 jbar = dynamically_consistent_inverse(p, d, pose, q);
    const Matrix69& j = d.jacobian;
    const Matrix9& mm = d.inertia;
    CHECK((j * jbar - Matrix6::Identity()).cwiseAbs().maxCoeff() < 1e-9);  // J Jbar = I
    CHECK((j * d.null_projector).cwiseAbs().maxCoeff() < 1e-9);            // J (I - Jbar J) = 0
    // Jbar is M^-1 J^T Lambda: M Jbar = J^T Lambda.
    CHECK((mm * jbar - j.transpose() * d.lambda).cwiseAbs().maxCoeff() < 1e-8);
    // Generalized forces through (I - J^T Jbar^T) produce no end-effector acceleration: at rest
    // (no velocity terms) xdd = J M^-1 Gamma.
    std::normal_distribution<double> n(0.0, 50.0);
    Vector9 gamma0;
    for (int i = 0; i < 9; ++i) gamma0(i) = n(rng);
    const Vector9 gamma = d.torque_null_projector * gamma0;
    const Vector9 xidd = mm.llt().solve(gamma);
    CHECK((j * xidd).cwiseAbs().maxCoeff() < 1e-9 * gamma0.norm());
    // ... and they do move the platform (the null space is 3-dimensional).
    CHECK(xidd.norm() > 1e-6);
    // The projector is idempotent and the force projector is its transpose.
    CHECK((d.null_projector * d.null_projector - d.null_projector).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((d.torque_null_projector - d.null_projector.transpose()).cwiseAbs().maxCoeff() < 1e-12);
    // Eq. (1): Gamma = J^T F + N^T Gamma0 gives the end-effector exactly Lambda^-1 F.
    Vector6 f;
    for (int i = 0; i < 6; ++i) f(i) = n(rng);
    const Vector9 xidd2 = mm.llt().solve(j.transpose() * f + gamma);
    CHECK((j * xidd2 - d.lambda.llt().solve(f)).cwiseAbs().maxCoeff() < 1e-8 * (1 + f.norm()));
  }
}
