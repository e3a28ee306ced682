// The simulation pass of `mmca verify`: runs the spec's sweep (the points `mmca sweep SPEC`
// runs: the SWEEP lines and the INIT ranges) and reports, per VERIFY property, what the sampled
// runs show.
//
//   auto passes = analysis::default_passes();
//   passes.push_back(simulation::make_sweep_pass({spec_path, compiler_options}));
//   analysis::run_verify(program, options, passes);
//
// Verdicts (a sweep samples finitely many runs, so it never proves a SAFE or REACH property):
//  - SAFE: `failed` when a run leaves it, with the point and a counterexample — the run is
//    simulated again with every solver step kept, and the first state where the predicate
//    itself evaluates false is the witness (time, node, state; the trajectory up to it is in the
//    pass' JSON details); otherwise no verdict (the reason says how many runs kept it).
//  - REACH: `failed` when a run ran to the deadline (or stopped at End) without entering the
//    node in time, checked the same way on the re-simulated run; otherwise no verdict.
//  - SWEEP: decided by the runs' classes (sweep.hpp): `failed` when a run diverges, is Zeno or
//    leaves an invariant (the point named), `passed` when every run converged to End or settled,
//    else no verdict (runs still oscillating or drifting at the horizon, or solver errors).
// The runs use the runtime's sampled cycle (docs/language.md 5.6: events at the instants k·T of
// the program's cycle rate, runtime_period_s), so a `failed` names a run of the runtime (up to
// the integration error); a spec whose interface has no rate cycles at the runtime's 100 Hz.
#pragma once

#include <memory>
#include <string>

#include "mmca/analysis/pass.hpp"
#include "mmca/compiler/compiler.hpp"

namespace mmca::simulation {

struct SweepPassSettings {
  std::string spec;                  // the spec's path (parameter axes compile it once more)
  compiler::Options compile;         // the options it was compiled with
  int init_steps = 5;                // grid points per INIT range axis (as `mmca sweep`) ...
  std::size_t max_points = 20000;    // ... fewer (down to 2) while the grid is larger
  int jobs = 1;                      // threads
  std::size_t max_trajectory = 200;  // rows of a counterexample trajectory in the details
};

/// The pass "simulation". Without SWEEP lines it runs nothing and decides nothing.
std::unique_ptr<analysis::Pass> make_sweep_pass(SweepPassSettings settings);

}  // namespace mmca::simulation
