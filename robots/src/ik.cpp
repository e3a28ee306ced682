// Closed-form Puma 560 inverse kinematics (Paul & Zhang 1986). See ik.hpp for the branch labels
// and the behaviour at the wrist singularity; the derivation is in docs/robots.md.
#include "mmca/robots/ik.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "fast_trig.hpp"
#include "internal.hpp"

namespace mmca::robots {

namespace {

using detail::kPi;
constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kLimitTolerance = 1e-9;   // rad: a solution this close to a limit is on it
constexpr double kReachTolerance = 1e-12;  // relative slack on the law of cosines
constexpr double kRigidTolerance = 1e-6;   // orthonormality of the target's rotation

double wrap(double a) {  // to (-pi, pi]; the angles here are within a few turns
  if (std::abs(a) > 8 * kPi) a = std::remainder(a, kTwoPi);
  while (a > kPi) a -= kTwoPi;
  while (a <= -kPi) a += kTwoPi;
  return a;
}

// The representative theta + 2 pi k within [lo, hi] nearest ref; false if there is none.
bool fit_into_limits(double theta, double lo, double hi, double ref, double& out) {
  bool found = false;
  double best = 0;
  for (int k = -2; k <= 2; ++k) {
    double v = theta + kTwoPi * k;
    if (v < lo - kLimitTolerance || v > hi + kLimitTolerance) continue;
    v = std::min(std::max(v, lo), hi);
    if (!found || std::abs(v - ref) < std::abs(best - ref)) {
      best = v;
      found = true;
    }
  }
  if (found) out = best;
  return found;
}

bool close(double a, double b) {
  return std::abs(a - b) <= 1e-12;
}

bool has_puma_structure(const ArmModel& m, std::string& why) {
  const double alphas[kArmDof] = {kPi / 2, 0, -kPi / 2, kPi / 2, -kPi / 2, 0};
  for (int i = 0; i < kArmDof; ++i) {
    if (!close(m.link(i).dh.alpha_rad, alphas[i])) {
      why = "link " + std::to_string(i + 1) + " twist differs from the Puma's";
      return false;
    }
  }
  const DhLink& l1 = m.link(0).dh;
  const DhLink& l2 = m.link(1).dh;
  const DhLink& l4 = m.link(3).dh;
  const DhLink& l5 = m.link(4).dh;
  const DhLink& l6 = m.link(5).dh;
  if (!close(l1.a_m, 0) || !close(l4.a_m, 0) || !close(l5.a_m, 0) || !close(l6.a_m, 0) ||
      !close(l5.d_m, 0)) {
    why = "a1, a4, a5, a6 and d5 must be 0 for a spherical wrist and the Puma's shoulder";
    return false;
  }
  if (!(l2.a_m > 0)) {
    why = "a2 must be positive";
    return false;
  }
  return true;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// R = Rz(theta) Rx(alpha) of one DH link, from cos/sin of theta and alpha.
Matrix3 link_rotation(double c, double s, double ca, double sa) {
  Matrix3 r;
  r << c, -s * ca, s * sa, s, c * ca, -c * sa, 0, sa, ca;
  return r;
}

}  // namespace

std::string IkBranch::name() const {
  std::string n = arm == ArmSide::kLeft ? "left" : "right";
  n += elbow == Elbow::kUp ? "-up" : "-down";
  n += wrist == Wrist::kNoFlip ? "-noflip" : "-flip";
  return n;
}

int IkBranch::index() const {
  return (arm == ArmSide::kRight ? 4 : 0) + (elbow == Elbow::kDown ? 2 : 0) +
         (wrist == Wrist::kFlip ? 1 : 0);
}

std::string to_string(IkStatus status) {
  switch (status) {
    case IkStatus::kOk:
      return "ok";
    case IkStatus::kUnreachable:
      return "unreachable";
    case IkStatus::kOutsideLimits:
      return "outside joint limits";
    case IkStatus::kInvalidPose:
      return "invalid pose";
    case IkStatus::kUnsupportedModel:
      return "unsupported model";
  }
  return "unknown";
}

namespace {

// The model has the Puma's structure and the target is a rigid transform; otherwise `out` says
// why not.
bool ik_input_ok(const ArmModel& model, const Matrix4& target, IkSolutions& out) {
  std::string why;
  if (!has_puma_structure(model, why)) {
    out.status = IkStatus::kUnsupportedModel;
    out.message = "closed-form IK needs the Puma's structure: " + why;
    return false;
  }
  const double rigid_error = detail::rigid_error(target);
  if (!(rigid_error <= kRigidTolerance)) {
    out.status = IkStatus::kInvalidPose;
    out.message =
        "the target is not a rigid transform (finite, orthonormal rotation with det 1, "
        "last row 0 0 0 1; error " +
        fmt(rigid_error) + ")";
    return false;
  }
  return true;
}

// The first three joints of the four (arm, elbow) branches, k = 2 arm + elbow: theta1 (and its
// cosine and sine) per arm, theta2 and theta3 per branch, and sin/cos of theta2 + theta3.
struct ArmAngles {
  double th1[2], th2[4], th3[4];
  double c1[2], s1[2];
  Eigen::Array4d s23, c23;
};

// The wrist's three joints of one (arm, elbow) branch, noflip (theta5 >= 0).
struct WristAngles {
  double w4 = 0, w5 = 0, w6 = 0;
  bool singular = false;
};

// Position: theta1..3 from the wrist centre of the flange pose T06 (rotation r06); false, with
// `out` saying why, when the wrist centre is out of reach.
bool solve_arm(const ArmModel& model, const Matrix4& t06, const Matrix3& r06, ArmAngles& a,
               IkSolutions& out) {
  const DhLink& l1 = model.link(0).dh;
  const DhLink& l2 = model.link(1).dh;
  const DhLink& l3 = model.link(2).dh;
  const DhLink& l4 = model.link(3).dh;
  const DhLink& l6 = model.link(5).dh;

  // Wrist centre (origin of frames 4, 5), relative to frame 1's origin on the shoulder axis.
  const Vector3 pw = t06.block<3, 1>(0, 3) - l6.d_m * r06.col(2) - Vector3(0, 0, l1.d_m);
  const double shoulder_offset = l2.d_m + l3.d_m;  // along z1 = z2
  const double a2 = l2.a_m;
  const double forearm = std::sqrt(l3.a_m * l3.a_m + l4.d_m * l4.d_m);  // elbow to wrist centre
  const double phi = std::atan2(l4.d_m, l3.a_m);

  const double rho2 = pw.x() * pw.x() + pw.y() * pw.y();
  double r2 = rho2 - shoulder_offset * shoulder_offset;
  if (r2 < 0) {
    if (r2 < -kReachTolerance * (shoulder_offset * shoulder_offset + 1e-300)) {
      out.status = IkStatus::kUnreachable;
      out.message = "unreachable: the wrist centre is " + fmt(std::sqrt(rho2)) +
                    " m from the shoulder axis, closer than the shoulder offset " +
                    fmt(std::abs(shoulder_offset)) + " m";
      return false;
    }
    r2 = 0;
  }
  const double horizontal = std::sqrt(r2);
  const double vertical = pw.z();
  const double k_cos =
      (r2 + vertical * vertical - a2 * a2 - forearm * forearm) / (2 * a2 * forearm);
  if (std::abs(k_cos) > 1 + kReachTolerance) {
    out.status = IkStatus::kUnreachable;
    out.message = "unreachable: the wrist centre is " + fmt(std::sqrt(r2 + vertical * vertical)) +
                  " m from the shoulder, outside the arm's reach [" + fmt(std::abs(a2 - forearm)) +
                  ", " + fmt(a2 + forearm) + "] m";
    return false;
  }
  // psi = theta3 + phi = +-acos(K); its sine and cosine are known without trigonometry.
  const double cpsi = std::min(1.0, std::max(-1.0, k_cos));
  const double spsi = std::sqrt(std::max(0.0, 1 - cpsi * cpsi));
  const double acos_k = std::atan2(spsi, cpsi);
  // theta2 = atan2(vertical, x) - atan2(L sin psi, a2 + L cos psi); the second term is odd in psi.
  const double beta = std::atan2(forearm * spsi, a2 + forearm * cpsi);
  const double gamma = std::atan2(pw.y(), pw.x());

  // Per (arm, elbow): theta1..3, and theta2 + theta3 for R03 = Rz(t1) Rx(a1) Rz(t2 + t3) Rx(a3)
  // (alpha2 = 0 merges the two middle rotations).
  Eigen::Array4d th23;
  for (int arm = 0; arm < 2; ++arm) {  // 0 left (x1 < 0), 1 right (x1 > 0)
    const double x = arm == 1 ? horizontal : -horizontal;
    a.th1[arm] = gamma - std::atan2(-shoulder_offset, x);
    // (px, py) = Rz(theta1) (x, -offset), so cos/sin theta1 follow algebraically.
    const double inv = rho2 > 0 ? 1.0 / rho2 : 0.0;
    a.c1[arm] = (pw.x() * x - pw.y() * shoulder_offset) * inv;
    a.s1[arm] = (pw.y() * x + pw.x() * shoulder_offset) * inv;
    if (rho2 <= 0) {  // the wrist centre on the shoulder axis (only with no shoulder offset)
      a.c1[arm] = std::cos(a.th1[arm]);
      a.s1[arm] = std::sin(a.th1[arm]);
    }
    const double elevation = std::atan2(vertical, x);
    for (int elbow = 0; elbow < 2; ++elbow) {  // 0 up, 1 down
      // Elbow up <=> sign(x) sin(psi) < 0 (see docs/robots.md).
      const bool up = elbow == 0;
      const double sign = ((arm == 1) == up) ? -1.0 : 1.0;
      const int k = arm * 2 + elbow;
      a.th3[k] = sign * acos_k - phi;
      a.th2[k] = elevation - sign * beta;
      th23(k) = a.th2[k] + a.th3[k];
    }
  }
  detail::fast_sincos(th23, a.s23, a.c23);
  return true;
}

// Orientation: R36 = Rz(theta4) Ry(-theta5) Rz(theta6), noflip. At the wrist singularity
// (theta5 = 0 or pi) only theta4 +- theta6 is determined: theta4 is kept at ref4.
WristAngles solve_wrist(const Matrix3& r36, double ref4) {
  WristAngles w;
  const double sb = std::sqrt(r36(0, 2) * r36(0, 2) + r36(1, 2) * r36(1, 2));
  w.singular = sb < kWristSingularTolerance;
  if (w.singular) {
    w.w4 = ref4;
    if (r36(2, 2) > 0) {  // theta5 = 0: R36 = Rz(theta4 + theta6)
      w.w5 = 0;
      w.w6 = std::atan2(r36(1, 0), r36(0, 0)) - w.w4;
    } else {  // theta5 = pi: R36 = Rz(theta4 - theta6) Ry(pi)
      w.w5 = kPi;
      w.w6 = w.w4 - std::atan2(-r36(0, 1), r36(1, 1));
    }
  } else {
    w.w4 = std::atan2(-r36(1, 2), -r36(0, 2));
    w.w5 = std::atan2(sb, r36(2, 2));
    w.w6 = std::atan2(-r36(2, 1), r36(2, 0));
  }
  return w;
}

// The two solutions (noflip, flip) of branch k, in joint coordinates fitted into the limits
// nearest `ref`; returns how many of them are within the limits.
int store_branch(const ArmModel& model, const ArmAngles& a, int k, const WristAngles& w,
                 const Vector6& ref, IkSolutions& out) {
  const int arm = k / 2;
  const bool right = arm == 1;
  const bool up = k % 2 == 0;
  int within = 0;
  for (int wrist = 0; wrist < 2; ++wrist) {
    // Flip: (theta4 + pi, -theta5, theta6 + pi) gives the same R36.
    const double thetas[kArmDof] = {a.th1[arm],
                                    a.th2[k],
                                    a.th3[k],
                                    wrist == 0 ? w.w4 : w.w4 + kPi,
                                    wrist == 0 ? w.w5 : -w.w5,
                                    wrist == 0 ? w.w6 : (w.singular ? w.w6 - kPi : w.w6 + kPi)};
    IkSolution& sol =
        out.solutions[2 * static_cast<std::size_t>(k) + static_cast<std::size_t>(wrist)];
    sol.branch = IkBranch{right ? ArmSide::kRight : ArmSide::kLeft, up ? Elbow::kUp : Elbow::kDown,
                          wrist == 0 ? Wrist::kNoFlip : Wrist::kFlip};
    sol.within_limits = true;
    for (int j = 0; j < kArmDof; ++j) {
      const JointLimit& lim = model.link(j).limit;
      const double qj = wrap(thetas[j] - model.link(j).dh.offset_rad);
      double fitted = qj;
      if (!fit_into_limits(qj, lim.lower_rad, lim.upper_rad, ref(j), fitted)) {
        sol.within_limits = false;
      }
      sol.q(j) = fitted;
    }
    if (sol.within_limits) ++within;
  }
  return within;
}

}  // namespace

const IkSolutions& ik(const ArmModel& model, const Matrix4& target, IkSolutions& out,
                      const Vector6* q_ref) {
  out.count = 0;
  out.wrist_singular = false;
  out.message.clear();
  if (!ik_input_ok(model, target, out)) return out;
  Vector6 ref = q_ref != nullptr ? *q_ref : Vector6::Zero();
  if (!ref.allFinite()) ref.setZero();

  // The flange in frame 0: T06 = base^-1 T tool^-1.
  Matrix4 t06 = target;
  if (!model.base_is_identity()) t06 = (inverse_transform(model.base()) * t06).eval();
  if (!model.tool_is_identity()) t06 = (t06 * inverse_transform(model.tool())).eval();
  const Matrix3 r06 = t06.topLeftCorner<3, 3>();
  ArmAngles a;
  if (!solve_arm(model, t06, r06, a, out)) return out;

  const double ca1 = model.cos_alpha(0), sa1 = model.sin_alpha(0);
  const double ca3 = model.cos_alpha(2), sa3 = model.sin_alpha(2);
  const double ref4 = ref(3) + model.link(3).dh.offset_rad;
  int within = 0;
  for (int k = 0; k < 4; ++k) {
    const int arm = k / 2;
    // R03 = Rz(theta1) Rx(alpha1) Rz(theta23) Rx(alpha3); R36 = R03^T R06.
    const Matrix3 r01 = link_rotation(a.c1[arm], a.s1[arm], ca1, sa1);
    const Matrix3 r13 = link_rotation(a.c23(k), a.s23(k), ca3, sa3);
    const Matrix3 r03 = r01 * r13;
    const Matrix3 r36 = r03.transpose() * r06;
    const WristAngles w = solve_wrist(r36, ref4);
    if (w.singular) out.wrist_singular = true;
    within += store_branch(model, a, k, w, ref, out);
  }
  out.count = 8;
  if (within == 0) {
    out.status = IkStatus::kOutsideLimits;
    out.message = "the pose is reachable, but none of its 8 solutions is within the joint limits";
  } else {
    out.status = IkStatus::kOk;
  }
  return out;
}

IkStatus ik_nearest(const ArmModel& model, const Matrix4& target, const Vector6& q_near,
                    IkSolutions& work, IkResult& out) {
  if (!q_near.allFinite()) {
    out.status = IkStatus::kInvalidPose;
    out.message = "the reference configuration q_near must be 6 finite numbers";
    return out.status;
  }
  ik(model, target, work, &q_near);
  out.status = work.status;
  out.wrist_singular = work.wrist_singular;
  out.message.clear();
  if (work.status != IkStatus::kOk) {
    out.message = work.message;
    return out.status;
  }
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < work.count; ++i) {
    const IkSolution& s = work.solutions[static_cast<std::size_t>(i)];
    if (!s.within_limits) continue;
    const double d = (s.q - q_near).norm();
    if (d < best) {
      best = d;
      out.q = s.q;
      out.branch = s.branch;
    }
  }
  out.distance_rad = best;
  return out.status;
}

IkResult ik_nearest(const ArmModel& model, const Matrix4& target, const Vector6& q_near) {
  IkSolutions work;
  IkResult result;
  ik_nearest(model, target, q_near, work, result);
  return result;
}

}  // namespace mmca::robots
