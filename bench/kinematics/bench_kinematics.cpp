// mmca::robots against Orocos KDL on the Puma 560: forward kinematics, Jacobian, inverse
// kinematics and inverse dynamics, on the same chain (tests/robots/kdl_puma560.hpp) and the same
// seeded configurations. Every benchmark walks the same ring of kConfigs configurations drawn
// uniformly within the joint limits (seed 20240607), so both libraries see identical inputs.
//
// IK: KDL's ChainIkSolverPos_LMA is iterative and needs a start: it gets the true configuration
// perturbed by up to +-0.1 rad per joint (a tracking controller's situation); mmca's closed form
// gets the same perturbed configuration as the reference for ik_nearest (all 8 branches are
// solved, the nearest within limits returned).
#include <benchmark/benchmark.h>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>
#include <vector>

#include "kdl_puma560.hpp"
#include "mmca/robots/robots.hpp"

namespace {

using namespace mmca::robots;
using testing::make_kdl_chain;
using testing::to_kdl;

constexpr std::size_t kConfigs = 256;

struct Inputs {
  ArmModel model = make_puma560();
  std::vector<Vector6> q, qd, qdd, q_start;
  std::vector<Matrix4> pose;
  std::vector<KDL::JntArray> kq, kqd, kqdd, kq_start;
  std::vector<KDL::Frame> kpose;
  Inputs() {
    std::mt19937_64 rng(20240607);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::uniform_real_distribution<double> vel(-2.0, 2.0);
    std::uniform_real_distribution<double> nudge(-0.1, 0.1);
    ArmData data(model);
    for (std::size_t k = 0; k < kConfigs; ++k) {
      Vector6 qi, qdi, qddi, si;
      for (int j = 0; j < kArmDof; ++j) {
        const JointLimit& lim = model.link(j).limit;
        qi(j) = lim.lower_rad + unit(rng) * (lim.upper_rad - lim.lower_rad);
        qdi(j) = vel(rng);
        qddi(j) = vel(rng);
        si(j) = qi(j) + nudge(rng);
      }
      q.push_back(qi);
      qd.push_back(qdi);
      qdd.push_back(qddi);
      q_start.push_back(si);
      pose.push_back(fk(model, data, qi));
      kq.push_back(to_kdl(qi));
      kqd.push_back(to_kdl(qdi));
      kqdd.push_back(to_kdl(qddi));
      kq_start.push_back(to_kdl(si));
      kpose.push_back(testing::to_kdl(pose.back()));
    }
  }
};

const Inputs& inputs() {
  static const Inputs in;
  return in;
}

void BM_FK_mmca(benchmark::State& state) {
  const Inputs& in = inputs();
  ArmData data(in.model);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fk(in.model, data, in.q[k]));
    k = (k + 1) % kConfigs;
  }
}

void BM_FK_kdl(benchmark::State& state) {
  const Inputs& in = inputs();
  const KDL::Chain chain = make_kdl_chain(in.model);
  KDL::ChainFkSolverPos_recursive solver(chain);
  KDL::Frame out;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.JntToCart(in.kq[k], out));
    benchmark::DoNotOptimize(out);
    k = (k + 1) % kConfigs;
  }
}

void BM_Jacobian_mmca(benchmark::State& state) {
  const Inputs& in = inputs();
  ArmData data(in.model);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(jacobian(in.model, data, in.q[k]));
    k = (k + 1) % kConfigs;
  }
}

void BM_Jacobian_kdl(benchmark::State& state) {
  const Inputs& in = inputs();
  const KDL::Chain chain = make_kdl_chain(in.model);
  KDL::ChainJntToJacSolver solver(chain);
  KDL::Jacobian out(kArmDof);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.JntToJac(in.kq[k], out));
    benchmark::DoNotOptimize(out.data.data());
    k = (k + 1) % kConfigs;
  }
}

void BM_IK_mmca(benchmark::State& state) {
  const Inputs& in = inputs();
  IkSolutions work;
  IkResult result;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ik_nearest(in.model, in.pose[k], in.q_start[k], work, result));
    benchmark::DoNotOptimize(result.q);
    k = (k + 1) % kConfigs;
  }
}

void BM_IK_kdl(benchmark::State& state) {
  const Inputs& in = inputs();
  const KDL::Chain chain = make_kdl_chain(in.model);
  KDL::ChainIkSolverPos_LMA solver(chain);
  KDL::JntArray out(kArmDof);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.CartToJnt(in.kq_start[k], in.kpose[k], out));
    benchmark::DoNotOptimize(out.data.data());
    k = (k + 1) % kConfigs;
  }
}

void BM_RNE_mmca(benchmark::State& state) {
  const Inputs& in = inputs();
  ArmData data(in.model);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rne(in.model, data, in.q[k], in.qd[k], in.qdd[k]));
    k = (k + 1) % kConfigs;
  }
}

void BM_RNE_kdl(benchmark::State& state) {
  const Inputs& in = inputs();
  const KDL::Chain chain = make_kdl_chain(in.model);
  KDL::ChainIdSolver_RNE solver(chain, KDL::Vector(0, 0, -9.81));
  KDL::Wrenches f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero());
  KDL::JntArray out(kArmDof);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.CartToJnt(in.kq[k], in.kqd[k], in.kqdd[k], f_ext, out));
    benchmark::DoNotOptimize(out.data.data());
    k = (k + 1) % kConfigs;
  }
}

}  // namespace

BENCHMARK(BM_FK_mmca)->Name("BM_FK/mmca");
BENCHMARK(BM_FK_kdl)->Name("BM_FK/kdl");
BENCHMARK(BM_Jacobian_mmca)->Name("BM_Jacobian/mmca");
BENCHMARK(BM_Jacobian_kdl)->Name("BM_Jacobian/kdl");
BENCHMARK(BM_IK_mmca)->Name("BM_IK/mmca");
BENCHMARK(BM_IK_kdl)->Name("BM_IK/kdl");
BENCHMARK(BM_RNE_mmca)->Name("BM_RNE/mmca");
BENCHMARK(BM_RNE_kdl)->Name("BM_RNE/kdl");

BENCHMARK_MAIN();
