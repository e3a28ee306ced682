// The reachability pass: runs the hybrid reachability analysis (reach/reach.hpp) and turns its
// verdicts into property verdicts of the verify gate:
//
//   SAFE   safe -> passed;  unsafe -> failed, with the checked counterexample (the state, node
//          and time where a simulated run from the initial set violates it);
//   REACH  reached -> passed;  unreached -> failed, with the run's state at the deadline;
//   unknown -> not checked, with the analysis' reason.
//
// A program the analysis cannot take (unbounded initial variables, ...) leaves every property
// not checked, with the reason. It reports no findings.
#pragma once

#include "mmca/analysis/pass.hpp"

namespace mmca::analysis {

/// The gate's budgets: at most this many flowpipe segments per analysis and this many parts of
/// the initial set (the door sample needs 3,820 segments; `mmca reach` allows 2,000,000 and 64).
inline constexpr long kGateMaxSegments = 50'000;
inline constexpr int kGateMaxSplits = 8;

class ReachPass : public Pass {
 public:
  std::string_view name() const override { return "reach"; }
  std::string_view description() const override {
    return "SAFE and REACH over every run: flowpipes, guards at the cycle instants, resets";
  }
  PassResult run(const AnalysisContext& context) const override;
};

}  // namespace mmca::analysis
