// The discrete pass (see discrete.hpp).
#include "mmca/analysis/discrete.hpp"

#include <functional>
#include <sstream>

namespace mmca::analysis {

namespace {

// ---- zero-time chains -------------------------------------------------------------------------

// Intersects every cell with a predicate of `node` at the cell's current state.
std::vector<DomainCell> constrain(const std::vector<DomainCell>& cells, const ir::Node& node,
                                  const Dnf& dnf, bool& exact) {
  if (!dnf.complete) {
    exact = false;
    return cells;
  }
  std::vector<DomainCell> out;
  for (const DomainCell& c : cells)
    for (const Cell& d : dnf.cells) {
      DomainCell n = c;
      const std::vector<LinExpr> map = n.bind_space(node);
      if (!d.linear()) exact = false;
      add_atoms(n.constraints, d, map);
      if (find_point(n.num_base, n.constraints).feasible) out.push_back(std::move(n));
    }
  return out;
}

// The jump into `target`: its entry resets, then the declared ranges.
void jump(std::vector<DomainCell>& cells, const ProgramModel& model, const NodeModel& target,
          bool& exact) {
  for (DomainCell& c : cells) {
    std::vector<LinExpr> next = c.x;
    for (std::size_t i = 0; i < next.size(); ++i) {
      if (target.reset[i]) {
        next[i] = substitute(*target.reset[i], c.x);
      } else if (target.reset_nonlinear[i]) {
        next[i] = lin_var(static_cast<std::size_t>(c.add_base({})));
        exact = false;
      }
    }
    c.x = std::move(next);
    add_atoms(c.constraints, model.ranges, c.x);
  }
}

DomainCell start_cell(const ProgramModel& model) {
  DomainCell c;
  for (int i = 0; i < model.num_vars; ++i)
    c.x.push_back(lin_var(static_cast<std::size_t>(c.add_base({}))));
  c.pre = c.x;
  add_atoms(c.constraints, model.ranges, c.x);
  return c;
}

struct ChainResult {
  bool feasible = false;
  bool exact = true;
  std::vector<WitnessValue> witness;
};

// Fires `steps` in order with no time passing between them, then checks that the event of
// `closing` (a step whose guard must hold again right after the last jump) is enabled.
ChainResult chain(const ir::Program& program, const ProgramModel& model,
                  const std::vector<Step>& steps, const Step& closing) {
  ChainResult r;
  std::vector<DomainCell> cells{start_cell(model)};
  auto fire_condition = [&](const Step& s) {
    const ir::Node& node = program.nodes[static_cast<std::size_t>(s.from)];
    const NodeModel& nm = model.nodes[static_cast<std::size_t>(s.from)];
    cells = constrain(cells, node, nm.invariant, r.exact);
    cells = constrain(cells, node, nm.events[static_cast<std::size_t>(s.event)].guard, r.exact);
  };
  for (const Step& s : steps) {
    fire_condition(s);
    if (cells.empty()) return r;
    jump(cells, model, model.nodes[static_cast<std::size_t>(s.to)], r.exact);
  }
  fire_condition(closing);
  if (cells.empty()) return r;
  r.feasible = true;
  // Witness: the state before the first jump, taken from a central point of the first cell.
  const DomainCell& c = cells.front();
  const FeasibleResult p = find_point(c.num_base, c.constraints, PointKind::Central);
  if (p.feasible)
    for (std::size_t i = 0; i < c.pre.size(); ++i) {
      const Rational v = c.pre[i].eval(p.point);
      r.witness.push_back({program.variables[i].name, to_double(v), to_string(v)});
    }
  return r;
}

}  // namespace

std::vector<ZeroTimeCycle> find_zero_time_cycles(const ir::Program& program,
                                                 const ProgramModel& model, int max_cycles,
                                                 bool& truncated) {
  truncated = false;
  // Vertices: transitions between nodes (End stops the automaton: no cycle through it).
  std::vector<Step> edges;
  for (std::size_t m = 0; m < program.nodes.size(); ++m)
    for (const ir::Transition& t : program.nodes[m].transitions)
      if (t.target >= 0 && t.target < static_cast<int>(program.nodes.size()) && t.event >= 0 &&
          t.event < static_cast<int>(program.nodes[m].events.size()))
        edges.push_back({static_cast<int>(m), t.event, t.target});
  const std::size_t n = edges.size();
  // Arcs: e2 can fire at zero time right after e1 (an over-approximation of the cycle test;
  // nonlinear parts keep the arc).
  std::vector<std::vector<std::size_t>> succ(n);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      if (edges[b].from == edges[a].to && chain(program, model, {edges[a]}, edges[b]).feasible)
        succ[a].push_back(b);

  // Simple cycles of the arc graph, each found once from its smallest vertex.
  std::vector<ZeroTimeCycle> cycles;
  int examined = 0;
  std::vector<std::size_t> stack;
  std::vector<bool> on_stack(n, false);
  std::function<void(std::size_t, std::size_t)> dfs = [&](std::size_t start, std::size_t v) {
    if (truncated) return;
    for (std::size_t w : succ[v]) {
      if (w < start) continue;
      if (w == start) {
        if (++examined > max_cycles) {
          truncated = true;
          return;
        }
        std::vector<Step> steps;
        steps.reserve(stack.size());
        for (std::size_t s : stack) steps.push_back(edges[s]);
        // The full round: fire every step at zero time and return to an enabled first guard.
        ChainResult r = chain(program, model, steps, steps.front());
        if (r.feasible) cycles.push_back({std::move(steps), r.exact, std::move(r.witness)});
        continue;
      }
      if (on_stack[w]) continue;
      on_stack[w] = true;
      stack.push_back(w);
      dfs(start, w);
      stack.pop_back();
      on_stack[w] = false;
      if (truncated) return;
    }
  };
  for (std::size_t s = 0; s < n && !truncated; ++s) {
    stack = {s};
    on_stack[s] = true;
    dfs(s, s);
    on_stack[s] = false;
  }
  return cycles;
}

namespace {

nlohmann::json step_json(const ir::Program& program, const Step& s) {
  const ir::Node& node = program.nodes[static_cast<std::size_t>(s.from)];
  return {{"from", node.name},
          {"event", node.events[static_cast<std::size_t>(s.event)].name},
          {"to", program.node_name(s.to)}};
}

nlohmann::json steps_json(const ir::Program& program, const std::vector<Step>& steps) {
  nlohmann::json a = nlohmann::json::array();
  for (const Step& s : steps) a.push_back(step_json(program, s));
  return a;
}

ir::SourceLoc transition_loc(const ir::Program& program, const Step& s) {
  const ir::Node& node = program.nodes[static_cast<std::size_t>(s.from)];
  for (const ir::Transition& t : node.transitions)
    if (t.event == s.event && t.target == s.to) return t.loc;
  return node.name_loc;
}

Finding* add_finding(PassResult& out, FindingKind kind, std::string message, ir::SourceLoc loc,
                     std::string node) {
  Finding f;
  f.kind = kind;
  f.severity = default_severity(kind);
  f.message = std::move(message);
  f.loc = loc;
  f.node = std::move(node);
  f.pass = out.pass;
  out.findings.push_back(std::move(f));
  return &out.findings.back();
}

ir::SourceLoc node_where(const ir::Program& program, std::size_t k) {
  const ir::Node& node = program.nodes[k];
  return node.name_loc.valid() ? node.name_loc : node.loc;
}

// The reachable transitions into each node, {from, event}: one pass over the transitions.
std::vector<nlohmann::json> incoming_json(const ir::Program& program, const Reachability& reach) {
  std::vector<nlohmann::json> in(program.nodes.size(), nlohmann::json::array());
  for (std::size_t m = 0; m < program.nodes.size(); ++m) {
    if (!reach.reachable[m]) continue;
    for (const ir::Transition& t : program.nodes[m].transitions)
      if (t.target >= 0 && static_cast<std::size_t>(t.target) < in.size())
        in[static_cast<std::size_t>(t.target)].push_back(
            {{"from", program.nodes[m].name},
             {"event", ir::event_name(program, static_cast<int>(m), t.event)}});
  }
  return in;
}

// One node of the details' "nodes": reachable, the last step of a shortest path to it and the
// path's length (each node's whole path would make the report O(n^2) on a chain), from where,
// its fault stops.
nlohmann::json node_json(const ir::Program& program, const Reachability& reach, std::size_t k,
                         nlohmann::json incoming) {
  const int ki = static_cast<int>(k);
  // Unmapped fault events: terminals that are not End (a safe stop), not findings.
  nlohmann::json fault_stops = nlohmann::json::array();
  for (const ir::UnmappedEvent& u : reach.fault_stops)
    if (u.node == ki) fault_stops.push_back(ir::event_name(program, ki, u.event));
  const bool has_parent = reach.parent[k].from >= 0;  // not INITNODE, not unreached
  return {{"name", program.nodes[k].name},
          {"reachable", static_cast<bool>(reach.reachable[k])},
          {"parent", has_parent ? step_json(program, reach.parent[k]) : nlohmann::json(nullptr)},
          {"depth", reach.reachable[k] ? nlohmann::json(reach.depth[k]) : nlohmann::json(nullptr)},
          {"incoming", std::move(incoming)},
          {"reaches_end", static_cast<bool>(reach.reaches_end[k])},
          {"fault_stops", fault_stops}};
}

// The summary's "by ..." of a path: the whole path up to kShownSteps steps, else its length and
// last step (the text stays linear in the number of nodes).
constexpr std::size_t kShownSteps = 8;
std::string by_steps(const ir::Program& program, std::size_t steps, const Step& last) {
  return "by " + std::to_string(steps) + " steps from INITNODE, the last " +
         format_path(program, {last});
}
std::string by_path(const ir::Program& program, const std::vector<Step>& path) {
  if (path.size() <= kShownSteps) return "by " + format_path(program, path);
  return by_steps(program, path.size(), path.back());
}
// Node k's: its path is walked back only when it is short enough to print.
std::string by_path(const ir::Program& program, const Reachability& reach, std::size_t k) {
  const auto depth = static_cast<std::size_t>(reach.depth[k]);
  if (depth <= kShownSteps) return by_path(program, reach.path_to(static_cast<int>(k)));
  return by_steps(program, depth, reach.parent[k]);
}

// Unreachable nodes, nodes with no path to End, unmapped events; the summary's reachability
// lines. Returns the details' "nodes".
nlohmann::json report_reachability(const ir::Program& program, const Reachability& reach,
                                   const std::string& init_name, PassResult& out) {
  nlohmann::json nodes = nlohmann::json::array();
  std::vector<nlohmann::json> incoming = incoming_json(program, reach);
  out.summary.push_back("reachability from INITNODE " + init_name + ":");
  for (std::size_t k = 0; k < program.nodes.size(); ++k) {
    const ir::Node& node = program.nodes[k];
    const int ki = static_cast<int>(k);
    if (!reach.reachable[k]) {
      add_finding(out, FindingKind::Unreachable, ir::unreachable_message(program, ki),
                  node_where(program, k), node.name);
      out.summary.push_back("  " + node.name + ": not reachable");
    } else {
      if (!reach.reaches_end[k])
        add_finding(out, FindingKind::NoPathToEnd, ir::no_path_to_end_message(program, ki),
                    node_where(program, k), node.name);
      out.summary.push_back(
          "  " + node.name + ": " +
          (ki == program.initial_node ? std::string("initial node") : by_path(program, reach, k)));
    }
    nodes.push_back(node_json(program, reach, k, std::move(incoming[k])));
  }
  for (const ir::UnmappedEvent& u : reach.fault_stops)
    if (reach.reachable[static_cast<std::size_t>(u.node)])
      out.summary.push_back("  fault stop: " + ir::fault_stop_message(program, u));
  // Declared events with no transition.
  for (const ir::UnmappedEvent& u : reach.unmapped) {
    const auto k = static_cast<std::size_t>(u.node);
    const ir::Node& node = program.nodes[k];
    Finding* f =
        add_finding(out, FindingKind::UnmappedEvent, ir::unmapped_event_message(program, u),
                    node_where(program, k), node.name);
    f->events.push_back(ir::event_name(program, u.node, u.event));
    if (static_cast<std::size_t>(u.event) < node.events.size())
      f->notes.push_back({"'" + f->events.back() + "' is declared here",
                          node.events[static_cast<std::size_t>(u.event)].loc});
  }
  out.summary.push_back(std::string("  End: ") +
                        (reach.end_reachable ? by_path(program, reach.end_path) : "not reachable"));
  return nodes;
}

// One zero-time cycle as a finding: Zeno when decided (a note when a sensor-driven event must
// fire on the first cycle after entry: the sensor's timing decides, not the model; language.md
// 5.6), unknown when an over-approximation left it undecided.
void report_zero_time_cycle(const ir::Program& program, const ZeroTimeCycle& c, PassResult& out) {
  const std::string path = format_path(program, c.steps);
  const FindingKind kind = c.decided ? FindingKind::Zeno : FindingKind::Unknown;
  std::string sensor;
  for (const Step& s : c.steps) {
    const ir::Event& ev =
        program.nodes[static_cast<std::size_t>(s.from)].events[static_cast<std::size_t>(s.event)];
    if (!ev.guard && sensor.empty()) sensor = ev.name;
  }
  std::string message =
      c.decided ? "zero-time cycle (Zeno candidate): " + path + " can fire with no time passing"
                : "cycle " + path +
                      " may fire with no time passing: not decided (a nonlinear guard, "
                      "invariant or reset was over-approximated)";
  if (c.decided && !sensor.empty())
    message += " if the sensor-driven event '" + sensor +
               "' fires on the first cycle after entry (the sensor decides, not the model)";
  if (c.decided && !c.witness.empty()) {
    message += ", e.g. from " + format_witness(c.witness);
  }
  Finding* f = add_finding(out, kind, message, transition_loc(program, c.steps.front()),
                           program.node_name(c.steps.front().from));
  if (c.decided && !sensor.empty()) f->severity = dsl::Severity::Note;
  f->check = c.decided ? "" : "zeno";
  f->witness = c.witness;
  for (const Step& s : c.steps) {
    const ir::Node& node = program.nodes[static_cast<std::size_t>(s.from)];
    const ir::Event& ev = node.events[static_cast<std::size_t>(s.event)];
    f->events.push_back(ev.name);
    f->cycle.push_back(node.name);
    f->notes.push_back(
        {node.name + " -[" + ev.name + "]-> " + program.node_name(s.to) +
             (ev.guard ? "" : " ('" + ev.name + "' is sensor-driven: it may fire at any time)"),
         transition_loc(program, s)});
  }
  f->cycle.push_back(program.node_name(c.steps.front().from));
}

// REACH: a node that no path of transitions reaches is never reached, in any time.
void reach_properties(const ir::Program& program, const Reachability& reach, PassResult& out) {
  if (!program.verify) return;
  for (std::size_t i = 0; i < program.verify->reach.size(); ++i) {
    const int target = program.verify->reach[i].node;
    const bool reachable = target == ir::kEndNode
                               ? reach.end_reachable
                               : target >= 0 &&
                                     static_cast<std::size_t>(target) < reach.reachable.size() &&
                                     reach.reachable[static_cast<std::size_t>(target)];
    if (!reachable)
      out.properties.push_back(
          {PropertyKind::Reach,
           static_cast<int>(i),
           PropertyStatus::Failed,
           "no path of transitions from INITNODE reaches " + program.node_name(target),
           {},
           ""});
  }
}

}  // namespace

PassResult DiscretePass::run(const AnalysisContext& ctx) const {
  const ir::Program& program = ctx.program;
  PassResult out;
  out.pass = std::string(name());
  const Reachability reach = compute_reachability(program);
  const std::string init_name =
      program.initial_node >= 0 && program.initial_node < static_cast<int>(program.nodes.size())
          ? program.node_name(program.initial_node)
          : std::string("(none)");
  const nlohmann::json nodes = report_reachability(program, reach, init_name, out);

  // Zero-time cycles.
  bool truncated = false;
  const auto cycles = find_zero_time_cycles(program, ctx.model, ctx.options.max_cycles, truncated);
  for (const ZeroTimeCycle& c : cycles) report_zero_time_cycle(program, c, out);
  if (truncated) {
    Finding* f = add_finding(out, FindingKind::Unknown,
                             "more than " + std::to_string(ctx.options.max_cycles) +
                                 " candidate zero-time cycles: the rest were not examined",
                             program.initial_loc, "");
    f->check = "zeno";
  }

  out.details = {{"initial", init_name},
                 {"nodes", nodes},
                 {"end_reachable", reach.end_reachable},
                 {"end_path", steps_json(program, reach.end_path)}};
  reach_properties(program, reach, out);
  return out;
}

}  // namespace mmca::analysis
