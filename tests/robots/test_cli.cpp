// End-to-end tests of `mmca robot ...` (the mmca executable of this build tree): the published
// values, agreement with Orocos KDL on the same chain (1e-9 kinematics, 1e-6 dynamics) through
// the JSON output, negative numbers as positionals, and bad input as exit 1 with a message.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "kdl_puma560.hpp"
#include "run_command.hpp"
#include "mmca/robots/robots.hpp"

using namespace mmca::robots;
using namespace mmca::robots::testing;
using nlohmann::json;

namespace {

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

Run run_mmca(const std::vector<std::string>& args) {
  // One file per process: ctest runs the test cases in parallel.
  const std::string err_path =
      std::string(MMCA_BINARY_DIR) + "/robots_cli_stderr_" + std::to_string(getpid()) + ".txt";
  std::string cmd = quote(MMCA_EXE);
  for (const auto& a : args) cmd += " " + quote(a);
  cmd += " 2>" + quote(err_path);
  auto [code, out] = mmca::test::run_command(cmd);
  Run r{code, std::move(out), {}};
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  in.close();
  std::remove(err_path.c_str());
  return r;
}

json run_json(const std::vector<std::string>& args) {
  std::vector<std::string> full = args;
  full.emplace_back("--format");
  full.emplace_back("json");
  const Run r = run_mmca(full);
  INFO("stderr: " << r.err);
  REQUIRE(r.code == 0);
  return json::parse(r.out);
}

Matrix4 matrix4(const json& j) {
  Matrix4 m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = j.at(r).at(c).get<double>();
  }
  return m;
}

template <int R, int C>
Eigen::Matrix<double, R, C> matrix(const json& j) {
  Eigen::Matrix<double, R, C> m;
  REQUIRE(j.size() == static_cast<std::size_t>(R));
  for (int r = 0; r < R; ++r) {
    REQUIRE(j.at(r).size() == static_cast<std::size_t>(C));
    for (int c = 0; c < C; ++c) m(r, c) = j.at(r).at(c).get<double>();
  }
  return m;
}

Vector6 vector6(const json& j) {
  REQUIRE(j.size() == 6);
  Vector6 v;
  for (int i = 0; i < 6; ++i) v(i) = j.at(i).get<double>();
  return v;
}

std::string csv(const Vector6& v) {
  std::ostringstream os;
  os.precision(17);
  for (int i = 0; i < 6; ++i) os << (i ? "," : "") << v(i);
  return os.str();
}

std::string csv16(const Matrix4& t) {
  std::ostringstream os;
  os.precision(17);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) os << (r || c ? "," : "") << t(r, c);
  }
  return os.str();
}

struct Kdl {
  ArmModel model = make_puma560();
  KDL::Chain chain = make_kdl_chain(model);
  Matrix4 fk(const Vector6& q) {
    KDL::ChainFkSolverPos_recursive s(chain);
    KDL::Frame f;
    s.JntToCart(to_kdl(q), f);
    return from_kdl(f);
  }
  Matrix6 jacobian(const Vector6& q) {
    KDL::ChainJntToJacSolver s(chain);
    KDL::Jacobian j(6);
    s.JntToJac(to_kdl(q), j);
    return j.data;
  }
  Vector6 rne(const Vector6& q, const Vector6& qd, const Vector6& qdd, double g = -9.81) {
    KDL::ChainIdSolver_RNE s(chain, KDL::Vector(0, 0, g));
    KDL::Wrenches f(chain.getNrOfSegments(), KDL::Wrench::Zero());
    KDL::JntArray t(6);
    s.CartToJnt(to_kdl(q), to_kdl(qd), to_kdl(qdd), f, t);
    return t.data;
  }
};

}  // namespace

TEST_CASE("mmca robot puma560 fk: published values, text and json", "[robots][cli]") {
  const Run text = run_mmca({"robot", "puma560", "fk", "qz"});
  REQUIRE(text.code == 0);
  CHECK_THAT(text.out, Catch::Matchers::Contains("0.4521") &&
                           Catch::Matchers::Contains("-0.15005") &&
                           Catch::Matchers::Contains("0.4318"));
  const Matrix4 tn =
      matrix4(run_json({"robot", "puma560", "fk",
                        "0,0.785398163397448,3.14159265358979,0,0.785398163397448,0"})
                  .at("T"));
  CHECK(std::abs(tn(0, 3) - 0.5963) < 5e-5);
  CHECK(std::abs(tn(1, 3) + 0.15005) < 1e-9);
  CHECK(std::abs(tn(2, 3) + 0.01435) < 5e-6);
  const json all = run_json({"robot", "puma560", "fk", "qn", "--all-frames"});
  CHECK(all.at("frames").size() == 7);
}

