#include "mmca/robots/kinematics.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "fast_trig.hpp"
#include "internal.hpp"

namespace mmca::robots {

using detail::check_finite;

// Each link post-multiplies the running frame T = [x y z p] by A = Rz(theta) Tz(d) Tx(a) Rx(alpha).
// Written column by column it needs no 4x4 product:
//   x' = c x + s y,   y' = -s x + c y,            (Rz)
//   p' = p + d z + a x',                            (Tz, Tx)
//   y'' = ca y' + sa z,   z'' = -sa y' + ca z.      (Rx)
// Twists of 0 and +-pi/2 (every Puma link) make the Rx step a signed swap; the branch on the twist
// is the same at every call and so costs nothing.
namespace {

const Matrix4& fk_impl(const ArmModel& model, ArmData& data, const Vector6& q,
                       const Matrix4* world_from_model) {
  check_finite(q, "fk: q");
  Eigen::Array<double, kArmDof, 1> theta;
  for (int i = 0; i < kArmDof; ++i) theta(i) = q(i) + model.link(i).dh.offset_rad;
  Eigen::Array<double, kArmDof, 1> sin_t;
  Eigen::Array<double, kArmDof, 1> cos_t;
  detail::fast_sincos(theta, sin_t, cos_t);

  // The running frame lives in registers (x, y, z, p); each frame is stored, never reloaded
  // (reloading just-stored columns stalls store forwarding).
  const Matrix4& start = world_from_model == nullptr ? model.base() : data.frame[0];
  if (world_from_model != nullptr) data.frame[0].noalias() = *world_from_model * model.base();
  Vector3 x = start.block<3, 1>(0, 0);
  Vector3 y = start.block<3, 1>(0, 1);
  Vector3 z = start.block<3, 1>(0, 2);
  Vector3 p = start.block<3, 1>(0, 3);
  if (world_from_model == nullptr) data.frame[0] = model.base();
  for (int i = 0; i < kArmDof; ++i) {
    const DhLink& dh = model.link(i).dh;
    const double c = cos_t(i);
    const double s = sin_t(i);
    const Vector3 xr = c * x + s * y;
    const Vector3 yr = c * y - s * x;
    if (dh.d_m != 0) p += dh.d_m * z;
    if (dh.a_m != 0) p += dh.a_m * xr;
    x = xr;
    switch (model.twist_kind(i)) {
      case TwistKind::kZero:
        y = yr;
        break;
      case TwistKind::kPlusHalfPi:  // y'' = z, z'' = -y'
        y = z;
        z = -yr;
        break;
      case TwistKind::kMinusHalfPi:  // y'' = -z, z'' = y'
        y = -z;
        z = yr;
        break;
      case TwistKind::kGeneral: {
        const double ca = model.cos_alpha(i);
        const double sa = model.sin_alpha(i);
        y = ca * yr + sa * z;
        z = ca * z - sa * yr;
        break;
      }
    }
    Matrix4& f = data.frame[static_cast<std::size_t>(i) + 1];
    f.block<3, 1>(0, 0) = x;
    f.block<3, 1>(0, 1) = y;
    f.block<3, 1>(0, 2) = z;
    f.block<3, 1>(0, 3) = p;  // row 3 stays (0 0 0 1), as the ArmData constructor set it
  }
  Matrix4& ee = data.ee;
  if (model.tool_is_identity()) {
    ee.block<3, 1>(0, 0) = x;
    ee.block<3, 1>(0, 1) = y;
    ee.block<3, 1>(0, 2) = z;
    ee.block<3, 1>(0, 3) = p;
  } else {  // [R p] [Rt pt] = [R Rt, R pt + p]
    const Matrix4& t = model.tool();
    for (int c = 0; c < 4; ++c) {
      Vector3 col = t(0, c) * x + t(1, c) * y + t(2, c) * z;
      if (c == 3) col += p;
      ee.block<3, 1>(0, c) = col;
    }
  }
  ee.row(3) << 0, 0, 0, 1;
  return data.ee;
}

}  // namespace

const Matrix4& fk(const ArmModel& model, ArmData& data, const Vector6& q,
                  const Matrix4& world_from_model) {
  return fk_impl(model, data, q, &world_from_model);
}

const Matrix4& fk(const ArmModel& model, ArmData& data, const Vector6& q) {
  return fk_impl(model, data, q, nullptr);
}

// Column i of the geometric Jacobian: joint i+1 turns about z of frame i through its origin o_i,
// so it moves the tool point p_e with v = z_i x (p_e - o_i) and turns it with w = z_i.
const Matrix6& jacobian_from_frames(const ArmModel& /*model*/, ArmData& data, JacobianFrame frame) {
  const Vector3 pe = data.ee.block<3, 1>(0, 3);
  for (int i = 0; i < kArmDof; ++i) {
    const Matrix4& f = data.frame[static_cast<std::size_t>(i)];
    const Vector3 zi = f.block<3, 1>(0, 2);
    const Vector3 oi = f.block<3, 1>(0, 3);
    data.jacobian.block<3, 1>(0, i) = zi.cross(pe - oi);
    data.jacobian.block<3, 1>(3, i) = zi;
  }
  if (frame == JacobianFrame::kTool) {
    const Matrix3 rt = data.ee.topLeftCorner<3, 3>().transpose();
    data.jacobian.topRows<3>() = (rt * data.jacobian.topRows<3>()).eval();
    data.jacobian.bottomRows<3>() = (rt * data.jacobian.bottomRows<3>()).eval();
  }
  return data.jacobian;
}

const Matrix6& jacobian(const ArmModel& model, ArmData& data, const Vector6& q,
                        JacobianFrame frame) {
  fk(model, data, q);
  return jacobian_from_frames(model, data, frame);
}

double manipulability(const Matrix6& jacobian) {
  // For a square J, sqrt(det(J J^T)) = |det J|, which is better conditioned to compute.
  return std::abs(jacobian.determinant());
}

// GCC 12 reports a false "maybe-uninitialized" inside Eigen's fixed-size JacobiSVD.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
SingularityMeasures singularity_measures(const Matrix6& jacobian) {
  SingularityMeasures m;
  const Eigen::JacobiSVD<Matrix6> svd(jacobian);
  m.singular_values = svd.singularValues();
  m.sigma_max = m.singular_values(0);
  m.sigma_min = m.singular_values(kArmDof - 1);
  m.condition_number =
      m.sigma_min > 0 ? m.sigma_max / m.sigma_min : std::numeric_limits<double>::infinity();
  m.manipulability = m.singular_values.prod();
  return m;
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace mmca::robots
