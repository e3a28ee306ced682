// `mmca robot`: the robot models of mmca::robots from the command line.
//
//   mmca robot puma560 fk Q [--all-frames]
//   mmca robot puma560 ik --pose T [--near Q] [--all]
//   mmca robot puma560 jacobian Q [--frame base|tool]
//   mmca robot puma560 rne Q QD QDD [--friction]
//   mmca robot puma560 inertia Q
//   mmca robot puma560 gravity Q
//   mmca robot puma560_xr4000 fk Q BASE
//   mmca robot puma560_xr4000 jacobian Q BASE
//
// Q, QD, QDD: 6 comma-separated numbers in rad, rad/s, rad/s^2 (or a named configuration qz, qr,
// qs, qn for Q); T: 16 comma-separated numbers, a 4x4 transform row-major (m); BASE: x,y,theta
// (m, m, rad). Negative first numbers are fine ("-1.2,0.3,..."). Every leaf takes
// --format text|json. JSON keys: T (4x4 nested, row-major), frames (with --all-frames),
// solutions (list of {q, branch, within_limits}), nearest ({q, branch, distance_rad}), J (6xn
// nested, rows vx vy vz wx wy wz), tau (N m), M (6x6, kg m^2), plus the inputs echoed. Friction
// is off unless --friction; the motor inertia G^2 Jm is always on. Bad input is an error on
// stderr with exit code 1.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mmca/ir/bounds.hpp"
#include "mmca/robots/robots.hpp"
#include "mmca/tools/command.hpp"

namespace {

using namespace mmca::robots;
using nlohmann::json;

struct RobotArgs {
  std::string format = "text";
  std::string q, qd, qdd, pose, near, base, frame = "base";
  bool friction = false;
  bool all = false;
  bool all_frames = false;
  std::vector<std::string> unknown;  // "mmca robot kuka fk": a robot this command does not have
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// The admissible values of each argument's items: two turns of a joint, velocities and
// accelerations well beyond the arm's, positions within a kilometre. Outside them the model's
// results are meaningless (1e200 rad gives NaN torques), so they are refused like a NaN.
mmca::ir::Bounds item_bounds(const std::string& what) {
  if (what == "QD") return {-1e3, 1e3, "rad/s"};
  if (what == "QDD") return {-1e5, 1e5, "rad/s^2"};
  if (what == "--pose" || what == "BASE") return {-1e3, 1e3, what == "BASE" ? "m, rad" : "m"};
  return {-4.0 * M_PI, 4.0 * M_PI, "rad"};  // Q, --near
}

// "WHAT: item 3: why" for the third comma-separated item of an argument.
std::string item_error(const std::string& what, std::size_t index, const std::string& why) {
  return what + ": item " + std::to_string(index) + ": " + why;
}

// "a,b,c" -> exactly n admissible numbers, or an error naming the argument and the item.
std::vector<double> parse_numbers(const std::string& text, std::size_t n, const std::string& what,
                                  const std::string& unit) {
  const mmca::ir::Bounds bounds = item_bounds(what);
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  std::size_t index = 0;
  while (std::getline(ss, item, ',')) {
    ++index;
    const std::string t = trim(item);
    if (const std::string why = mmca::ir::bounds_error(t, bounds); !why.empty())
      throw std::invalid_argument(item_error(what, index, why));
    out.push_back(*mmca::ir::parse_finite(t));
  }
  if (!text.empty() && text.back() == ',') {
    throw std::invalid_argument(what + ": trailing comma");
  }
  if (out.size() != n) {
    throw std::invalid_argument(what + ": expected " + std::to_string(n) +
                                " comma-separated numbers (" + unit + "), got " +
                                std::to_string(out.size()));
  }
  return out;
}

Vector6 parse_q(const std::string& text, const std::string& what, const std::string& unit) {
  Vector6 q;
  if (what == "Q" || what == "--near") {
    if (puma560::named_configuration(trim(text), q)) return q;
  }
  const auto v = parse_numbers(text, 6, what, unit);
  for (int i = 0; i < 6; ++i) q(i) = v[static_cast<std::size_t>(i)];
  return q;
}

Matrix4 parse_pose(const std::string& text) {
  const auto v = parse_numbers(text, 16, "--pose", "a 4x4 transform, row-major, m");
  Matrix4 t;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c)
      t(r, c) = v[4 * static_cast<std::size_t>(r) + static_cast<std::size_t>(c)];
  }
  return t;
}

