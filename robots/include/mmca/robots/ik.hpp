// Closed-form inverse kinematics of the Puma 560 (Paul & Zhang 1986, "Computationally efficient
// kinematics for manipulators with spherical wrists", IJRR 5(2)): the wrist centre gives joints
// 1-3 (shoulder left/right, elbow up/down), the wrist's ZYZ Euler angles give joints 4-6
// (flip/noflip). Works for any ArmModel with the Puma's structure (a1 = a4 = a5 = a6 = 0,
// d5 = 0, alpha = (pi/2, 0, -pi/2, pi/2, -pi/2, 0) up to signs checked at run time); base and
// tool transforms are honoured.
//
// Branch labels (defined geometrically, so that they hold for every pose):
//  - right arm: the wrist centre lies on the +x1 side of the shoulder (qz, qn are right-arm);
//  - elbow up: the elbow lies above the line from the shoulder to the wrist centre (qn is up);
//  - noflip: theta5 >= 0 (after wrapping to (-pi, pi]); flip = (theta4 + pi, -theta5, theta6 + pi).
// Wrist singularity (|sin theta5| < kWristSingularTolerance): only theta4 + theta6 (theta5 = 0)
// or theta4 - theta6 (theta5 = pi) is determined. Then theta4 is taken from the reference
// configuration (q_near, or 0 without one) and theta6 absorbs the rest, so a controller that
// passes its current q gets the wrist that does not move; `wrist_singular` is set.
#pragma once

#include <array>
#include <string>

#include "mmca/robots/arm_model.hpp"

namespace mmca::robots {

inline constexpr double kWristSingularTolerance = 1e-9;

enum class ArmSide { kLeft, kRight };
enum class Elbow { kUp, kDown };
enum class Wrist { kNoFlip, kFlip };

struct IkBranch {
  ArmSide arm = ArmSide::kRight;
  Elbow elbow = Elbow::kUp;
  Wrist wrist = Wrist::kNoFlip;
  /// "right-up-noflip" etc.
  std::string name() const;
  /// Index 0..7: arm * 4 + elbow * 2 + wrist, with left, up, noflip = 0.
  int index() const;
};

struct IkSolution {
  Vector6 q = Vector6::Zero();  ///< rad; each joint shifted by 2 pi k into its range if possible
  IkBranch branch;
  bool within_limits = false;  ///< every joint within the model's limits
};

enum class IkStatus {
  kOk,               ///< at least one solution within the joint limits
  kUnreachable,      ///< no real solution: the pose is out of the workspace
  kOutsideLimits,    ///< real solutions exist, none within the joint limits
  kInvalidPose,      ///< the target is not a finite rigid transform
  kUnsupportedModel  ///< the model does not have the Puma's structure
};
std::string to_string(IkStatus status);

/// All solutions for one target pose (world <- tool point).
struct IkSolutions {
  IkStatus status = IkStatus::kUnreachable;
  std::array<IkSolution, 8> solutions{};  ///< the first `count` are valid, ordered by branch index
  int count = 0;                          ///< 8 for every reachable pose, 0 when unreachable
  bool wrist_singular = false;
  std::string message;  ///< the reason when status != kOk (empty otherwise)
};

/// Every closed-form solution. q_ref picks theta4 at the wrist singularity and the 2 pi
/// representative of joints whose range exceeds 2 pi (joint 6); pass nullptr for zero.
/// Does not allocate unless it fails (the message).
const IkSolutions& ik(const ArmModel& model, const Matrix4& target, IkSolutions& out,
                      const Vector6* q_ref = nullptr);

/// The solution within the joint limits nearest q_near (Euclidean distance in joint space).
struct IkResult {
  IkStatus status = IkStatus::kUnreachable;
  Vector6 q = Vector6::Zero();
  IkBranch branch;
  double distance_rad = 0;  ///< |q - q_near|
  bool wrist_singular = false;
  std::string message;
};
IkResult ik_nearest(const ArmModel& model, const Matrix4& target, const Vector6& q_near);

/// Same, writing into caller-owned storage: no allocation on success (for a control cycle).
IkStatus ik_nearest(const ArmModel& model, const Matrix4& target, const Vector6& q_near,
                    IkSolutions& work, IkResult& out);

}  // namespace mmca::robots
