// Phase 4 of the checker, the lowering: a node's model is its type's templates with the node's
// parameter values folded in (SI) and the type's variables mapped to the program's.
#include "sema.hpp"

namespace mmca::compiler::detail {

// The first node of a type gives its variables their program indices (one variable per name).
void Sema::map_type_vars(TypeInfo& type) {
  if (!type.var_map.empty() || type.vars.empty()) return;
  for (const auto& v : type.vars) {
    auto it = var_index_.find(v.name);
    if (it == var_index_.end()) {
      it = var_index_.emplace(v.name, static_cast<int>(program_.variables.size())).first;
      ir::Variable var;
      var.name = str(v.name);
      var.dim = v.unit.dim;
      var.range = v.range;
      var.loc = v.loc;
      program_.variables.push_back(std::move(var));
    }
    type.var_map.push_back(it->second);
  }
}

// The model, instantiated with this node's values (scratch_param_si_, from node_params; the
// parameters in scratch_slots_ stay slots, ParamOverride::slot).
void Sema::lower_node_model(const TypeInfo& type, ir::Node& out) {
  const auto& param_si = scratch_param_si_;
  const auto& slots = scratch_slots_;
  out.inputs = type.inputs;
  out.flows.reserve(type.flows.size());
  for (const auto& f : type.flows)
    out.flows.push_back({type.var_map[static_cast<std::size_t>(f.var)],
                         instantiate(f.tmpl, param_si, type.var_map, slots), f.loc});
  for (const auto& f : type.entries)
    out.entry.push_back({type.var_map[static_cast<std::size_t>(f.var)],
                         instantiate(f.tmpl, param_si, type.var_map, slots), f.loc});
  for (const auto& r : type.range_entries)
    out.entry_ranges.push_back({type.var_map[static_cast<std::size_t>(r.var)],
                                instantiate(r.lo, param_si, type.var_map, slots),
                                instantiate(r.hi, param_si, type.var_map, slots), r.loc});
  if (type.invariant) out.invariant = instantiate(*type.invariant, param_si, type.var_map, slots);
  out.events.reserve(type.events.size());
  for (const auto& e : type.events) {
    ir::Event ev;
    ev.name = str(e.name);
    ev.fault = e.fault;
    ev.loc = e.loc;
    if (e.guard) ev.guard = instantiate(*e.guard, param_si, type.var_map, slots);
    out.events.push_back(std::move(ev));
  }
}

namespace {
// The value of a folded constant (not a parameter placeholder or slot, not a predicate).
std::optional<double> constant_of(const ir::Expr& e) {
  if (e.op != ir::Op::Const || e.index >= 0 || e.boolean) return std::nullopt;
  return e.value;
}
}  // namespace

bool Sema::entry_range_ordered(const ir::Expr& lo, const ir::Expr& hi, SourceRange where,
                               const std::string& what) {
  const auto a = constant_of(lo), b = constant_of(hi);
  if (!a || !b || *a <= *b) return true;
  report(DiagKind::InvalidRange, where,
         what + ": the lower bound " + format_number(*a) + " exceeds the upper bound " +
             format_number(*b) + " (SI): no value can be chosen on entry");
  return false;
}

// A range whose bounds read only parameters is constant once the node's values are in; one that
// reads the pre-state (or a swept slot) is checked by the analyses on the entry set instead.
bool Sema::node_entry_ranges(const ast::Node& n, const TypeInfo& type, const std::string& who) {
  bool ok = true;
  for (const auto& r : type.range_entries) {
    const ir::Expr lo = instantiate(r.lo, scratch_param_si_, type.var_map, scratch_slots_);
    const ir::Expr hi = instantiate(r.hi, scratch_param_si_, type.var_map, scratch_slots_);
    const auto a = constant_of(lo), b = constant_of(hi);
    if (!a || !b || *a <= *b) continue;
    std::string message = who;
    message += ": with its parameters the ENTRY range of '";
    message += str(type.vars[static_cast<std::size_t>(r.var)].name);
    message += "' is empty (lower bound ";
    message += format_number(*a);
    message += " exceeds upper bound ";
    message += format_number(*b);
    message += ", SI)";
    report(DiagKind::InvalidRange, n.names[0].value.range, message)
        .note("the ENTRY range is declared here", r.declared);
    ok = false;
  }
  return ok;
}

}  // namespace mmca::compiler::detail
