// The integrators behind the hybrid loop (run.cpp): CVODE (BDF or Adams; cvode.cpp), an
// embedded explicit Runge–Kutta pair with its own event location (Dormand–Prince 5(4);
// dopri5.cpp), the Rosenbrock method Rodas4 (rodas.cpp; both one-step methods share their event
// location, one_step.cpp), and `auto` (the explicit pair, switching to an implicit method when
// it detects stiffness).
// The loop owns the semantics (events, resets, invariants, Zeno, the sampled cycle); an
// integrator only advances the active node's flow and locates the root functions' crossings.
//
// The root functions are SimState::roots: guard witnesses rising into their guard (direction
// +1), invariant conjuncts and monitors falling out of theirs (direction −1).
#pragma once

#include <memory>

#include "mmca/simulation/simulator.hpp"

namespace mmca::simulation::detail {

struct SimState;

enum class StepResult {
  Ok,        // a step was taken; x() holds the state at tret
  StopTime,  // tret = t_stop reached
  Root,      // a root function crossed at tret (roots_found()); x() is the state there, and
             // the rest of the step follows in the next call unless restart() comes first
  Failed,    // error() says why
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  /// The state buffer: read after a step, written before restart().
  virtual double* x() = 0;
  /// Forgets the step history and starts again at t from x() (start of a run, after a jump):
  /// the active node (SimState::node) may have changed.
  virtual void restart(double t) = 0;
  /// One step from the current time towards t_stop, never past it.
  virtual StepResult step(double t_stop, double& tret) = 0;
  /// The state at t within the last step (dense output) into out; false when t is outside.
  virtual bool dense(double t, double* out) = 0;
  /// Per root function, nonzero when it crossed at the last Root result.
  virtual const int* roots_found() = 0;
  /// The number of root functions changed (Simulator::reload).
  virtual void roots_changed() = 0;
  /// The counters since the last begin_run().
  virtual Stats stats() const = 0;
  /// The start of a run: counters from zero (auto: the explicit pair again).
  virtual void begin_run() = 0;
  virtual const char* error() const = 0;
  /// auto: the time the explicit pair detected stiffness and BDF took over (NaN: never).
  virtual double stiff_switch_s() const;
};

std::unique_ptr<Integrator> make_cvode(SimState& s, bool bdf);
std::unique_ptr<Integrator> make_dopri5(SimState& s, bool detect_stiffness);
std::unique_ptr<Integrator> make_auto(SimState& s);
std::unique_ptr<Integrator> make_rodas(SimState& s);
std::unique_ptr<Integrator> make_ros4(SimState& s);  // rodas.cpp

}  // namespace mmca::simulation::detail