Vector3 parse_base(const std::string& text) {
  const auto v = parse_numbers(text, 3, "BASE", "x m, y m, theta rad");
  return Vector3(v[0], v[1], v[2]);
}

template <typename Derived>
json to_json_matrix(const Eigen::MatrixBase<Derived>& m) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

template <typename Derived>
json to_json_vector(const Eigen::MatrixBase<Derived>& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

template <typename Derived>
void print_matrix(std::ostream& os, const Eigen::MatrixBase<Derived>& m, int indent = 2) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    os << std::string(static_cast<std::size_t>(indent), ' ');
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      os << std::setw(15) << std::setprecision(9) << (std::abs(m(r, c)) < 5e-16 ? 0.0 : m(r, c));
    }
    os << "\n";
  }
}

template <typename Derived>
std::string vec_text(const Eigen::MatrixBase<Derived>& v) {
  std::ostringstream os;
  os << std::setprecision(10) << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    os << (i ? ", " : "") << (std::abs(v(i)) < 5e-16 ? 0.0 : v(i));
  }
  os << "]";
  return os.str();
}

bool json_format(const RobotArgs& a) {
  return a.format == "json";
}

void emit(const json& j) {
  std::cout << j.dump(2) << "\n";
}

// A result printed as success is finite: anything else is an error (exit 1), never "nan".
template <typename Derived>
void require_finite(const Eigen::MatrixBase<Derived>& m, const std::string& what) {
  if (!m.allFinite())
    throw std::runtime_error("the result " + what + " is not finite for these inputs");
}

int run_fk(const RobotArgs& a) {
  const ArmModel m = make_puma560();
  ArmData d(m);
  const Vector6 q = parse_q(a.q, "Q", "rad");
  const Matrix4 t = fk(m, d, q);
  if (json_format(a)) {
    json j{{"robot", "puma560"}, {"q", to_json_vector(q)}, {"T", to_json_matrix(t)}};
    if (a.all_frames) {
      json frames = json::array();
      for (const auto& f : d.frame) frames.push_back(to_json_matrix(f));
      j["frames"] = frames;
    }
    emit(j);
    return 0;
  }
  std::cout << "puma560 forward kinematics at q = " << vec_text(q) << " rad\n"
            << "T (base <- flange, m):\n";
  print_matrix(std::cout, t);
  if (a.all_frames) {
    for (std::size_t i = 0; i < d.frame.size(); ++i) {
      std::cout << "frame " << i << ":\n";
      print_matrix(std::cout, d.frame[i]);
    }
  }
  return 0;
}

