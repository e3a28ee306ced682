// No algorithm allocates. Two independent checks run around every call:
//  - Eigen's EIGEN_RUNTIME_NO_MALLOC (this suite compiles the robots sources itself with it, and
//    eigen_check_config.hpp keeps the check alive under NDEBUG and counts violations);
//  - the counting global operator new (tests/common/alloc_counter.hpp), read before and after
//    (catches std::string, std::vector and every other C++ allocation).
// The first test shows that both checks really fire.
#include <catch2/catch.hpp>
#include <memory>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "mmca/robots/robots.hpp"

namespace {

/// Counts heap allocations (Eigen's and operator new's) made while it lives.
class HeapWatch {
 public:
  HeapWatch()
      : eigen_before_(mmca_test::eigen_malloc_violations()),
        news_before_(mmca::test::thread_allocation_count()) {
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~HeapWatch() { stop(); }
  void stop() {
    if (stopped_) return;
    stopped_ = true;
    Eigen::internal::set_is_malloc_allowed(true);
    news_ = mmca::test::thread_allocation_count() - news_before_;
    eigen_ = mmca_test::eigen_malloc_violations() - eigen_before_;
  }
  long news() const { return news_; }
  long eigen() const { return eigen_; }

 private:
  long eigen_before_;
  long news_before_;
  bool stopped_ = false;
  long news_ = 0;
  long eigen_ = 0;
};

}  // namespace

using namespace mmca::robots;

TEST_CASE("the heap checks detect allocations", "[robots][nomalloc]") {
  {
    HeapWatch w;
    Eigen::MatrixXd m(8, 8);  // Eigen heap allocation
    m.setZero();
    w.stop();
    CHECK(w.eigen() >= 1);
  }
  {
    HeapWatch w;
    auto p = std::make_unique<std::vector<int>>(100);  // operator new
    w.stop();
    CHECK(w.news() >= 2);
  }
  {
    HeapWatch w;
    Eigen::Matrix<double, 9, 9> fixed = Eigen::Matrix<double, 9, 9>::Identity();
    fixed = (fixed * fixed).eval();
    w.stop();
    CHECK(w.eigen() == 0);
    CHECK(w.news() == 0);
  }
}

TEST_CASE("no arm or platform algorithm allocates", "[robots][nomalloc]") {
  const ArmModel m = make_puma560().with_tool(make_translation(0, 0, 0.1));
  ArmData d(m);
  const PlatformModel p = make_puma560_xr4000();
  PlatformData pd(p);
  IkSolutions sols;
  IkResult near;
  const Vector6 q = puma560::qn();
  const Vector6 qd = (Vector6() << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6).finished();
  const Vector6 qdd = (Vector6() << 1, 2, 3, 4, 5, 6).finished();
  const Vector3 pose(0.5, -0.2, 0.3);
  DynamicsOptions with_friction;
  with_friction.friction = true;
  Matrix4 target = Matrix4::Identity();
  Vector6 singular_q = q;
  singular_q(4) = 0;
  Matrix4 singular_target = Matrix4::Identity();

  HeapWatch w;
  target = fk(m, d, q);
  singular_target = fk(m, d, singular_q);
  fk(m, d, q, Xr4000Model::base_transform(pose));
  jacobian(m, d, q, JacobianFrame::kBase);
  jacobian(m, d, q, JacobianFrame::kTool);
  manipulability(d.jacobian);
  singularity_measures(d.jacobian);
  ik(m, target, sols, &q);
  ik_nearest(m, target, q, sols, near);
  ik_nearest(m, singular_target, singular_q, sols, near);
  rne(m, d, q, qd, qdd);
  rne(m, d, q, qd, qdd, with_friction);
  inertia(m, d, q);
  gravity_torque(m, d, q);
  coriolis(m, d, q, qd);
  friction_torque(m, qd);
  forward_dynamics(m, d, q, qd, qdd);
  forward_dynamics(m, d, q, qd, qdd, with_friction);
  fk(p, pd, pose, q);
  jacobian(p, pd, pose, q);
  inertia(p, pd, pose, q);
  dynamically_consistent_inverse(p, pd, pose, q);
  Xr4000Model::base_transform(pose);
  p.base().saturate_velocity(Vector3(3, 0, 0));
  w.stop();

  CHECK(w.eigen() == 0);
  CHECK(w.news() == 0);
  // The calls really ran.
  CHECK(near.status == IkStatus::kOk);
  CHECK(sols.wrist_singular);
  CHECK(pd.jbar.norm() > 0);
}
