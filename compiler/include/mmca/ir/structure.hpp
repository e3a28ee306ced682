// The automaton's graph structure, computed once on the IR: the nodes INITNODE reaches (with a
// shortest event path to each), the nodes from which End can be reached, and the declared events
// without a TRANSITION (ordinary ones, which the runtime ignores, and fault events, which stop it:
// a fault stop is a terminal that is not End, language.md 5.6). The compiler's structure warnings
// (W0801-W0803) and the analysis' discrete pass both report from this one computation, in the words
// of the functions below.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "mmca/ir/ir.hpp"

namespace mmca::ir {

/// One transition taken: node `from` --event--> node `to` (to may be kEndNode).
struct Step {
  int from = -1;
  int event = -1;
  int to = kEndNode;
};

struct UnmappedEvent {
  int node = -1;
  int event = -1;  // index into the node type's events
};

struct Structure {
  std::vector<bool> reachable;  // per node, from INITNODE
  /// Per node: the last step of a shortest path from INITNODE (the breadth-first tree's edge
  /// into it; from = -1 for INITNODE and unreached nodes). path_to walks it back: storing each
  /// node's whole path would be O(n^2) on a chain of n nodes.
  std::vector<Step> parent;
  std::vector<int> depth;         // per node: steps from INITNODE (-1: not reachable)
  std::vector<bool> reaches_end;  // per node: End is reachable from it
  bool end_reachable = false;
  std::vector<Step> end_path;           // a shortest path from INITNODE to End
  std::vector<UnmappedEvent> unmapped;  // ordinary events only: node order, then declaration
  /// Unmapped fault events (FAULT EVENT without a TRANSITION): where one is raised the automaton
  /// takes the fault stop. Node order, then declaration order.
  std::vector<UnmappedEvent> fault_stops;

  /// A shortest event path from INITNODE to `node` (empty for INITNODE and unreached nodes).
  std::vector<Step> path_to(int node) const;
};

/// Whether transition `transition` of node `node` may be taken (default: every one).
using TransitionFilter = std::function<bool(int node, int transition)>;

/// Breadth-first from INITNODE (shortest paths), breadth-first backwards from End over the
/// reversed transitions, and the declared events (of the node's type) that no TRANSITION maps.
/// O(nodes + transitions). Transitions out of range are skipped.
Structure compute_structure(const Program& program, const TransitionFilter& usable = {});

/// The event's name: the node's own list, else its type's (a check-only compile has no list).
std::string event_name(const Program& program, int node, int event);

/// Whether the event is declared FAULT EVENT: the node's flag, else its type's list.
bool is_fault_event(const Program& program, int node, int event);

/// "Approach -[End_Position]-> Grasp -[Lost_Grip]-> Approach"
std::string format_path(const Program& program, const std::vector<Step>& steps);

// The one wording of the structure findings (compiler warnings and analysis findings alike).
std::string unreachable_message(const Program& program, int node);
std::string no_path_to_end_message(const Program& program, int node);
std::string unmapped_event_message(const Program& program, const UnmappedEvent& u);
/// "node 'Pull' (type Follow_Arc): fault event 'Stalled' has no TRANSITION: safe stop" (the
/// runtime's fault message and the analyses' wording of a fault stop).
std::string fault_stop_message(const Program& program, const UnmappedEvent& u);

}  // namespace mmca::ir
