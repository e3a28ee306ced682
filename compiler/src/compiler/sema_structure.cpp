// Phase 6 of the checker, warnings on a program without errors: nodes the initial node cannot
// reach, nodes with no path to End, and declared events a node maps to no transition.
#include <deque>

#include "sema.hpp"

namespace mmca::compiler::detail {

namespace {

// Forward reachability from `initial` and backward reachability from End, breadth first.
void reachability(const ir::Program& program, std::vector<char>& reachable,
                  std::vector<char>& reaches_end) {
  const std::size_t n = program.nodes.size();
  // Predecessor lists in compressed form: pred[first[k] .. first[k+1]) precede node k.
  std::vector<std::size_t> first(n + 1, 0);
  for (const auto& node : program.nodes)
    for (const auto& t : node.transitions)
      if (t.target != ir::kEndNode) ++first[static_cast<std::size_t>(t.target) + 1];
  for (std::size_t k = 0; k < n; ++k) first[k + 1] += first[k];
  std::vector<int> pred(first[n]);
  {
    std::vector<std::size_t> fill(first.begin(), first.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      for (const auto& t : program.nodes[i].transitions)
        if (t.target != ir::kEndNode)
          pred[fill[static_cast<std::size_t>(t.target)]++] = static_cast<int>(i);
  }
  reaches_end.assign(n, 0);
  reachable.assign(n, 0);
  std::deque<int> queue;
  for (std::size_t i = 0; i < n; ++i)
    for (const auto& t : program.nodes[i].transitions)
      if (t.target == ir::kEndNode && !reaches_end[i]) {
        reaches_end[i] = 1;
        queue.push_back(static_cast<int>(i));
      }
  while (!queue.empty()) {
    const auto k = static_cast<std::size_t>(queue.front());
    queue.pop_front();
    for (std::size_t j = first[k]; j < first[k + 1]; ++j) {
      const auto p = static_cast<std::size_t>(pred[j]);
      if (!reaches_end[p]) {
        reaches_end[p] = 1;
        queue.push_back(pred[j]);
      }
    }
  }
  reachable[static_cast<std::size_t>(program.initial_node)] = 1;
  queue.push_back(program.initial_node);
  while (!queue.empty()) {
    const int k = queue.front();
    queue.pop_front();
    for (const auto& t : program.nodes[static_cast<std::size_t>(k)].transitions)
      if (t.target != ir::kEndNode && !reachable[static_cast<std::size_t>(t.target)]) {
        reachable[static_cast<std::size_t>(t.target)] = 1;
        queue.push_back(t.target);
      }
  }
}

}  // namespace

void Sema::check_structure() {
  const std::size_t n = program_.nodes.size();
  if (n == 0 || program_.initial_node < 0) return;
  std::vector<char> reachable, reaches_end;
  reachability(program_, reachable, reaches_end);
  const auto& init_name = program_.nodes[static_cast<std::size_t>(program_.initial_node)].name;
  for (std::size_t i = 0; i < n; ++i) {
    const SourceRange name_range = accepted_[i]->names[0].value.range;
    const auto& node = program_.nodes[i];
    if (!reachable[i])
      report(DiagKind::UnreachableNode, name_range,
             "node '" + node.name + "' is not reachable from the initial node '" + init_name + "'");
    else if (!reaches_end[i])
      report(DiagKind::NoPathToEnd, name_range,
             "no path leads from node '" + node.name +
                 "' to End: the automaton never stops once it is here");
    check_unmapped_events(i, name_range);
  }
}

// Declared events without a transition: logged and ignored at run time. (The type's events:
// with check_only the node's own list is not instantiated.)
void Sema::check_unmapped_events(std::size_t i, SourceRange name_range) {
  const auto& node = program_.nodes[i];
  const TypeInfo& type = types_[static_cast<std::size_t>(node.type_index)];
  auto& mapped = scratch_mapped_;
  mapped.assign(type.events.size(), 0);
  for (const auto& t : node.transitions) mapped[static_cast<std::size_t>(t.event)] = 1;
  for (std::size_t e = 0; e < type.events.size(); ++e)
    if (!mapped[e])
      report(DiagKind::UnmappedEvent, name_range,
             "event '" + str(type.events[e].name) + "' of '" + node.type +
                 "' has no TRANSITION in node '" + node.name +
                 "' (it is logged and ignored at run time)")
          .note("declared here", type.events[e].declared);
}

}  // namespace mmca::compiler::detail