TEST_CASE("negative numbers are values, not flags", "[robots][cli]") {
  Kdl kdl;
  const Vector6 q = (Vector6() << -1.2, 0.3, -0.5, 0.1, -0.2, -0.3).finished();
  const json j = run_json({"robot", "puma560", "fk", csv(q)});
  CHECK((matrix4(j.at("T")) - kdl.fk(q)).cwiseAbs().maxCoeff() < 1e-9);
  const json r =
      run_json({"robot", "puma560", "rne", csv(q), csv(Vector6(-q)), "-1,-2,-3,-4,-5,-6"});
  CHECK((vector6(r.at("tau")) - kdl.rne(q, -q, (Vector6() << -1, -2, -3, -4, -5, -6).finished()))
            .cwiseAbs()
            .maxCoeff() < 1e-6);
}

TEST_CASE("the command line agrees with KDL at random configurations", "[robots][cli]") {
  Kdl kdl;
  std::mt19937_64 rng(51);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 5; ++trial) {
    Vector6 q, qd, qdd;
    for (int i = 0; i < 6; ++i) {
      q(i) = u(rng);
      qd(i) = u(rng);
      qdd(i) = u(rng);
    }
    CHECK((matrix4(run_json({"robot", "puma560", "fk", csv(q)}).at("T")) - kdl.fk(q))
              .cwiseAbs()
              .maxCoeff() < 1e-9);
    const Matrix6 jb = matrix<6, 6>(run_json({"robot", "puma560", "jacobian", csv(q)}).at("J"));
    CHECK((jb - kdl.jacobian(q)).cwiseAbs().maxCoeff() < 1e-9);
    const Matrix6 jt =
        matrix<6, 6>(run_json({"robot", "puma560", "jacobian", csv(q), "--frame", "tool"}).at("J"));
    const Matrix3 rt = kdl.fk(q).topLeftCorner<3, 3>().transpose();
    Matrix6 jt_ref = kdl.jacobian(q);
    jt_ref.topRows<3>() = (rt * jt_ref.topRows<3>()).eval();
    jt_ref.bottomRows<3>() = (rt * jt_ref.bottomRows<3>()).eval();
    CHECK((jt - jt_ref).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((vector6(run_json({"robot", "puma560", "rne", csv(q), csv(qd), csv(qdd)}).at("tau")) -
           kdl.rne(q, qd, qdd))
              .cwiseAbs()
              .maxCoeff() < 1e-6);
    CHECK((vector6(run_json({"robot", "puma560", "gravity", csv(q)}).at("tau")) -
           kdl.rne(q, Vector6::Zero(), Vector6::Zero()))
              .cwiseAbs()
              .maxCoeff() < 1e-6);
    // M's columns are KDL's torques for unit accelerations without gravity.
    const Matrix6 mq = matrix<6, 6>(run_json({"robot", "puma560", "inertia", csv(q)}).at("M"));
    for (int c = 0; c < 6; ++c) {
      CHECK((mq.col(c) - kdl.rne(q, Vector6::Zero(), Vector6::Unit(c), 0.0)).cwiseAbs().maxCoeff() <
            1e-6);
    }
  }
}

TEST_CASE("mmca robot puma560 gravity, inertia and rne --friction", "[robots][cli]") {
  const Vector6 g = vector6(run_json({"robot", "puma560", "gravity", "qn"}).at("tau"));
  const double published[] = {0, 31.6399, 6.0351, 0, 0.0283, 0};
  for (int i = 0; i < 6; ++i) CHECK(std::abs(g(i) - published[i]) < 5e-5);
  const Matrix6 mq = matrix<6, 6>(run_json({"robot", "puma560", "inertia", "qn"}).at("M"));
  CHECK(std::abs(mq(0, 0) - 3.6594) < 5e-5);
  CHECK(mq == mq.transpose());
  const Vector6 plain =
      vector6(run_json({"robot", "puma560", "rne", "qn", "1,0,0,0,0,0", "0,0,0,0,0,0"}).at("tau"));
  const Vector6 fric = vector6(
      run_json({"robot", "puma560", "rne", "qn", "1,0,0,0,0,0", "0,0,0,0,0,0", "--friction"})
          .at("tau"));
  CHECK(std::abs(fric(0) - plain(0) - (62.6111 * 62.6111 * 1.48e-3 + 62.6111 * 0.395)) < 1e-9);
  const Run text = run_mmca({"robot", "puma560", "rne", "qn", "0,0,0,0,0,0", "0,0,0,0,0,0"});
  CHECK(text.code == 0);
  CHECK_THAT(text.out, Catch::Matchers::Contains("31.639880"));
}

