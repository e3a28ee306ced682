#include "mmca/robots/platform.hpp"

#include <stdexcept>

#include "mmca/robots/kinematics.hpp"

namespace mmca::robots {

PlatformModel make_puma560_xr4000() {
  return PlatformModel(make_puma560(), Xr4000Model());
}

PlatformData::PlatformData(const PlatformModel& model) : arm(model.arm()) {
  world_base.setIdentity();
  world_arm = model.base().mount();
  ee = world_arm * model.arm().base() * model.arm().tool();
  jacobian.setZero();
  inertia.setIdentity();
  inertia_llt.compute(inertia);
  minv_jt.setZero();
  lambda.setIdentity();
  lambda_llt.compute(lambda);
  jbar.setZero();
  null_projector.setIdentity();
  torque_null_projector.setIdentity();
  jv.setZero();
  jw.setZero();
}

const Matrix4& fk(const PlatformModel& model, PlatformData& data, const Vector3& base_pose,
                  const Vector6& q) {
  data.world_base = Xr4000Model::base_transform(base_pose);           // T1 (checks the pose)
  data.world_arm.noalias() = data.world_base * model.base().mount();  // T1 T2
  data.ee = fk(model.arm(), data.arm, q, data.world_arm);             // T1 T2 T3
  return data.ee;
}

// Columns: x and y translate everything (v = e_x, e_y); theta turns everything about the world's
// vertical through the base origin (v = e_z x (p - o_base), w = e_z); the arm joints as the arm's
// own Jacobian, now in the world frame.
const Matrix69& jacobian(const PlatformModel& model, PlatformData& data, const Vector3& base_pose,
                         const Vector6& q) {
  fk(model, data, base_pose, q);
  const Vector3 pe = data.ee.block<3, 1>(0, 3);
  data.jacobian.setZero();
  data.jacobian(0, 0) = 1;
  data.jacobian(1, 1) = 1;
  data.jacobian(0, 2) = -(pe.y() - base_pose.y());
  data.jacobian(1, 2) = pe.x() - base_pose.x();
  data.jacobian(5, 2) = 1;
  data.jacobian.rightCols<kArmDof>() =
      jacobian_from_frames(model.arm(), data.arm, JacobianFrame::kBase);
  return data.jacobian;
}

// M = base + sum over arm links of m Jv^T Jv + Jw^T (R I R^T) Jw + motor diagonal (platform.hpp).
const Matrix9& inertia(const PlatformModel& model, PlatformData& data, const Vector3& base_pose,
                       const Vector6& q) {
  fk(model, data, base_pose, q);
  const Xr4000Params& bp = model.base().params();
  data.inertia.setZero();
  data.inertia(0, 0) = bp.mass_kg;
  data.inertia(1, 1) = bp.mass_kg;
  data.inertia(2, 2) = bp.yaw_inertia_kgm2;
  const Vector3 ez(0, 0, 1);
  for (int i = 1; i <= kArmDof; ++i) {  // link i, frame i
    const ArmLink& l = model.arm().link(i - 1);
    const Matrix4& f = data.arm.frame[static_cast<std::size_t>(i)];
    const Matrix3 r = f.topLeftCorner<3, 3>();
    const Vector3 c = f.block<3, 1>(0, 3) + r * l.inertia.com_m;  // COM in the world
    data.jv.setZero();
    data.jw.setZero();
    data.jv(0, 0) = 1;
    data.jv(1, 1) = 1;
    data.jv(0, 2) = -(c.y() - base_pose.y());
    data.jv(1, 2) = c.x() - base_pose.x();
    data.jw.col(2) = ez;
    for (int j = 0; j < i; ++j) {  // joint j+1 turns about z of frame j
      const Matrix4& fj = data.arm.frame[static_cast<std::size_t>(j)];
      const Vector3 zj = fj.block<3, 1>(0, 2);
      data.jv.col(3 + j) = zj.cross(c - fj.block<3, 1>(0, 3));
      data.jw.col(3 + j) = zj;
    }
    const Matrix3 inertia_world = r * l.inertia.inertia_kgm2 * r.transpose();
    data.inertia.noalias() += l.inertia.mass_kg * data.jv.transpose() * data.jv;
    data.inertia.noalias() += data.jw.transpose() * inertia_world * data.jw;
  }
  for (int j = 0; j < kArmDof; ++j) {
    data.inertia(3 + j, 3 + j) += model.arm().reflected_motor_inertia(j);
  }
  data.inertia = (0.5 * (data.inertia + data.inertia.transpose())).eval();
  return data.inertia;
}

const Matrix96& dynamically_consistent_inverse(const PlatformModel& model, PlatformData& data,
                                               const Vector3& base_pose, const Vector6& q) {
  inertia(model, data, base_pose, q);
  jacobian(model, data, base_pose, q);
  data.inertia_llt.compute(data.inertia);
  if (data.inertia_llt.info() != Eigen::Success) {
    throw std::runtime_error("platform inertia matrix is not positive definite");
  }
  data.minv_jt = data.inertia_llt.solve(data.jacobian.transpose());  // M^-1 J^T
  const Matrix6 lambda_inv = data.jacobian * data.minv_jt;           // J M^-1 J^T
  data.lambda_llt.compute(lambda_inv);
  if (data.lambda_llt.info() != Eigen::Success) {
    throw std::runtime_error(
        "J M^-1 J^T is singular: the end-effector Jacobian lost rank at this configuration");
  }
  data.lambda = data.lambda_llt.solve(Matrix6::Identity());
  data.jbar.noalias() = data.minv_jt * data.lambda;  // M^-1 J^T (J M^-1 J^T)^-1
  data.null_projector = Matrix9::Identity();
  data.null_projector.noalias() -= data.jbar * data.jacobian;
  data.torque_null_projector = Matrix9::Identity();
  data.torque_null_projector.noalias() -= data.jacobian.transpose() * data.jbar.transpose();
  return data.jbar;
}

}  // namespace mmca::robots
