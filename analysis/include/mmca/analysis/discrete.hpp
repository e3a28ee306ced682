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

namespace mmca::analysis {

/// One transition taken: node `from` --event--> node `to` (to may be ir::kEndNode).
struct Step {
  int from = -1;
  int event = -1;
  int to = ir::kEndNode;
};

struct Reachability {
  std::vector<bool> reachable;          // per node, from INITNODE
  std::vector<std::vector<Step>> path;  // per node: a shortest path from INITNODE
  std::vector<bool> reaches_end;        // per node: End is reachable from it
  bool end_reachable = false;
  std::vector<Step> end_path;  // a shortest path from INITNODE to End
};

/// Graph reachability over the transitions for which `usable(node, transition_index)` holds
/// (all of them by default).
Reachability compute_reachability(const ir::Program& program);
template <class Usable>
Reachability compute_reachability(const ir::Program& program, Usable&& usable);

/// A zero-time cycle, as the steps taken in order (the last returns to the first's node).
struct ZeroTimeCycle {
  std::vector<Step> steps;
  bool decided = true;                // false: a nonlinear part was over-approximated
  std::vector<WitnessValue> witness;  // the state before the first jump
};
std::vector<ZeroTimeCycle> find_zero_time_cycles(const ir::Program& program,
                                                 const ProgramModel& model, int max_cycles,
                                                 bool& truncated);

/// "Approach -[End_Position]-> Grasp -[Lost_Grip]-> Approach"
std::string format_path(const ir::Program& program, const std::vector<Step>& steps);

class DiscretePass : public Pass {
 public:
  std::string_view name() const override { return "discrete"; }
  std::string_view description() const override {
    return "reachability, paths to End, unmapped events, zero-time cycles";
  }
  PassResult run(const AnalysisContext& context) const override;
};

// ---- template definition --------------------------------------------------------------------

template <class Usable>
Reachability compute_reachability(const ir::Program& program, Usable&& usable) {
  const std::size_t n = program.nodes.size();
  Reachability r;
  r.reachable.assign(n, false);
  r.path.assign(n, {});
  r.reaches_end.assign(n, false);
  // forward BFS from INITNODE: shortest event paths
  std::vector<int> queue;
  if (program.initial_node >= 0 && static_cast<std::size_t>(program.initial_node) < n) {
    r.reachable[static_cast<std::size_t>(program.initial_node)] = true;
    queue.push_back(program.initial_node);
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int m = queue[head];
    const ir::Node& node = program.nodes[static_cast<std::size_t>(m)];
    for (std::size_t t = 0; t < node.transitions.size(); ++t) {
      if (!usable(m, static_cast<int>(t))) continue;
      const ir::Transition& tr = node.transitions[t];
      std::vector<Step> p = r.path[static_cast<std::size_t>(m)];
      p.push_back({m, tr.event, tr.target});
      if (tr.target == ir::kEndNode) {
        if (!r.end_reachable) {
          r.end_reachable = true;
          r.end_path = std::move(p);
        }
        continue;
      }
      if (tr.target < 0 || static_cast<std::size_t>(tr.target) >= n) continue;
      if (r.reachable[static_cast<std::size_t>(tr.target)]) continue;
      r.reachable[static_cast<std::size_t>(tr.target)] = true;
      r.path[static_cast<std::size_t>(tr.target)] = std::move(p);
      queue.push_back(tr.target);
    }
  }
  // backward fixpoint from End
  bool changed = true;
  while (changed) {
    changed = false;
    for (std::size_t m = 0; m < n; ++m) {
      if (r.reaches_end[m]) continue;
      const ir::Node& node = program.nodes[m];
      for (std::size_t t = 0; t < node.transitions.size(); ++t) {
        if (!usable(static_cast<int>(m), static_cast<int>(t))) continue;
        const int target = node.transitions[t].target;
        if (target == ir::kEndNode || (target >= 0 && static_cast<std::size_t>(target) < n &&
                                       r.reaches_end[static_cast<std::size_t>(target)])) {
          r.reaches_end[m] = true;
          changed = true;
          break;
        }
      }
    }
  }
  return r;
}

}  // namespace mmca::analysis