TEST_CASE("mmca robot puma560 ik: all branches, nearest, negative pose entries", "[robots][cli]") {
  Kdl kdl;
  const Matrix4 t = kdl.fk(puma560::qn());
  // qn's theta3 = pi is outside joint 3's range [-225, 45] deg; -pi is the same angle inside it.
  Vector6 qn_in_range = puma560::qn();
  qn_in_range(2) = -std::numbers::pi;
  const json j =
      run_json({"robot", "puma560", "ik", "--pose", csv16(t), "--near", csv(qn_in_range)});
  REQUIRE(j.at("solutions").size() >= 1);
  for (const auto& s : j.at("solutions")) {
    CHECK((kdl.fk(vector6(s.at("q"))) - t).cwiseAbs().maxCoeff() < 1e-9);
    CHECK(s.at("branch").get<std::string>().find('-') != std::string::npos);
  }
  CHECK((vector6(j.at("nearest").at("q")) - qn_in_range).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(j.at("nearest").at("branch") == "right-up-noflip");
  const json every = run_json({"robot", "puma560", "ik", "--pose", csv16(t), "--all"});
  CHECK(every.at("solutions").size() == 8);

  // A pose whose first entry is negative, passed as a separate argument.
  const Vector6 q = (Vector6() << 2.5, 0.4, -0.6, 1.0, -0.7, 0.2).finished();
  const Matrix4 t2 = kdl.fk(q);
  REQUIRE(t2(0, 0) < 0);
  const json j2 = run_json({"robot", "puma560", "ik", "--pose", csv16(t2), "--near", csv(q)});
  CHECK((vector6(j2.at("nearest").at("q")) - q).cwiseAbs().maxCoeff() < 1e-9);

  const Run text = run_mmca({"robot", "puma560", "ik", "--pose", csv16(t)});
  CHECK(text.code == 0);
  CHECK_THAT(text.out, Catch::Matchers::Contains("right-up-noflip"));
}

TEST_CASE("mmca robot puma560_xr4000 fk and jacobian", "[robots][cli]") {
  Kdl kdl;
  const Vector6 q = puma560::qn();
  const Vector3 base(1.0, -2.0, 0.5);
  const json j = run_json({"robot", "puma560_xr4000", "fk", csv(q), "1,-2,0.5"});
  const Matrix4 t2 = matrix4(j.at("T2"));
  CHECK(t2.topLeftCorner<3, 3>() == Matrix3::Identity());
  const Matrix4 expected = Xr4000Model::base_transform(base) * t2 * kdl.fk(q);
  CHECK((matrix4(j.at("T")) - expected).cwiseAbs().maxCoeff() < 1e-9);
  const json jj = run_json({"robot", "puma560_xr4000", "jacobian", csv(q), "1,-2,0.5"});
  CHECK(jj.at("J").size() == 6);
  CHECK(jj.at("J").at(0).size() == 9);
}

TEST_CASE("bad input: clear error, exit 1, nothing on stdout", "[robots][cli]") {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const Matrix4 far = make_translation(3.0, 0.0, 0.0);
  Matrix4 skew = Matrix4::Identity();
  skew(0, 1) = 0.4;
  const std::vector<Case> cases = {
      {{"robot", "puma560", "fk", "1,2,3"}, "expected 6"},
      {{"robot", "puma560", "fk", "1,2,3,4,5,6,7"}, "got 7"},
      {{"robot", "puma560", "fk", "1,2,3,4,5,nan"}, "not finite"},
      {{"robot", "puma560", "fk", "1,2,3,4,5,inf"}, "not finite"},
      {{"robot", "puma560", "fk", "a,b,c,d,e,f"}, "not a number"},
      {{"robot", "puma560", "fk", "1,2,,4,5,6"}, "not a number"},
      {{"robot", "puma560", "fk", "1,2,3,4,5,6x"}, "'6x'"},
      {{"robot", "puma560", "jacobian", "1,2,3,4,5"}, "Q"},
      {{"robot", "puma560", "rne", "qn", "0,0,0,0,0", "0,0,0,0,0,0"}, "QD"},
      {{"robot", "puma560", "rne", "qn", "0,0,0,0,0,0", "0,0,0,0,0,zero"}, "QDD"},
      {{"robot", "puma560", "ik", "--pose", csv16(far)}, "unreachable"},
      {{"robot", "puma560", "ik", "--pose", "1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0"}, "expected 16"},
      {{"robot", "puma560", "ik", "--pose", csv16(skew)}, "rigid"},
      {{"robot", "puma560", "ik", "--pose", csv16(Matrix4::Identity()), "--near", "1,2"}, "--near"},
      {{"robot", "puma560_xr4000", "fk", "qn", "1,2"}, "BASE"},
  };
  for (const Case& c : cases) {
    for (const bool as_json : {false, true}) {
      std::vector<std::string> args = c.args;
      if (as_json) {
        args.emplace_back("--format");
        args.emplace_back("json");
      }
      const Run r = run_mmca(args);
      INFO("args: " << args[2] << " " << args[3] << " ... stderr: " << r.err);
      CHECK(r.code == 1);
      CHECK_THAT(r.err, Catch::Matchers::Contains("error") && Catch::Matchers::Contains(c.message));
      CHECK(r.out.empty());
    }
  }
  // A missing argument is a usage error (CLI11), exit 2.
  CHECK(run_mmca({"robot", "puma560", "fk"}).code == 2);
  CHECK(run_mmca({"robot", "puma560", "jacobian", "qn", "--frame", "elbow"}).code == 2);
}
