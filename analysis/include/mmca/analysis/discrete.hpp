// The discrete pass: the automaton as a graph, and its zero-time cycles.
//
//   unreachable     nodes no path of transitions from INITNODE reaches (with the shortest event
//                   path to every node that is reached, in the details);
//   no_path_to_end  nodes from which End cannot be reached;
//   unmapped_event  declared events without a TRANSITION in the node;
//   zeno            cycles of transitions that can all fire with no time passing: for the cycle
//                   e1 ... eL through nodes M1 ... ML there is a state z in ranges ∩ Inv_M1 ∩ g_e1
//                   such that after each jump and its entry resets the next guard (and the node's
//                   invariant) already holds, and after the last one g_e1 holds again. Decided
//                   exactly for linear guards, resets and invariants (one LP chain per cycle);
//                   a sensor-driven event may fire at any time (its guard is TRUE).
#pragma once

#include <vector>

#include "mmca/analysis/pass.hpp"
#include "mmca/ir/structure.hpp"

namespace mmca::analysis {

// The graph structure is the IR's one computation (mmca/ir/structure.hpp), shared with the
// compiler's structure warnings.
using Step = ir::Step;
using Reachability = ir::Structure;
using ir::format_path;

/// Graph reachability over the transitions for which `usable(node, transition_index)` holds
/// (all of them by default).
inline Reachability compute_reachability(const ir::Program& program,
                                         const ir::TransitionFilter& usable = {}) {
  return ir::compute_structure(program, usable);
}

/// A zero-time cycle, as the steps taken in order (the last returns to the first's node).
struct ZeroTimeCycle {
  std::vector<Step> steps;
  bool decided = true;                // false: a nonlinear part was over-approximated
  std::vector<WitnessValue> witness;  // the state before the first jump
};
std::vector<ZeroTimeCycle> find_zero_time_cycles(const ir::Program& program,
                                                 const ProgramModel& model, int max_cycles,
                                                 bool& truncated);

class DiscretePass : public Pass {
 public:
  std::string_view name() const override { return "discrete"; }
  std::string_view description() const override {
    return "reachability, paths to End, unmapped events, zero-time cycles";
  }
  PassResult run(const AnalysisContext& context) const override;
};

}  // namespace mmca::analysis
