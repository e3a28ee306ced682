// The automaton's graph structure (see structure.hpp).
#include "mmca/ir/structure.hpp"

#include <algorithm>

namespace mmca::ir {

namespace {

bool valid_node(const Program& program, int k) {
  return k >= 0 && static_cast<std::size_t>(k) < program.nodes.size();
}

int event_count(const Program& program, const Node& node) {
  if (!node.events.empty()) return static_cast<int>(node.events.size());
  if (node.type_index >= 0 && static_cast<std::size_t>(node.type_index) < program.types.size())
    return static_cast<int>(program.types[static_cast<std::size_t>(node.type_index)].events.size());
  return 0;
}

}  // namespace

std::string event_name(const Program& program, int node, int event) {
  if (!valid_node(program, node) || event < 0) return "?";
  const Node& n = program.nodes[static_cast<std::size_t>(node)];
  const auto e = static_cast<std::size_t>(event);
  if (e < n.events.size()) return n.events[e].name;
  if (n.type_index >= 0 && static_cast<std::size_t>(n.type_index) < program.types.size()) {
    const auto& names = program.types[static_cast<std::size_t>(n.type_index)].events;
    if (e < names.size()) return names[e];
  }
  return "?";
}

bool is_fault_event(const Program& program, int node, int event) {
  if (!valid_node(program, node) || event < 0) return false;
  const Node& n = program.nodes[static_cast<std::size_t>(node)];
  const auto e = static_cast<std::size_t>(event);
  if (e < n.events.size()) return n.events[e].fault;
  if (n.type_index >= 0 && static_cast<std::size_t>(n.type_index) < program.types.size())
    return program.types[static_cast<std::size_t>(n.type_index)].is_fault_event(event);
  return false;
}

std::vector<Step> Structure::path_to(int node) const {
  std::vector<Step> steps;
  if (node < 0 || static_cast<std::size_t>(node) >= parent.size()) return steps;
  for (int k = node; parent[static_cast<std::size_t>(k)].from >= 0;
       k = parent[static_cast<std::size_t>(k)].from)
    steps.push_back(parent[static_cast<std::size_t>(k)]);
  std::reverse(steps.begin(), steps.end());
  return steps;
}

namespace {

// Forward breadth-first search from INITNODE: reachable, the tree's parent steps, and the first
// transition to End met in breadth-first order (a shortest path to End ends with it).
void search_forward(const Program& program, const TransitionFilter& usable, Structure& r) {
  std::vector<int> queue;
  if (valid_node(program, program.initial_node)) {
    r.reachable[static_cast<std::size_t>(program.initial_node)] = true;
    r.depth[static_cast<std::size_t>(program.initial_node)] = 0;
    queue.push_back(program.initial_node);
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int m = queue[head];
    const Node& node = program.nodes[static_cast<std::size_t>(m)];
    for (std::size_t t = 0; t < node.transitions.size(); ++t) {
      if (usable && !usable(m, static_cast<int>(t))) continue;
      const Transition& tr = node.transitions[t];
      if (tr.target == kEndNode) {
        if (!r.end_reachable) {
          r.end_reachable = true;
          r.end_path = r.path_to(m);
          r.end_path.push_back({m, tr.event, tr.target});
        }
        continue;
      }
      if (!valid_node(program, tr.target) || r.reachable[static_cast<std::size_t>(tr.target)])
        continue;
      r.reachable[static_cast<std::size_t>(tr.target)] = true;
      r.parent[static_cast<std::size_t>(tr.target)] = {m, tr.event, tr.target};
      r.depth[static_cast<std::size_t>(tr.target)] = r.depth[static_cast<std::size_t>(m)] + 1;
      queue.push_back(tr.target);
    }
  }
}

// Backward breadth-first search from End over the reversed usable transitions: reaches_end.
void search_backward(const Program& program, const TransitionFilter& usable, Structure& r) {
  const std::size_t n = program.nodes.size();
  std::vector<std::size_t> start(n + 1, 0);  // predecessors of k: preds[start[k], start[k+1])
  std::vector<int> queue;
  auto each_usable = [&](auto&& visit) {
    for (std::size_t m = 0; m < n; ++m) {
      const auto& trs = program.nodes[m].transitions;
      for (std::size_t t = 0; t < trs.size(); ++t)
        if (!usable || usable(static_cast<int>(m), static_cast<int>(t))) visit(m, trs[t].target);
    }
  };
  each_usable([&](std::size_t m, int target) {
    if (target == kEndNode) {
      if (!r.reaches_end[m]) queue.push_back(static_cast<int>(m));
      r.reaches_end[m] = true;
    } else if (valid_node(program, target)) {
      ++start[static_cast<std::size_t>(target) + 1];
    }
  });
  for (std::size_t k = 0; k < n; ++k) start[k + 1] += start[k];
  std::vector<int> preds(start[n]);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  each_usable([&](std::size_t m, int target) {
    if (target != kEndNode && valid_node(program, target))
      preds[fill[static_cast<std::size_t>(target)]++] = static_cast<int>(m);
  });
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const auto k = static_cast<std::size_t>(queue[head]);
    for (std::size_t i = start[k]; i < start[k + 1]; ++i) {
      const auto m = static_cast<std::size_t>(preds[i]);
      if (r.reaches_end[m]) continue;
      r.reaches_end[m] = true;
      queue.push_back(preds[i]);
    }
  }
}

// Declared events without a TRANSITION: ordinary ones and fault stops.
void find_unmapped(const Program& program, Structure& r) {
  for (std::size_t m = 0; m < program.nodes.size(); ++m) {
    const Node& node = program.nodes[m];
    const int events = event_count(program, node);
    std::vector<bool> mapped(static_cast<std::size_t>(events), false);
    for (const Transition& t : node.transitions)
      if (t.event >= 0 && t.event < events) mapped[static_cast<std::size_t>(t.event)] = true;
    for (int e = 0; e < events; ++e) {
      if (mapped[static_cast<std::size_t>(e)]) continue;
      const UnmappedEvent u{static_cast<int>(m), e};
      (is_fault_event(program, u.node, e) ? r.fault_stops : r.unmapped).push_back(u);
    }
  }
}

}  // namespace

