// The simulated arm: the rigid-body dynamics of the robot model,
//   M(q) qdd + C(q, qd) qd + g(q) [+ friction(qd)] = tau,
// integrated with SUNDIALS CVODE (Adams-Moulton, fixed-point iteration: with the servo torque
// held between servo ticks the system is not stiff). The torque is a zero-order hold: every
// set_torque() is a discontinuity of the right-hand side, so the integrator restarts there.
// The right-hand side evaluates robots::forward_dynamics on preallocated data: no allocation.
#pragma once

#include <memory>

#include "mmca/robots/arm_model.hpp"
#include "mmca/robots/dynamics.hpp"

namespace mmca::sim {

using robots::Vector6;

struct ArmPlantOptions {
  double rtol = 1e-8;
  double atol = 1e-9;                // rad and rad/s
  robots::DynamicsOptions dynamics;  // gravity on, friction off, motor inertia on by default
  long max_steps = 50000;            // per advance_to
};

class ArmPlant {
 public:
  /// The model must outlive the plant.
  explicit ArmPlant(const robots::ArmModel& model, const ArmPlantOptions& options = {});
  ~ArmPlant();
  ArmPlant(const ArmPlant&) = delete;
  ArmPlant& operator=(const ArmPlant&) = delete;

  void reset(double t_s, const Vector6& q_rad, const Vector6& qd_radps);
  /// Holds `tau_Nm` from the current time on.
  void set_torque(const Vector6& tau_Nm);
  /// Integrates to t_s (>= t()). Throws std::runtime_error when CVODE fails (e.g. a non-finite
  /// state) with its message.
  void advance_to(double t_s);

  double t() const { return t_; }
  const Vector6& q() const { return q_; }
  const Vector6& qd() const { return qd_; }
  const Vector6& torque() const { return tau_; }
  /// 1/2 qd^T M(q) qd (J), motor inertia included as in M.
  double kinetic_energy();
  /// sum_i m_i (-g . p_ci(q)) (J), the centres of mass from the forward kinematics.
  double potential_energy();
  long rhs_evaluations() const;
  const robots::ArmModel& model() const { return model_; }

  /// The right-hand side y = (q, qd) -> ydot = (qd, qdd) at the held torque; 0 on success, -1
  /// when the dynamics reject the state (CVODE's unrecoverable-error convention).
  int eval_rhs(const double* y, double* ydot) noexcept;

 private:
  struct Cvode;

  const robots::ArmModel& model_;
  ArmPlantOptions options_;
  robots::ArmData data_;   // for the right-hand side
  robots::ArmData probe_;  // for energies
  std::unique_ptr<Cvode> cv_;
  double t_ = 0.0;
  Vector6 q_ = Vector6::Zero();
  Vector6 qd_ = Vector6::Zero();
  Vector6 tau_ = Vector6::Zero();
  bool dirty_ = true;  // the integrator must be (re)initialized before the next step
  int rhs_error_ = 0;
};

}  // namespace mmca::sim
