// Closed-form IK: round trips over thousands of seeded random configurations, every branch,
// branch labels against an independent geometric classification, joint limits, nearest
// selection, the wrist singularity and the error cases.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "mmca/robots/robots.hpp"
#include "reference_models.hpp"

using namespace mmca::robots;
using namespace mmca::robots::testing;

namespace {

constexpr double kPi = std::numbers::pi;

double pose_error(const Matrix4& a, const Matrix4& b) {
  return std::max((a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).norm(),
                  rotation_angle_between(a.topLeftCorner<3, 3>(), b.topLeftCorner<3, 3>()));
}

bool same_angles(const Vector6& a, const Vector6& b, double tol) {
  for (int i = 0; i < 6; ++i) {
    if (std::abs(std::remainder(a(i) - b(i), 2 * kPi)) > tol) return false;
  }
  return true;
}

// The branch of q from the geometry of the dense-product frames alone: the wrist centre
// (origin of frame 4) and the elbow (origin of frame 2) in frame 1, whose y axis is the
// shoulder's vertical; and the sign of theta5.
std::string geometric_branch(const ArmModel& m, const Vector6& q) {
  const auto f = reference_frames(m, q);
  const Matrix4 inv1 = inverse_transform(f[1]);
  const Vector3 w = (inv1 * f[4].col(3)).head<3>();
  const Vector3 e = (inv1 * f[2].col(3)).head<3>();
  const bool right = w.x() > 0;
  const bool up = (w.x() > 0 ? 1.0 : -1.0) * (e.y() * w.x() - w.y() * e.x()) > 0;
  const bool noflip = std::remainder(q(4), 2 * kPi) >= 0;
  return std::string(right ? "right" : "left") + (up ? "-up" : "-down") +
         (noflip ? "-noflip" : "-flip");
}

}  // namespace

TEST_CASE("IK round trips on every branch (4000 seeded configurations)", "[robots][ik]") {
  std::mt19937_64 rng(20240601);
  std::array<int, 8> hits{};
  const ArmModel m = make_puma560();
  ArmData d(m);
  for (int trial = 0; trial < 4000; ++trial) {
    const Vector6 q = random_within_limits(m, rng);
    const Matrix4 target = fk(m, d, q);
    IkSolutions sols;
    ik(m, target, sols, &q);
    INFO("q = " << q.transpose());
    REQUIRE(sols.status == IkStatus::kOk);
    REQUIRE(sols.count == 8);
    bool found = false;
    for (int k = 0; k < 8; ++k) {
      const IkSolution& s = sols.solutions[static_cast<std::size_t>(k)];
      CHECK(s.branch.index() == k);
      CHECK(pose_error(reference_fk(m, s.q), target) < 1e-9);
      CHECK(s.within_limits == m.within_limits(s.q, 1e-9));
      if (std::abs(std::sin(s.q(4))) > 1e-6 && same_angles(s.q, q, 1e-7)) {
        found = true;
        CHECK(s.branch.name() == geometric_branch(m, q));
        CHECK(s.within_limits);
        ++hits[static_cast<std::size_t>(k)];
      }
    }
    CHECK(found);
    const IkResult near = ik_nearest(m, target, q);
    REQUIRE(near.status == IkStatus::kOk);
    CHECK(near.distance_rad < 1e-7);
    CHECK((near.q - q).cwiseAbs().maxCoeff() < 1e-7);
  }
  for (int k = 0; k < 8; ++k) {
    INFO("branch " << k);
    CHECK(hits[static_cast<std::size_t>(k)] >= 100);
  }
}

TEST_CASE("every solution's label matches its geometry", "[robots][ik]") {
  std::mt19937_64 rng(5);
  const ArmModel m = make_puma560();
  ArmData d(m);
  for (int trial = 0; trial < 1000; ++trial) {
    const Vector6 q = random_vector(rng, kPi);
    IkSolutions sols;
    ik(m, fk(m, d, q), sols);
    REQUIRE(sols.count == 8);
    for (const IkSolution& s : sols.solutions) {
      if (std::abs(std::sin(s.q(4))) < 1e-6) continue;
      CHECK(s.branch.name() == geometric_branch(m, s.q));
    }
  }
}

TEST_CASE("IK with base and tool transforms", "[robots][ik]") {
  std::mt19937_64 rng(6);
  for (int trial = 0; trial < 500; ++trial) {
    const ArmModel m =
        make_puma560().with_base(random_transform(rng, 2.0)).with_tool(random_transform(rng, 0.15));
    ArmData d(m);
    const Vector6 q = random_within_limits(m, rng);
    const Matrix4 target = fk(m, d, q);
    IkSolutions sols;
    ik(m, target, sols, &q);
    REQUIRE(sols.status == IkStatus::kOk);
    for (const IkSolution& s : sols.solutions) CHECK(pose_error(fk(m, d, s.q), target) < 1e-9);
    const IkResult near = ik_nearest(m, target, q);
    REQUIRE(near.status == IkStatus::kOk);
    CHECK(near.distance_rad < 1e-7);
  }
}