int run_ik(const RobotArgs& a) {
  const ArmModel m = make_puma560();
  const Matrix4 target = parse_pose(a.pose);
  const bool have_near = !a.near.empty();
  const Vector6 q_near = have_near ? parse_q(a.near, "--near", "rad") : Vector6::Zero();
  IkSolutions sols;
  ik(m, target, sols, have_near ? &q_near : nullptr);
  if (sols.status == IkStatus::kUnreachable || sols.status == IkStatus::kInvalidPose ||
      sols.status == IkStatus::kUnsupportedModel) {
    throw std::runtime_error("ik: " + sols.message);
  }
  if (sols.status == IkStatus::kOutsideLimits && !a.all) {
    throw std::runtime_error("ik: " + sols.message + " (--all lists them)");
  }
  IkResult nearest;
  if (have_near) ik_nearest(m, target, q_near, sols, nearest);
  if (json_format(a)) {
    json list = json::array();
    for (int i = 0; i < sols.count; ++i) {
      const IkSolution& s = sols.solutions[static_cast<std::size_t>(i)];
      if (!s.within_limits && !a.all) continue;
      list.push_back(json{{"q", to_json_vector(s.q)},
                          {"branch", s.branch.name()},
                          {"within_limits", s.within_limits}});
    }
    json j{{"robot", "puma560"},
           {"T", to_json_matrix(target)},
           {"status", to_string(sols.status)},
           {"wrist_singular", sols.wrist_singular},
           {"solutions", list}};
    if (have_near && nearest.status == IkStatus::kOk) {
      j["nearest"] = json{{"q", to_json_vector(nearest.q)},
                          {"branch", nearest.branch.name()},
                          {"distance_rad", nearest.distance_rad}};
    }
    emit(j);
  } else {
    std::cout << "puma560 inverse kinematics: " << to_string(sols.status)
              << (sols.wrist_singular ? " (wrist singular: theta4 taken from the reference)" : "")
              << "\n";
    for (int i = 0; i < sols.count; ++i) {
      const IkSolution& s = sols.solutions[static_cast<std::size_t>(i)];
      if (!s.within_limits && !a.all) continue;
      std::cout << "  " << std::left << std::setw(18) << s.branch.name() << std::right
                << " q = " << vec_text(s.q) << " rad"
                << (s.within_limits ? "" : "  (outside joint limits)") << "\n";
    }
    if (have_near && nearest.status == IkStatus::kOk) {
      std::cout << "nearest to " << vec_text(q_near) << ": " << nearest.branch.name()
                << " q = " << vec_text(nearest.q) << " rad (distance " << nearest.distance_rad
                << " rad)\n";
    }
  }
  if (sols.status == IkStatus::kOutsideLimits) {
    std::cerr << "mmca robot: error: ik: " << sols.message << "\n";
    return mmca::tools::kExitErrors;
  }
  return 0;
}

int run_jacobian(const RobotArgs& a) {
  const ArmModel m = make_puma560();
  ArmData d(m);
  const Vector6 q = parse_q(a.q, "Q", "rad");
  const JacobianFrame frame = a.frame == "tool" ? JacobianFrame::kTool : JacobianFrame::kBase;
  const Matrix6 j = jacobian(m, d, q, frame);
  const SingularityMeasures s = singularity_measures(j);
  if (json_format(a)) {
    emit(json{{"robot", "puma560"},
              {"q", to_json_vector(q)},
              {"frame", a.frame},
              {"J", to_json_matrix(j)},
              {"manipulability", s.manipulability},
              {"sigma_min", s.sigma_min},
              {"sigma_max", s.sigma_max},
              {"condition_number",
               std::isfinite(s.condition_number) ? json(s.condition_number) : json(nullptr)}});
    return 0;
  }
  std::cout << "puma560 Jacobian (" << a.frame << " frame) at q = " << vec_text(q)
            << " rad; rows vx vy vz (m/s) wx wy wz (rad/s):\n";
  print_matrix(std::cout, j);
  std::cout << "manipulability " << s.manipulability << ", sigma_min " << s.sigma_min
            << ", condition number " << s.condition_number << "\n";
  return 0;
}

int run_rne(const RobotArgs& a) {
  const ArmModel m = make_puma560();
  ArmData d(m);
  const Vector6 q = parse_q(a.q, "Q", "rad");
  const Vector6 qd = parse_q(a.qd, "QD", "rad/s");
  const Vector6 qdd = parse_q(a.qdd, "QDD", "rad/s^2");
  DynamicsOptions opt;
  opt.friction = a.friction;
  const Vector6 tau = rne(m, d, q, qd, qdd, opt);
  require_finite(tau, "tau");
  if (json_format(a)) {
    emit(json{{"robot", "puma560"},
              {"q", to_json_vector(q)},
              {"qd", to_json_vector(qd)},
              {"qdd", to_json_vector(qdd)},
              {"friction", a.friction},
              {"tau", to_json_vector(tau)}});
    return 0;
  }
  std::cout << "puma560 inverse dynamics (g = 9.81 m/s^2 along -z, motor inertia on, friction "
            << (a.friction ? "on" : "off") << ")\ntau = " << vec_text(tau) << " N m\n";
  return 0;
}

