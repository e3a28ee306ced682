// Arm kinematics as free functions on (ArmModel, ArmData): forward kinematics to every frame,
// the geometric Jacobian, manipulability and singularity measures. None of them allocates.
#pragma once

#include "mmca/robots/arm_model.hpp"

namespace mmca::robots {

/// Forward kinematics. Fills data.frame[0..6] (world <- frame i, frame[6] the flange) and data.ee
/// (world <- tool point) and returns data.ee. q in rad; throws std::invalid_argument if q is not
/// finite.
const Matrix4& fk(const ArmModel& model, ArmData& data, const Vector6& q);

/// The same with an extra transform in front of the model's base: world <- model world (for a
/// mounted arm, the mobile base's T1 T2). frame[0] = world_from_model * base().
const Matrix4& fk(const ArmModel& model, ArmData& data, const Vector6& q,
                  const Matrix4& world_from_model);

/// The frame a Jacobian's rows are expressed in.
enum class JacobianFrame {
  kBase,  ///< the model's world frame (the frame base() maps into), as the toolbox's jacob0
  kTool,  ///< the tool frame, as the toolbox's jacobe
};

/// Geometric Jacobian of the tool point: [v; w] = J qd with rows (vx, vy, vz, wx, wy, wz) in m/s
/// and rad/s. Runs fk first (data.frame and data.ee are updated), stores and returns data.jacobian.
const Matrix6& jacobian(const ArmModel& model, ArmData& data, const Vector6& q,
                        JacobianFrame frame = JacobianFrame::kBase);

/// The Jacobian from the frames of the last fk call (no new fk). Returns data.jacobian.
const Matrix6& jacobian_from_frames(const ArmModel& model, ArmData& data,
                                    JacobianFrame frame = JacobianFrame::kBase);

/// Yoshikawa's manipulability sqrt(det(J J^T)); zero at a singularity.
double manipulability(const Matrix6& jacobian);

/// Singular-value measures of a Jacobian. The translational rows are in m/s and the rotational in
/// rad/s, so the numbers depend on the unit of length; they are meant for trends (approaching a
/// singularity), not for comparing robots.
struct SingularityMeasures {
  Vector6 singular_values;  ///< descending
  double sigma_min = 0;
  double sigma_max = 0;
  double condition_number = 0;  ///< sigma_max / sigma_min (infinity when singular)
  double manipulability = 0;    ///< product of the singular values = sqrt(det(J J^T))
};
SingularityMeasures singularity_measures(const Matrix6& jacobian);

}  // namespace mmca::robots
