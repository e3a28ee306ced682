// Method::Bdf and Method::Adams: SUNDIALS CVODE in one-step mode with its root finding on the
// witnesses (CVodeRootInit with their directions) and its dense output (CVodeGetDky). BDF uses
// Newton with a dense direct linear solver and the flows' symbolic Jacobian where they have one.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "integrator.hpp"
#include "sim_state.hpp"

namespace mmca::simulation::detail {

namespace {
void check(int flag, const char* what) {
  if (flag < 0)
    throw std::runtime_error(std::string("CVODE: ") + what + " failed (flag " +
                             std::to_string(flag) + ")");
}

class Cvode final : public Integrator {
 public:
  Cvode(SimState& s, bool bdf);
  ~Cvode() override;
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  double* x() override { return N_VGetArrayPointer(y_); }
  void restart(double t) override;
  StepResult step(double t_stop, double& tret) override;
  bool dense(double t, double* out) override;
  const int* roots_found() override { return found_.data(); }
  void roots_changed() override;
  Stats stats() const override;
  void begin_run() override;
  const char* error() const override { return last_error_; }

  static int rhs_fn(realtype, N_Vector y, N_Vector ydot, void* user);
  static int root_fn(realtype, N_Vector y, realtype* g, void* user);
  static int jac_fn(realtype, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector,
                    N_Vector);
  static void err_fn(int code, const char*, const char* function, char* msg, void* user);

 private:
  void read(Stats& into) const;  // CVODE's counters since its last CVodeReInit