int run_inertia(const RobotArgs& a) {
  const ArmModel m = make_puma560();
  ArmData d(m);
  const Vector6 q = parse_q(a.q, "Q", "rad");
  const Matrix6 mq = inertia(m, d, q);
  require_finite(mq, "M");
  if (json_format(a)) {
    emit(json{{"robot", "puma560"}, {"q", to_json_vector(q)}, {"M", to_json_matrix(mq)}});
    return 0;
  }
  std::cout << "puma560 joint-space inertia M (kg m^2, motor inertia G^2 Jm included) at q = "
            << vec_text(q) << " rad:\n";
  print_matrix(std::cout, mq);
  return 0;
}

int run_gravity(const RobotArgs& a) {
  const ArmModel m = make_puma560();
  ArmData d(m);
  const Vector6 q = parse_q(a.q, "Q", "rad");
  const Vector6 g = gravity_torque(m, d, q);
  require_finite(g, "tau");
  if (json_format(a)) {
    emit(json{{"robot", "puma560"}, {"q", to_json_vector(q)}, {"tau", to_json_vector(g)}});
    return 0;
  }
  std::cout << "puma560 gravity load (g = 9.81 m/s^2 along -z) at q = " << vec_text(q)
            << " rad:\ntau = " << vec_text(g) << " N m\n";
  return 0;
}

int run_platform(const RobotArgs& a, bool want_jacobian) {
  const PlatformModel p = make_puma560_xr4000();
  PlatformData d(p);
  const Vector6 q = parse_q(a.q, "Q", "rad");
  const Vector3 base = parse_base(a.base);
  const Matrix4 t = fk(p, d, base, q);
  require_finite(t, "T");
  if (want_jacobian) jacobian(p, d, base, q);
  if (json_format(a)) {
    json j{{"robot", "puma560_xr4000"},
           {"q", to_json_vector(q)},
           {"base_pose", to_json_vector(base)},
           {"T2", to_json_matrix(p.base().mount())},
           {"T", to_json_matrix(t)}};
    if (want_jacobian) j["J"] = to_json_matrix(d.jacobian);
    emit(j);
    return 0;
  }
  std::cout << "puma560 on the XR4000 at base pose " << vec_text(base)
            << " (m, m, rad), q = " << vec_text(q) << " rad\nT (world <- flange, m) = T1 T2 T3:\n";
  print_matrix(std::cout, t);
  if (want_jacobian) {
    std::cout << "J (world frame; columns x y theta q1..q6; rows vx vy vz wx wy wz):\n";
    print_matrix(std::cout, d.jacobian);
  }
  return 0;
}

void add_format(CLI::App* app, RobotArgs& a) {
  app->add_option("--format", a.format, "output format")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
}