TEST_CASE("joint limits are honoured", "[robots][ik]") {
  std::mt19937_64 rng(8);
  const ArmModel m = make_puma560();
  ArmData d(m);
  int outside = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vector6 q = random_vector(rng, kPi);
    IkSolutions sols;
    ik(m, fk(m, d, q), sols);
    int within = 0;
    for (const IkSolution& s : sols.solutions) {
      CHECK(s.within_limits == m.within_limits(s.q, 0.0));
      within += s.within_limits ? 1 : 0;
    }
    CHECK((sols.status == IkStatus::kOk) == (within > 0));
    if (sols.status == IkStatus::kOutsideLimits) {
      ++outside;
      CHECK(ik_nearest(m, fk(m, d, q), q).status == IkStatus::kOutsideLimits);
    }
  }
  CHECK(outside > 0);  // such poses exist and are reported as such
  // Joint 6 spans more than 2 pi: the representative nearest the reference is chosen. (qn itself
  // has theta3 = pi, outside p560's joint-3 range [-225, 45] deg; its in-range equivalent is -pi.)
  Vector6 q = puma560::qn();
  q(2) = -kPi;
  CHECK(m.within_limits(q));
  CHECK_FALSE(m.within_limits(puma560::qn()));
  q(5) = 4.0;  // 4 - 2 pi = -2.28 is in range too
  const IkResult near = ik_nearest(m, fk(m, d, q), q);
  REQUIRE(near.status == IkStatus::kOk);
  CHECK_THAT(near.q(5), Catch::Matchers::WithinAbs(4.0, 1e-9));
  q(5) = 4.0 - 2 * kPi;
  CHECK_THAT(ik_nearest(m, fk(m, d, q), q).q(5), Catch::Matchers::WithinAbs(4.0 - 2 * kPi, 1e-9));
}

TEST_CASE("nearest solution picks the branch closest to the reference", "[robots][ik]") {
  std::mt19937_64 rng(9);
  const ArmModel m = make_puma560();
  ArmData d(m);
  for (int trial = 0; trial < 300; ++trial) {
    const Vector6 q = random_within_limits(m, rng);
    const Vector6 ref = q + random_vector(rng, 0.8);
    const Matrix4 target = fk(m, d, q);
    IkSolutions sols;
    ik(m, target, sols, &ref);
    double best = INFINITY;
    for (const IkSolution& s : sols.solutions) {
      if (s.within_limits) best = std::min(best, (s.q - ref).norm());
    }
    const IkResult near = ik_nearest(m, target, ref);
    REQUIRE(near.status == IkStatus::kOk);
    CHECK_THAT(near.distance_rad, Catch::Matchers::WithinAbs(best, 1e-12));
    CHECK(pose_error(fk(m, d, near.q), target) < 1e-9);
  }
}

TEST_CASE("wrist singularity: theta4 from the reference, theta6 takes the rest", "[robots][ik]") {
  const ArmModel m = make_puma560();
  ArmData d(m);
  Vector6 q;
  q << 0.3, 0.5, -0.7, 0.4, 0.0, -0.2;
  const Matrix4 target = fk(m, d, q);
  IkSolutions sols;
  ik(m, target, sols, &q);
  REQUIRE(sols.status == IkStatus::kOk);
  CHECK(sols.wrist_singular);
  for (const IkSolution& s : sols.solutions) CHECK(pose_error(fk(m, d, s.q), target) < 1e-9);
  const IkResult near = ik_nearest(m, target, q);
  CHECK(near.wrist_singular);
  CHECK((near.q - q).cwiseAbs().maxCoeff() < 1e-9);  // the wrist does not move
  // Without a reference theta4 = 0, so theta6 = theta4 + theta6 of q.
  ik(m, target, sols);
  const IkSolution& run = sols.solutions[4];
  CHECK_THAT(run.q(3), Catch::Matchers::WithinAbs(0.0, 1e-12));
  CHECK_THAT(run.q(5), Catch::Matchers::WithinAbs(0.2, 1e-9));
  CHECK(pose_error(fk(m, d, run.q), target) < 1e-9);
  // qz is singular as well (the L pose).
  ik(m, fk(m, d, puma560::qz()), sols);
  CHECK(sols.wrist_singular);
}

TEST_CASE("unreachable and invalid targets are clear errors", "[robots][ik]") {
  const ArmModel m = make_puma560();
  IkSolutions sols;
  ik(m, make_translation(2.0, 0.0, 0.0), sols);
  CHECK(sols.status == IkStatus::kUnreachable);
  CHECK_THAT(sols.message,
             Catch::Matchers::Contains("unreachable") && Catch::Matchers::Contains("reach"));
  CHECK(sols.count == 0);
  ik(m, make_translation(0.0, 0.0, 0.3), sols);  // wrist centre on the shoulder axis
  CHECK(sols.status == IkStatus::kUnreachable);
  CHECK_THAT(sols.message, Catch::Matchers::Contains("shoulder"));

  Matrix4 bad = Matrix4::Identity();
  bad(0, 0) = NAN;
  CHECK(ik(m, bad, sols).status == IkStatus::kInvalidPose);
  bad = Matrix4::Identity();
  bad(0, 1) = 0.3;  // not orthonormal
  CHECK(ik(m, bad, sols).status == IkStatus::kInvalidPose);
  CHECK_THAT(sols.message, Catch::Matchers::Contains("rigid"));

  const IkResult r = ik_nearest(m, make_translation(2.0, 0.0, 0.0), Vector6::Zero());
  CHECK(r.status == IkStatus::kUnreachable);
  CHECK_FALSE(r.message.empty());

  auto links = m.links();
  links[3].dh.a_m = 0.1;  // no longer a spherical wrist
  CHECK(ik(ArmModel("not-a-puma", links), Matrix4::Identity(), sols).status ==
        IkStatus::kUnsupportedModel);
}
