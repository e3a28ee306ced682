#include "mmca/sim/arm_plant.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <exception>
#include <stdexcept>
#include <string>

#include "mmca/robots/kinematics.hpp"

namespace mmca::sim {

struct ArmPlant::Cvode {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  void* mem = nullptr;
  SUNNonlinearSolver nls = nullptr;
  ~Cvode() {
    if (mem != nullptr) CVodeFree(&mem);
    if (nls != nullptr) SUNNonlinSolFree(nls);
    if (y != nullptr) N_VDestroy(y);
    if (ctx != nullptr) SUNContext_Free(&ctx);
  }
};

namespace {
int rhs_trampoline(realtype /*t*/, N_Vector y, N_Vector ydot, void* user) {
  return static_cast<ArmPlant*>(user)->eval_rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}
void check(int flag, const char* what) {
  if (flag < 0) {
    throw std::runtime_error(std::string("CVODE: ") + what + " failed (flag " +
                             std::to_string(flag) + ")");
  }
}
}  // namespace

ArmPlant::ArmPlant(const robots::ArmModel& model, const ArmPlantOptions& options)
    : model_(model),
      options_(options),
      data_(model),
      probe_(model),
      cv_(std::make_unique<Cvode>()) {
  check(SUNContext_Create(nullptr, &cv_->ctx), "SUNContext_Create");
  cv_->y = N_VNew_Serial(2 * robots::kArmDof, cv_->ctx);
  if (cv_->y == nullptr) throw std::runtime_error("CVODE: N_VNew_Serial failed");
  N_VConst(0.0, cv_->y);
  cv_->mem = CVodeCreate(CV_ADAMS, cv_->ctx);
  if (cv_->mem == nullptr) throw std::runtime_error("CVODE: CVodeCreate failed");
  check(CVodeInit(cv_->mem, rhs_trampoline, 0.0, cv_->y), "CVodeInit");
  check(CVodeSStolerances(cv_->mem, options_.rtol, options_.atol), "CVodeSStolerances");
  check(CVodeSetUserData(cv_->mem, this), "CVodeSetUserData");
  check(CVodeSetMaxNumSteps(cv_->mem, options_.max_steps), "CVodeSetMaxNumSteps");
  cv_->nls = SUNNonlinSol_FixedPoint(cv_->y, 0, cv_->ctx);
  if (cv_->nls == nullptr) throw std::runtime_error("CVODE: SUNNonlinSol_FixedPoint failed");
  check(CVodeSetNonlinearSolver(cv_->mem, cv_->nls), "CVodeSetNonlinearSolver");
}

ArmPlant::~ArmPlant() = default;

int ArmPlant::eval_rhs(const double* y, double* ydot) noexcept {
  try {
    const Eigen::Map<const Vector6> q(y);
    const Eigen::Map<const Vector6> qd(y + robots::kArmDof);
    const Vector6& qdd = robots::forward_dynamics(model_, data_, q, qd, tau_, options_.dynamics);
    for (int i = 0; i < robots::kArmDof; ++i) {
      ydot[i] = y[robots::kArmDof + i];
      ydot[robots::kArmDof + i] = qdd[i];
    }
    return 0;
  } catch (const std::exception&) {
    return -1;
  }
}

void ArmPlant::reset(double t_s, const Vector6& q_rad, const Vector6& qd_radps) {
  t_ = t_s;
  q_ = q_rad;
  qd_ = qd_radps;
  dirty_ = true;
}

void ArmPlant::set_torque(const Vector6& tau_Nm) {
  if (tau_Nm != tau_) dirty_ = true;  // a step in the right-hand side: restart the multistep method
  tau_ = tau_Nm;
}

void ArmPlant::advance_to(double t_s) {
  if (t_s <= t_) return;
  double* y = N_VGetArrayPointer(cv_->y);
  if (dirty_) {
    for (int i = 0; i < robots::kArmDof; ++i) {
      y[i] = q_[i];
      y[robots::kArmDof + i] = qd_[i];
    }
    check(CVodeReInit(cv_->mem, t_, cv_->y), "CVodeReInit");
    dirty_ = false;
  }
  // Never step past t_s: what follows may be another torque.
  check(CVodeSetStopTime(cv_->mem, t_s), "CVodeSetStopTime");
  realtype reached = t_;
  const int flag = CVode(cv_->mem, t_s, cv_->y, &reached, CV_NORMAL);
  if (flag < 0) {
    dirty_ = true;
    throw std::runtime_error(
        "CVODE: integration of the arm failed at t = " + std::to_string(reached) + " s (flag " +
        std::to_string(flag) + "; a non-finite state or torque?)");
  }
  t_ = t_s;
  for (int i = 0; i < robots::kArmDof; ++i) {
    q_[i] = y[i];
    qd_[i] = y[robots::kArmDof + i];
  }
}

double ArmPlant::kinetic_energy() {
  const robots::Matrix6& m = robots::inertia(model_, probe_, q_);
  return 0.5 * qd_.dot(m * qd_);
}

double ArmPlant::potential_energy() {
  robots::fk(model_, probe_, q_);
  double v = 0.0;
  for (int i = 0; i < robots::kArmDof; ++i) {
    const auto& link = model_.link(i).inertia;
    const robots::Matrix4& frame = probe_.frame[static_cast<std::size_t>(i) + 1];
    const robots::Vector3 com =
        frame.topLeftCorner<3, 3>() * link.com_m + frame.topRightCorner<3, 1>();
    v -= link.mass_kg * model_.gravity().dot(com);
  }
  return v;
}

long ArmPlant::rhs_evaluations() const {
  long n = 0;
  CVodeGetNumRhsEvals(cv_->mem, &n);
  return n;
}

}  // namespace mmca::sim