Structure compute_structure(const Program& program, const TransitionFilter& usable) {
  const std::size_t n = program.nodes.size();
  Structure r;
  r.reachable.assign(n, false);
  r.parent.assign(n, Step{});
  r.depth.assign(n, -1);
  r.reaches_end.assign(n, false);
  search_forward(program, usable, r);
  search_backward(program, usable, r);
  find_unmapped(program, r);
  return r;
}

std::string format_path(const Program& program, const std::vector<Step>& steps) {
  if (steps.empty()) return "";
  std::string s = program.node_name(steps.front().from);
  for (const Step& st : steps)
    s += " -[" + event_name(program, st.from, st.event) + "]-> " + program.node_name(st.to);
  return s;
}

std::string unreachable_message(const Program& program, int node) {
  const std::string init = valid_node(program, program.initial_node)
                               ? program.node_name(program.initial_node)
                               : std::string("(none)");
  return "node '" + program.node_name(node) + "' is not reachable from INITNODE '" + init + "'";
}

std::string no_path_to_end_message(const Program& program, int node) {
  // A fault event without a TRANSITION in the node stops it, on the fault path (not End).
  std::string faults;
  const Node& n = program.nodes[static_cast<std::size_t>(node)];
  for (int e = 0; e < event_count(program, n); ++e) {
    bool has = false;
    for (const Transition& t : n.transitions) has = has || t.event == e;
    if (!has && is_fault_event(program, node, e))
      faults += (faults.empty() ? "'" : ", '") + event_name(program, node, e) + "'";
  }
  if (!faults.empty())
    return "End cannot be reached from node '" + program.node_name(node) +
           "': once it is there the automaton stops only on a fault (" + faults + ")";
  return "End cannot be reached from node '" + program.node_name(node) +
         "': the automaton never stops once it is there";
}

std::string unmapped_event_message(const Program& program, const UnmappedEvent& u) {
  const Node& node = program.nodes[static_cast<std::size_t>(u.node)];
  return "event '" + event_name(program, u.node, u.event) + "' of type '" + node.type +
         "' has no TRANSITION in node '" + node.name + "': the runtime logs it and ignores it";
}

std::string fault_stop_message(const Program& program, const UnmappedEvent& u) {
  const Node& node = program.nodes[static_cast<std::size_t>(u.node)];
  return "node '" + node.name + "' (type " + node.type + "): fault event '" +
         event_name(program, u.node, u.event) + "' has no TRANSITION: safe stop";
}

}  // namespace mmca::ir
