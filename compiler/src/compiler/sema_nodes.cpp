// Phase 3 of the checker: nodes. Names first (transitions may point forward), then each node's
// TYPE, transitions and parameter values; the INITNODE header.
#include "sema.hpp"

namespace mmca::compiler::detail {

void Sema::check_nodes(const ast::File& spec) {
  if (!spec.nodes.empty() && spec.interface_headers.empty())
    report(DiagKind::MissingInterface, file_start(spec),
           "the spec has nodes but no 'INTERFACE = name;' header (which hardware it runs on)");

  // Pass 1: names, so that transitions may point forward.
  std::vector<const ast::Node*> accepted;  // nodes that made it into the program, in order
  node_index_.reserve(spec.nodes.size());
  for (const auto& n : spec.nodes) {
    if (n.names.empty()) {
      if (!n.syntax_error)
        report(DiagKind::MissingNodeName, n.begin_range, "node without 'NAME = name;'");
      continue;
    }
    const ast::NodeField& nm = n.names[0];
    for (std::size_t i = 1; i < n.names.size(); ++i)
      report(DiagKind::DuplicateNodeItem, n.names[i].range, "a second NAME in one node")
          .note("the first is here", nm.range);
    if (nm.value.text == "End") {
      report(DiagKind::NodeNamedEnd, nm.value.range,
             "a node cannot be named 'End': End is the reserved terminal node");
      continue;
    }
    auto [it, inserted] = node_index_.emplace(nm.value.text, static_cast<int>(accepted.size()));
    if (!inserted) {
      report(DiagKind::DuplicateNode, nm.value.range,
             "node '" + str(nm.value.text) + "' is defined twice")
          .note("first defined here",
                accepted[static_cast<std::size_t>(it->second)]->names[0].value.range);
      continue;
    }
    accepted.push_back(&n);
  }
  // Pass 2: the nodes, with End among the names a target may take.
  node_names_.reserve(accepted.size() + 1);
  for (const auto* n : accepted) node_names_.emplace_back(n->names[0].value.text);
  node_names_.emplace_back("End");
  program_.nodes.reserve(accepted.size());
  accepted_ = accepted;
  for (const auto* n : accepted) program_.nodes.push_back(check_node(*n));
  node_names_.pop_back();
}

ir::Node Sema::check_node(const ast::Node& n) {
  ir::Node out;
  const ast::NodeField& nm = n.names[0];
  out.name = str(nm.value.text);
  out.loc = loc_(n.range);
  out.name_loc = loc_(nm.value.range);
  const std::string who = "node '" + out.name + "'";
  TypeInfo* type = node_type(n, who, out);
  node_transitions(n, type, who, out);
  if (!type || !type->checkable) return out;
  if (!node_params(n, *type, who, out)) return out;
  map_type_vars(*type);
  if (!node_entry_ranges(n, *type, who)) return out;
  if (check_only_) return out;  // the checks are done; instantiation reports nothing
  lower_node_model(*type, out);
  return out;
}

TypeInfo* Sema::node_type(const ast::Node& n, const std::string& who, ir::Node& out) {
  if (n.types.empty()) {
    if (!n.syntax_error)
      report(DiagKind::MissingNodeType, n.names[0].range, who + " has no 'TYPE = primitive;'");
    return nullptr;
  }
  for (std::size_t i = 1; i < n.types.size(); ++i)
    report(DiagKind::DuplicateNodeItem, n.types[i].range, "a second TYPE in " + who)
        .note("the first is here", n.types[0].range);
  const ast::Ident& tn = n.types[0].value;
  auto it = type_index_.find(tn.text);
  if (it == type_index_.end()) {
    auto& d = report(
        DiagKind::UnknownType, tn.range,
        "unknown primitive type '" + str(tn.text) + "'" + dsl::did_you_mean(tn.text, type_names_));
    if (loaded_.interface_missing)
      d.note("the interface library was not found, so its primitives are unknown");
    out.type = str(tn.text);
    return nullptr;
  }
  TypeInfo* type = &types_[static_cast<std::size_t>(it->second)];
  out.type = type->ir.name;
  out.type_index = type->index;
  return type;
}

// Transitions: targets always; events only against a checkable type.
void Sema::node_transitions(const ast::Node& n, const TypeInfo* type, const std::string& who,
                            ir::Node& out) {
  // Duplicate events: a linear scan over the node's few transitions (a map for many).
  std::unordered_map<std::string_view, SourceRange> seen_event;
  const bool many = n.transitions.size() > 16;
  auto first_for_event = [&](const ast::TransitionItem& tr) -> const SourceRange* {
    if (many) {
      auto [sit, inserted] = seen_event.emplace(tr.event.text, tr.range);
      return inserted ? nullptr : &sit->second;
    }
    for (const auto& other : n.transitions) {
      if (&other == &tr) return nullptr;
      if (other.event.text == tr.event.text) return &other.range;
    }
    return nullptr;
  };
  out.transitions.reserve(n.transitions.size());
  for (const auto& tr : n.transitions) {
    int target = ir::kEndNode;
    bool ok = true;
    if (tr.target.text != "End") {
      auto it = node_index_.find(tr.target.text);
      if (it == node_index_.end()) {
        node_names_.emplace_back("End");
        report(DiagKind::UnknownTarget, tr.target.range,
               "unknown target node '" + str(tr.target.text) + "'" +
                   dsl::did_you_mean(tr.target.text, node_names_));
        node_names_.pop_back();
        ok = false;
      } else {
        target = it->second;
      }
    }
    if (const SourceRange* first = first_for_event(tr)) {
      report(DiagKind::DuplicateTransition, tr.event.range,
             "a second transition for event '" + str(tr.event.text) + "' in " + who)
          .note("the first is here", *first);
      continue;
    }
    if (!type || !type->checkable) continue;
    auto eit = type->event_index.find(tr.event.text);
    if (eit == type->event_index.end()) {
      std::vector<std::string> events(type->ir.events.begin(), type->ir.events.end());
      std::string list;
      for (const auto& e : events) list += (list.empty() ? "" : ", ") + e;
      report(DiagKind::UndeclaredEvent, tr.event.range,
             "primitive '" + type->ir.name + "' declares no event '" + str(tr.event.text) + "'" +
                 dsl::did_you_mean(tr.event.text, events))
          .note("its events are: " + (list.empty() ? std::string("(none)") : list),
                type->decl->name.range);
      continue;
    }
    if (!ok) continue;
    ir::Transition t;
    t.event = eit->second;
    t.target = target;
    t.loc = loc_(tr.range);
    out.transitions.push_back(t);
  }
}

// The node's parameter values (given, or the defaults), in SI into scratch_param_si_; false if
// one is missing or invalid (reported).
bool Sema::node_params(const ast::Node& n, const TypeInfo& type, const std::string& who,
                       ir::Node& out) {
  auto& given = scratch_given_;
  given.assign(type.params.size(), nullptr);
  for (const auto& pa : n.params) {
    auto it = type.param_index.find(pa.name.text);
    if (it == type.param_index.end()) {
      report(DiagKind::UnknownParameter, pa.name.range,
             "primitive '" + type.ir.name + "' has no parameter '" + str(pa.name.text) + "'" +
                 dsl::did_you_mean(pa.name.text, type.param_names))
          .note("'" + type.ir.name + "' is declared here", type.decl->name.range);
      continue;
    }
    auto& slot = given[static_cast<std::size_t>(it->second)];
    if (slot) {
      report(DiagKind::DuplicateParameter, pa.name.range,
             "parameter '" + str(pa.name.text) + "' is set twice in " + who)
          .note("first set here", slot->range);
      continue;
    }
    slot = &pa;
  }
  auto& param_si = scratch_param_si_;
  param_si.assign(type.params.size(), 0.0);
  scratch_slots_.assign(type.params.size(), 0);
  if (!check_only_) out.params.reserve(type.params.size());
  bool params_ok = true;
  for (std::size_t i = 0; i < type.params.size(); ++i) {
    const ParamInfo& p = type.params[i];
    std::optional<ir::ParamValue> v;
    if (given[i]) {
      if (!p.ok) {
        params_ok = false;
        continue;
      }
      v = param_value(given[i]->value, p, who);
      if (v) v->loc = loc_(given[i]->range);
      if (v && !v->numbers.empty() && type.param_used[i]) {
        report(DiagKind::IllTypedParameter, given[i]->value.range,
               who + ": parameter '" + p.ir.name + "' is used in the model of '" + type.ir.name +
                   "' and takes a single value, not a list");
        v.reset();
      }
    } else if (p.decl->default_value) {
      v = p.default_value;
      if (v) v->loc = p.ir.loc;
    } else if (!n.syntax_error) {
      report(DiagKind::MissingParameter, n.names[0].value.range,
             who + " does not set the required parameter '" + p.ir.name + "' of '" + type.ir.name +
                 "'")
          .note("'" + p.ir.name + "' is declared here without a default", p.decl->range_of_decl);
    }
    if (!v) {
      params_ok = false;
      continue;
    }
    for (const auto& o : overrides_) {
      if (o.node == out.name && o.param == p.ir.name && v->kind != ir::ParamKind::Symbol) {
        v->number = o.value;
        v->numbers.clear();
        scratch_slots_[i] = o.slot ? 1 : 0;
      }
    }
    param_si[i] = v->number;
    if (!check_only_) out.params.push_back(std::move(*v));
  }
  return params_ok;
}

void Sema::check_initnode(const ast::File& spec) {
  const auto& headers = spec.initnode_headers;
  if (headers.empty()) {
    if (!spec.nodes.empty())
      report(DiagKind::MissingInitNode, file_start(spec),
             "the spec has nodes but no 'INITNODE = name;' header (where the automaton starts)");
    return;
  }
  for (std::size_t i = 1; i < headers.size(); ++i)
    report(DiagKind::DuplicateHeader, headers[i].range, "a second 'INITNODE' header")
        .note("the first is here", headers[0].range);
  const ast::Ident& name = headers[0].name;
  program_.initial_loc = loc_(headers[0].range);
  auto it = node_index_.find(name.text);
  if (it == node_index_.end()) {
    report(DiagKind::UndefinedInitNode, name.range,
           "INITNODE names no node: '" + str(name.text) + "'" +
               dsl::did_you_mean(name.text, node_names_));
    return;
  }
  program_.initial_node = it->second;
}

}  // namespace mmca::compiler::detail
