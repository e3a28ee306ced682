// Phase 6 of the checker, warnings on a program without errors: nodes the initial node cannot
// reach, nodes with no path to End, and declared events a node maps to no transition. The graph
// is computed once, on the IR, by ir::compute_structure, the computation the analysis' discrete
// pass reports from too, in the same words (ir/structure.hpp).
#include "mmca/ir/structure.hpp"
#include "sema.hpp"

namespace mmca::compiler::detail {

void Sema::check_structure() {
  const std::size_t n = program_.nodes.size();
  if (n == 0 || program_.initial_node < 0) return;
  const ir::Structure s = ir::compute_structure(program_);
  std::size_t next_unmapped = 0;  // s.unmapped is in node order
  for (std::size_t i = 0; i < n; ++i) {
    const SourceRange name_range = accepted_[i]->names[0].value.range;
    const int node = static_cast<int>(i);
    if (!s.reachable[i])
      report(DiagKind::UnreachableNode, name_range, ir::unreachable_message(program_, node));
    else if (!s.reaches_end[i])
      report(DiagKind::NoPathToEnd, name_range, ir::no_path_to_end_message(program_, node));
    // Declared events without a transition (the type's events: with check_only the node's own
    // list is not instantiated): logged and ignored at run time.
    const TypeInfo& type = types_[static_cast<std::size_t>(program_.nodes[i].type_index)];
    for (; next_unmapped < s.unmapped.size() && s.unmapped[next_unmapped].node == node;
         ++next_unmapped) {
      const ir::UnmappedEvent& u = s.unmapped[next_unmapped];
      auto& d =
          report(DiagKind::UnmappedEvent, name_range, ir::unmapped_event_message(program_, u));
      if (static_cast<std::size_t>(u.event) < type.events.size())
        d.note("declared here", type.events[static_cast<std::size_t>(u.event)].declared);
    }
  }
}

}  // namespace mmca::compiler::detail