mmca::tools::CommandAction setup(CLI::App& robot) {
  auto args = std::make_shared<RobotArgs>();
  RobotArgs& a = *args;
  // Not require_subcommand: an unknown robot name is caught by ROBOT and named in the error.
  robot.require_subcommand(0, 1);
  robot.add_option("ROBOT", a.unknown, "puma560 or puma560_xr4000, then what to compute");

  CLI::App* puma = robot.add_subcommand("puma560", "the Puma 560 arm (Corke's p560, d1 = 0)");
  puma->require_subcommand(1);
  CLI::App* fk_cmd = puma->add_subcommand("fk", "forward kinematics: T (base <- flange)");
  fk_cmd->add_option("Q", a.q, "6 joint angles, rad, comma-separated (or qz qr qs qn)")->required();
  fk_cmd->add_flag("--all-frames", a.all_frames, "also print every intermediate frame");
  add_format(fk_cmd, a);

  CLI::App* ik_cmd = puma->add_subcommand("ik", "closed-form inverse kinematics: all 8 branches");
  ik_cmd->add_option("--pose", a.pose, "target T, 16 numbers row-major (m)")->required();
  ik_cmd->add_option("--near", a.near, "reference configuration Q: also report the nearest");
  ik_cmd->add_flag("--all", a.all, "also list solutions outside the joint limits");
  add_format(ik_cmd, a);

  CLI::App* jac_cmd = puma->add_subcommand("jacobian", "geometric Jacobian of the flange");
  jac_cmd->add_option("Q", a.q, "6 joint angles, rad")->required();
  jac_cmd->add_option("--frame", a.frame, "base or tool")
      ->check(CLI::IsMember({"base", "tool"}))
      ->capture_default_str();
  add_format(jac_cmd, a);

  CLI::App* rne_cmd = puma->add_subcommand("rne", "inverse dynamics (recursive Newton-Euler)");
  rne_cmd->add_option("Q", a.q, "6 joint angles, rad")->required();
  rne_cmd->add_option("QD", a.qd, "6 joint velocities, rad/s")->required();
  rne_cmd->add_option("QDD", a.qdd, "6 joint accelerations, rad/s^2")->required();
  rne_cmd->add_flag("--friction", a.friction, "include viscous and Coulomb friction");
  add_format(rne_cmd, a);

  CLI::App* m_cmd = puma->add_subcommand("inertia", "joint-space inertia matrix M(q)");
  m_cmd->add_option("Q", a.q, "6 joint angles, rad")->required();
  add_format(m_cmd, a);

  CLI::App* g_cmd = puma->add_subcommand("gravity", "gravity load g(q)");
  g_cmd->add_option("Q", a.q, "6 joint angles, rad")->required();
  add_format(g_cmd, a);

  CLI::App* plat = robot.add_subcommand("puma560_xr4000", "the Puma 560 on the Nomad XR4000");
  plat->require_subcommand(1);
  CLI::App* pfk = plat->add_subcommand("fk", "world <- flange from joints and base pose");
  pfk->add_option("Q", a.q, "6 joint angles, rad")->required();
  pfk->add_option("BASE", a.base, "base pose x,y,theta (m, m, rad)")->required();
  add_format(pfk, a);
  CLI::App* pjac = plat->add_subcommand("jacobian", "6x9 Jacobian in the world frame");
  pjac->add_option("Q", a.q, "6 joint angles, rad")->required();
  pjac->add_option("BASE", a.base, "base pose x,y,theta (m, m, rad)")->required();
  add_format(pjac, a);

  return [args, fk_cmd, ik_cmd, jac_cmd, rne_cmd, m_cmd, g_cmd, pfk, pjac]() -> int {
    const RobotArgs& r = *args;
    if (fk_cmd->parsed()) return run_fk(r);
    if (ik_cmd->parsed()) return run_ik(r);
    if (jac_cmd->parsed()) return run_jacobian(r);
    if (rne_cmd->parsed()) return run_rne(r);
    if (m_cmd->parsed()) return run_inertia(r);
    if (g_cmd->parsed()) return run_gravity(r);
    if (pfk->parsed()) return run_platform(r, false);
    if (pjac->parsed()) return run_platform(r, true);
    std::cerr << "mmca robot: error: "
              << (r.unknown.empty() ? std::string("a robot is required")
                                    : "no robot named '" + r.unknown.front() + "'")
              << " (known: puma560, puma560_xr4000; see 'mmca help robot')\n";
    return mmca::tools::kExitUsage;
  };
}

const bool registered = mmca::tools::register_command(
    {"robot", "robot models: Puma 560 and XR4000 kinematics and dynamics", setup});

}  // namespace
