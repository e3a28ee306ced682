// Closed-form Puma 560 inverse kinematics (Paul & Zhang 1986). See ik.hpp for the branch labels
// and the behaviour at the wrist singularity; the derivation is in docs/robots.md.
#include "mmca/robots/ik.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace mmca::robots {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kLimitTolerance = 1e-9;   // rad: a solution this close to a limit is on it
constexpr double kReachTolerance = 1e-12;  // relative slack on the law of cosines
constexpr double kRigidTolerance = 1e-6;   // orthonormality of the target's rotation

double wrap(double a) {  // to (-pi, pi]
  a = std::remainder(a, kTwoPi);
  if (a <= -kPi) a += kTwoPi;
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

bool is_rigid(const Matrix4& t, double& error) {
  if (!t.allFinite()) {
    error = std::numeric_limits<double>::infinity();
    return false;
  }
  const Matrix3 r = t.topLeftCorner<3, 3>();
  error = (r.transpose() * r - Matrix3::Identity()).cwiseAbs().maxCoeff();
  error = std::max(error, (t.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff());
  error = std::max(error, std::abs(r.determinant() - 1));
  return error <= kRigidTolerance;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// R = Rz(theta) Rx(alpha) of one DH link.
Matrix3 link_rotation(double theta, double ca, double sa) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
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

const IkSolutions& ik(const ArmModel& model, const Matrix4& target, IkSolutions& out,
                      const Vector6* q_ref) {
  out.count = 0;
  out.wrist_singular = false;
  out.message.clear();
  std::string why;
  if (!has_puma_structure(model, why)) {
    out.status = IkStatus::kUnsupportedModel;
    out.message = "closed-form IK needs the Puma's structure: " + why;
    return out;
  }
  double rigid_error = 0;
  if (!is_rigid(target, rigid_error)) {
    out.status = IkStatus::kInvalidPose;
    out.message =
        "the target is not a rigid transform (finite, orthonormal rotation with det 1, "
        "last row 0 0 0 1; error " +
        fmt(rigid_error) + ")";
    return out;
  }
  Vector6 ref = q_ref != nullptr ? *q_ref : Vector6::Zero();
  if (!ref.allFinite()) ref.setZero();

  // The flange in frame 0: T06 = base^-1 T tool^-1.
  const Matrix4 t06 = inverse_transform(model.base()) * target * inverse_transform(model.tool());
  const Matrix3 r06 = t06.topLeftCorner<3, 3>();
  const DhLink& l1 = model.link(0).dh;
  const DhLink& l2 = model.link(1).dh;
  const DhLink& l3 = model.link(2).dh;
  const DhLink& l4 = model.link(3).dh;
  const DhLink& l6 = model.link(5).dh;

  // Wrist centre (origin of frames 4, 5), relative to frame 1's origin on the shoulder axis.
  const Vector3 pw = t06.block<3, 1>(0, 3) - l6.d_m * r06.col(2) - Vector3(0, 0, l1.d_m);
  const double shoulder_offset = l2.d_m + l3.d_m;  // along z1 = z2
  const double a2 = l2.a_m;
  const double forearm = std::hypot(l3.a_m, l4.d_m);  // elbow to wrist centre
  const double phi = std::atan2(l4.d_m, l3.a_m);

  double r2 = pw.x() * pw.x() + pw.y() * pw.y() - shoulder_offset * shoulder_offset;
  if (r2 < 0) {
    if (r2 < -kReachTolerance * (shoulder_offset * shoulder_offset + 1e-300)) {
      out.status = IkStatus::kUnreachable;
      out.message = "unreachable: the wrist centre is " +
                    fmt(std::sqrt(pw.x() * pw.x() + pw.y() * pw.y())) +
                    " m from the shoulder axis, closer than the shoulder offset " +
                    fmt(std::abs(shoulder_offset)) + " m";
      return out;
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
    return out;
  }
  const double acos_k = std::acos(std::min(1.0, std::max(-1.0, k_cos)));

  int within = 0;
  for (int arm = 0; arm < 2; ++arm) {  // 0 left (x1 < 0), 1 right (x1 > 0)
    const double x = arm == 1 ? horizontal : -horizontal;
    const double th1 = std::atan2(pw.y(), pw.x()) - std::atan2(-shoulder_offset, x);
    for (int elbow = 0; elbow < 2; ++elbow) {  // 0 up, 1 down
      // Elbow up <=> sign(x) sin(psi) < 0 with psi = theta3 + phi (see docs/robots.md).
      const bool right = arm == 1;
      const bool up = elbow == 0;
      const double psi = (right == up) ? -acos_k : acos_k;
      const double th3 = psi - phi;
      const double th2 = std::atan2(vertical, x) -
                         std::atan2(forearm * std::sin(psi), a2 + forearm * std::cos(psi));

      // The wrist: R36 = R03^T R06 = Rz(theta4) Ry(-theta5) Rz(theta6).
      const Matrix3 r03 = link_rotation(th1, model.cos_alpha(0), model.sin_alpha(0)) *
                          link_rotation(th2, model.cos_alpha(1), model.sin_alpha(1)) *
                          link_rotation(th3, model.cos_alpha(2), model.sin_alpha(2));
      const Matrix3 r36 = r03.transpose() * r06;
      const double sb = std::hypot(r36(0, 2), r36(1, 2));
      for (int wrist = 0; wrist < 2; ++wrist) {  // 0 noflip (theta5 >= 0), 1 flip
        double th4 = 0;
        double th5 = 0;
        double th6 = 0;
        const double ref4 = ref(3) + model.link(3).dh.offset_rad;
        if (sb < kWristSingularTolerance) {
          out.wrist_singular = true;
          th4 = ref4 + (wrist == 1 ? kPi : 0.0);
          if (r36(2, 2) > 0) {  // theta5 = 0: R36 = Rz(theta4 + theta6)
            th5 = 0;
            th6 = std::atan2(r36(1, 0), r36(0, 0)) - th4;
          } else {  // theta5 = pi: R36 = Rz(theta4 - theta6) Ry(pi)
            th5 = wrist == 1 ? -kPi : kPi;
            th6 = th4 - std::atan2(-r36(0, 1), r36(1, 1));
          }
        } else if (wrist == 0) {  // sin(-theta5) < 0
          th4 = std::atan2(-r36(1, 2), -r36(0, 2));
          th5 = std::atan2(sb, r36(2, 2));
          th6 = std::atan2(-r36(2, 1), r36(2, 0));
        } else {
          th4 = std::atan2(r36(1, 2), r36(0, 2));
          th5 = -std::atan2(sb, r36(2, 2));
          th6 = std::atan2(r36(2, 1), -r36(2, 0));
        }
        const double thetas[kArmDof] = {th1, th2, th3, th4, th5, th6};
        IkSolution& sol = out.solutions[static_cast<std::size_t>(arm * 4 + elbow * 2 + wrist)];
        sol.branch =
            IkBranch{right ? ArmSide::kRight : ArmSide::kLeft, up ? Elbow::kUp : Elbow::kDown,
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
    }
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