  SimState& s_;
  std::vector<int> found_;
  Stats total_, base_;  // CVodeReInit zeroes CVODE's counters: the run's sum is kept here
  double stop_ = 0.0;
  bool stop_set_ = false;
  char last_error_[512] = {0};
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr, yout_ = nullptr;
  void* mem_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  SUNNonlinearSolver nls_ = nullptr;
};

int Cvode::rhs_fn(realtype, N_Vector y, N_Vector ydot, void* user) {
  return static_cast<Cvode*>(user)->s_.rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}
int Cvode::root_fn(realtype, N_Vector y, realtype* g, void* user) {
  return static_cast<Cvode*>(user)->s_.roots(N_VGetArrayPointer(y), g);
}
// The node's analytic Jacobian entries (SimState::NodeData::jac), all others zero.
int Cvode::jac_fn(realtype, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector,
                  N_Vector) {
  SimState& s = static_cast<Cvode*>(user)->s_;
  SUNMatZero(J);
  if (const int rc = s.jacobian(N_VGetArrayPointer(y)); rc != 0) return rc;
  const NodeData& d = s.nodes[static_cast<std::size_t>(s.node)];
  for (std::size_t k = 0; k < d.jac.size(); ++k)
    SM_ELEMENT_D(J, d.jac[k].row, d.jac[k].col) = s.jac_values[k];
  return 0;
}
void Cvode::err_fn(int code, const char*, const char* function, char* msg, void* user) {
  if (code == CV_WARNING) return;
  auto* c = static_cast<Cvode*>(user);
  std::snprintf(c->last_error_, sizeof c->last_error_, "CVODE %s: %s", function, msg);
}

Cvode::Cvode(SimState& s, bool bdf) : s_(s) {
  const int n = std::max(1, s.nvars);
  check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create");
  y_ = N_VNew_Serial(n, ctx_);
  yout_ = N_VNew_Serial(n, ctx_);
  if (y_ == nullptr || yout_ == nullptr) throw std::runtime_error("CVODE: N_VNew_Serial failed");
  N_VConst(0.0, y_);
  mem_ = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx_);
  if (mem_ == nullptr) throw std::runtime_error("CVODE: CVodeCreate failed");
  check(CVodeInit(mem_, rhs_fn, 0.0, y_), "CVodeInit");
  check(CVodeSetErrHandlerFn(mem_, err_fn, this), "CVodeSetErrHandlerFn");
  check(CVodeSStolerances(mem_, s.options.rtol, s.options.atol), "CVodeSStolerances");
  check(CVodeSetUserData(mem_, this), "CVodeSetUserData");
  check(CVodeSetMaxNumSteps(mem_, -1), "CVodeSetMaxNumSteps");  // bounded by Options::max_steps
  if (bdf) {
    A_ = SUNDenseMatrix(n, n, ctx_);
    ls_ = SUNLinSol_Dense(y_, A_, ctx_);
    if (A_ == nullptr || ls_ == nullptr) throw std::runtime_error("CVODE: dense solver failed");
    check(CVodeSetLinearSolver(mem_, ls_, A_), "CVodeSetLinearSolver");
  } else {
    nls_ = SUNNonlinSol_FixedPoint(y_, 0, ctx_);
    if (nls_ == nullptr) throw std::runtime_error("CVODE: SUNNonlinSol_FixedPoint failed");
    check(CVodeSetNonlinearSolver(mem_, nls_), "CVodeSetNonlinearSolver");
  }
  roots_changed();
}

Cvode::~Cvode() {
  if (mem_ != nullptr) CVodeFree(&mem_);
  if (ls_ != nullptr) SUNLinSolFree(ls_);
  if (A_ != nullptr) SUNMatDestroy(A_);
  if (nls_ != nullptr) SUNNonlinSolFree(nls_);
  if (yout_ != nullptr) N_VDestroy(yout_);
  if (y_ != nullptr) N_VDestroy(y_);
  if (ctx_ != nullptr) SUNContext_Free(&ctx_);
}

// Guard witnesses rise into their guard; invariant conjuncts and monitors fall out of theirs.
void Cvode::roots_changed() {
  const int nr = s_.nroots;
  found_.assign(static_cast<std::size_t>(std::max(1, nr)), 0);
  check(CVodeRootInit(mem_, nr, nr > 0 ? root_fn : nullptr), "CVodeRootInit");
  if (nr == 0) return;
  std::vector<int> dir(static_cast<std::size_t>(nr));
  for (int k = 0; k < nr; ++k) dir[static_cast<std::size_t>(k)] = s_.direction(k);
  check(CVodeSetRootDirection(mem_, dir.data()), "CVodeSetRootDirection");
  check(CVodeSetNoInactiveRootWarn(mem_), "CVodeSetNoInactiveRootWarn");
}

void Cvode::read(Stats& into) const {
  long v = 0;
  CVodeGetNumSteps(mem_, &v);
  into.steps = v;
  CVodeGetNumRhsEvals(mem_, &v);
  into.rhs_evals = v;
  CVodeGetNumGEvals(mem_, &v);
  into.root_evals = v;
  into.jac_evals = 0;
  if (ls_ != nullptr) {
    CVodeGetNumJacEvals(mem_, &v);
    into.jac_evals = v;
    CVodeGetNumLinRhsEvals(mem_, &v);
    into.rhs_evals += v;
  }
}

void Cvode::begin_run() {
  total_ = {};
  check(CVodeReInit(mem_, 0.0, y_), "CVodeReInit");  // the counters start from zero
  read(base_);
}

void Cvode::restart(double t) {
  Stats now;
  read(now);
  total_.steps += now.steps - base_.steps;
  total_.rhs_evals += now.rhs_evals - base_.rhs_evals;
  total_.root_evals += now.root_evals - base_.root_evals;
  total_.jac_evals += now.jac_evals - base_.jac_evals;
  check(CVodeReInit(mem_, t, y_), "CVodeReInit");
  if (ls_ != nullptr)
    check(CVodeSetJacFn(mem_, s_.has_analytic_jacobian() ? jac_fn : nullptr), "CVodeSetJacFn");
  stop_set_ = false;
  read(base_);
}

Stats Cvode::stats() const {
  Stats now;
  read(now);
  Stats s = total_;
  s.steps += now.steps - base_.steps;
  s.rhs_evals += now.rhs_evals - base_.rhs_evals;
  s.root_evals += now.root_evals - base_.root_evals;
  s.jac_evals += now.jac_evals - base_.jac_evals;
  return s;
}

StepResult Cvode::step(double t_stop, double& tret) {
  if (!stop_set_ || t_stop != stop_) {
    CVodeSetStopTime(mem_, t_stop);
    stop_ = t_stop;
    stop_set_ = true;
  }
  const int flag = CVode(mem_, t_stop, y_, &tret, CV_ONE_STEP);
  switch (flag) {
    case CV_SUCCESS:
      return StepResult::Ok;
    case CV_TSTOP_RETURN:
      stop_set_ = false;
      return StepResult::StopTime;
    case CV_ROOT_RETURN:
      CVodeGetRootInfo(mem_, found_.data());
      return StepResult::Root;
    default:
      return flag < 0 ? StepResult::Failed : StepResult::Ok;
  }
}

bool Cvode::dense(double t, double* out) {
  if (CVodeGetDky(mem_, t, 0, yout_) != CV_SUCCESS) return false;
  const double* v = N_VGetArrayPointer(yout_);
  std::copy(v, v + std::max(1, s_.nvars), out);
  return true;
}
}  // namespace

std::unique_ptr<Integrator> make_cvode(SimState& s, bool bdf) {
  return std::make_unique<Cvode>(s, bdf);
}

}  // namespace mmca::simulation::detail
