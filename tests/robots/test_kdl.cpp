// Orocos KDL as an independent implementation on the same chain (kdl_puma560.hpp): forward
// kinematics and the Jacobian to 1e-9, inverse dynamics to 1e-6, at seeded random configurations.
#include <catch2/catch.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>

#include "kdl_puma560.hpp"
#include "mmca/robots/robots.hpp"
#include "reference_models.hpp"

using namespace mmca::robots;
using namespace mmca::robots::testing;

namespace {

void compare_with_kdl(const ArmModel& m, std::mt19937_64& rng, int trials) {
  const KDL::Chain chain = make_kdl_chain(m);
  KDL::ChainFkSolverPos_recursive fk_solver(chain);
  KDL::ChainJntToJacSolver jac_solver(chain);
  KDL::ChainIdSolver_RNE id_solver(chain,
                                   KDL::Vector(m.gravity().x(), m.gravity().y(), m.gravity().z()));
  // KDL applies gravity in the chain's root frame, ours is in the world frame: the models here
  // have no base rotation, so the two are the same.
  ArmData d(m);
  for (int trial = 0; trial < trials; ++trial) {
    const Vector6 q = random_vector(rng, 3.5);
    const Vector6 qd = random_vector(rng, 2.0);
    const Vector6 qdd = random_vector(rng, 3.0);

    KDL::Frame frame;
    REQUIRE(fk_solver.JntToCart(to_kdl(q), frame) >= 0);
    CHECK((fk(m, d, q) - from_kdl(frame)).cwiseAbs().maxCoeff() < 1e-9);

    KDL::Jacobian kj(kArmDof);
    REQUIRE(jac_solver.JntToJac(to_kdl(q), kj) >= 0);
    CHECK((jacobian(m, d, q) - Matrix6(kj.data)).cwiseAbs().maxCoeff() < 1e-9);

    KDL::Wrenches f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero());
    KDL::JntArray torques(kArmDof);
    REQUIRE(id_solver.CartToJnt(to_kdl(q), to_kdl(qd), to_kdl(qdd), f_ext, torques) >= 0);
    CHECK((rne(m, d, q, qd, qdd) - Vector6(torques.data)).cwiseAbs().maxCoeff() < 1e-6);
  }
}

}  // namespace

TEST_CASE("FK, Jacobian and RNE agree with Orocos KDL", "[robots][kdl]") {
  std::mt19937_64 rng(31);
  compare_with_kdl(make_puma560(), rng, 500);
}

TEST_CASE("with a translated base and a tool, they still agree with KDL", "[robots][kdl]") {
  // KDL's RNE takes gravity in its root frame: a purely translated base keeps it the same.
  std::mt19937_64 rng(32);
  Matrix4 tool = random_transform(rng, 0.1);
  compare_with_kdl(make_puma560().with_base(make_translation(0.3, -0.2, 0.84)).with_tool(tool), rng,
                   200);
}
