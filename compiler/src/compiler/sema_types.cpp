// Phase 2 of the checker: primitive types. PARAMs (kinds, units, ranges, defaults), VARs,
// INPUTs, the model (ENTRY, FLOW, INVARIANT: the contract analyses and runtime read) and
// EVENTs with their WHEN guards, each lowered to a template over the type's own names.
#include <algorithm>

#include "sema.hpp"

namespace mmca::compiler::detail {

using ir::Dim;

bool Sema::declare(TypeInfo& t, std::string_view name, SourceRange where, const char* what) {
  if (name == ir::kClockName) {
    report(DiagKind::ReservedName, where,
           std::string(what) + " '" + str(name) + "' in primitive '" + t.ir.name +
               "': t_node is the built-in time-in-node clock (s), declared in every primitive");
    return false;
  }
  auto it = declared_.find(name);
  if (it != declared_.end()) {
    report(DiagKind::DuplicateDeclaration, where,
           std::string(what) + " '" + str(name) + "' is declared twice in primitive '" + t.ir.name +
               "'")
        .note("first declared here", it->second);
    return false;
  }
  declared_.emplace(name, where);
  return true;
}

void Sema::check_type(TypeInfo& t) {
  const ast::Primitive& p = *t.decl;
  t.ir.name = str(p.name.text);
  t.ir.loc = loc_(p.range);
  declared_.clear();
  check_type_params(t);
  check_type_vars(t);
  check_type_inputs(t);
  if (!t.symbols.count("pi")) t.symbols.emplace("pi", pi_symbol());
  declare_clock(t);
  check_type_model(t);
  // More VARs than the built-in clock, or any model item.
  t.ir.has_model = t.vars.size() > 1 || !t.flows.empty() || !t.entries.empty() ||
                   !t.range_entries.empty() || t.invariant.has_value() ||
                   std::any_of(t.events.begin(), t.events.end(),
                               [](const EventInfo& e) { return e.guard.has_value(); });
  program_.types.push_back(t.ir);
}

// The built-in clock t_node, the last VAR of every type (language.md 5.6; clock.cpp).
void Sema::declare_clock(TypeInfo& t) {
  VarInfo v;
  v.name = ir::kClockName;
  v.unit = ir::Unit{ir::Dim::time(), 1.0};
  v.declared = t.decl->name.range;
  v.loc = t.ir.loc;
  Symbol s;
  s.kind = Symbol::Kind::Var;
  s.index = static_cast<int>(t.vars.size());
  s.dim = v.unit.dim;
  s.declared = v.declared;
  t.symbols.insert_or_assign(v.name, s);
  t.var_index.insert_or_assign(v.name, static_cast<int>(t.vars.size()));
  t.vars.push_back(v);
}

// Whether a primitive's model or the VERIFY block reads the clock.
bool Sema::clock_used() const {
  for (const TypeInfo& t : types_) {
    const auto it = t.var_index.find(ir::kClockName);
    if (it == t.var_index.end()) continue;
    const int c = it->second;
    auto reads = [&](const ir::Expr& e) { return reads_var(e, c); };
    for (const auto& f : t.flows)
      if (reads(f.tmpl)) return true;
    for (const auto& f : t.entries)
      if (reads(f.tmpl)) return true;
    for (const auto& r : t.range_entries)
      if (reads(r.lo) || reads(r.hi)) return true;
    if (t.invariant && reads(*t.invariant)) return true;
    for (const auto& e : t.events)
      if (e.guard && reads(*e.guard)) return true;
  }
  return program_reads_clock(program_);
}

ParamInfo Sema::check_param_decl(TypeInfo& t, const ast::ParamDecl& d) {
  ParamInfo pi;
  pi.decl = &d;
  pi.ir.name = str(d.name.text);
  pi.ir.loc = loc_(d.range_of_decl);
  pi.ir.has_default = d.default_value.has_value();
  switch (d.type.kind) {
    case ast::ParamType::Kind::Symbol:
      pi.ir.kind = ir::ParamKind::Symbol;
      break;
    case ast::ParamType::Kind::Int:
      pi.ir.kind = ir::ParamKind::Int;
      break;
    case ast::ParamType::Kind::Bool:
      pi.ir.kind = ir::ParamKind::Bool;
      break;
    case ast::ParamType::Kind::Quantity: {
      pi.ir.kind = ir::ParamKind::Quantity;
      auto u = resolve_unit(d.type.unit, diag_);
      if (!u) {
        pi.ok = false;
        break;
      }
      pi.unit = *u;
      pi.unit_name = unit_text(sources_, d.type.unit);
      pi.ir.dim = u->dim;
      break;
    }
  }
  if (d.range && pi.ok) {
    if (pi.ir.kind == ir::ParamKind::Symbol || pi.ir.kind == ir::ParamKind::Bool) {
      report(DiagKind::IllTypedParameter, d.range->range,
             "a range on a SYMBOL or BOOL parameter ('" + pi.ir.name + "') means nothing");
      pi.ok = false;
    } else {
      const ir::Unit unit = pi.ir.kind == ir::ParamKind::Int ? ir::Unit{} : pi.unit;
      auto r = range_si(*d.range, unit, pi.ir.kind == ir::ParamKind::Int ? "1" : pi.unit_name,
                        "range of parameter '" + pi.ir.name + "'");
      if (r)
        pi.ir.range = r;
      else
        pi.ok = false;
    }
  }
  if (d.default_value && pi.ok) {
    pi.default_value =
        param_value(*d.default_value, pi, "default of '" + t.ir.name + "." + pi.ir.name + "'");
    if (pi.default_value)
      pi.default_value->is_default = true;
    else
      pi.ok = false;
  }
  return pi;
}

void Sema::check_type_params(TypeInfo& t) {
  for (const auto& d : t.decl->params) {
    if (!declare(t, d.name.text, d.name.range, "parameter")) continue;
    ParamInfo pi = check_param_decl(t, d);
    Symbol s;
    s.kind = pi.ir.kind == ir::ParamKind::Bool ? Symbol::Kind::Bool : Symbol::Kind::Param;
    s.index = static_cast<int>(t.params.size());
    s.dim = pi.ir.dim;
    s.symbol_param = pi.ir.kind == ir::ParamKind::Symbol;
    s.declared = d.range_of_decl;
    t.symbols.emplace(d.name.text, s);
    t.param_index.emplace(d.name.text, static_cast<int>(t.params.size()));
    t.ir.params.push_back(pi.ir);
    t.params.push_back(std::move(pi));
  }
  t.param_used.assign(t.params.size(), false);
  for (const auto& info : t.params) t.param_names.push_back(info.ir.name);
}

void Sema::check_type_vars(TypeInfo& t) {
  for (const auto& d : t.decl->vars) {
    if (!declare(t, d.name.text, d.name.range, "variable")) continue;
    VarInfo v;
    v.name = d.name.text;
    v.declared = d.name.range;
    v.loc = loc_(d.decl_range);
    auto u = resolve_unit(d.unit, diag_);
    if (!u) continue;
    v.unit = *u;
    if (d.range)
      v.range = range_si(*d.range, v.unit, unit_text(sources_, d.unit),
                         "range of variable '" + str(d.name.text) + "'");
    Symbol s;
    s.kind = Symbol::Kind::Var;
    s.index = static_cast<int>(t.vars.size());
    s.dim = v.unit.dim;
    s.declared = d.decl_range;
    t.symbols.emplace(d.name.text, s);
    t.var_index.emplace(d.name.text, static_cast<int>(t.vars.size()));
    t.vars.push_back(v);
  }
}

void Sema::check_type_inputs(TypeInfo& t) {
  for (const auto& d : t.decl->inputs) {
    if (!declare(t, d.name.text, d.name.range, "input")) continue;
    auto u = resolve_unit(d.unit, diag_);
    if (!u) continue;
    auto r = range_si(d.range, *u, unit_text(sources_, d.unit),
                      "range of input '" + str(d.name.text) + "'");
    if (!r) continue;
    ir::Input in;
    in.name = str(d.name.text);
    in.dim = u->dim;
    in.range = *r;
    in.loc = loc_(d.decl_range);
    Symbol s;
    s.kind = Symbol::Kind::Input;
    s.index = static_cast<int>(t.inputs.size());
    s.dim = u->dim;
    s.declared = d.decl_range;
    t.symbols.emplace(d.name.text, s);
    t.inputs.push_back(std::move(in));
  }
}

namespace {
bool reads_input(const ir::Expr& e) {
  if (e.op == ir::Op::Input) return true;
  return std::any_of(e.args.begin(), e.args.end(),
                     [](const ir::Expr& a) { return reads_input(a); });
}
}  // namespace

// ENTRY and FLOW: the VAR they set, once each. The variable's index, or -1 (reported).
int Sema::model_target(TypeInfo& t, const ast::Ident& var, const char* what, SeenTargets& seen) {
  if (var.text == ir::kClockName) {
    report(DiagKind::ReservedName, var.range,
           std::string(what) +
               " for the built-in clock t_node: its flow is 1 and it is "
               "reset to 0 on entering every node");
    return -1;
  }
  auto it = t.var_index.find(var.text);
  if (it == t.var_index.end()) {
    std::vector<std::string> vars;
    for (const auto& v : t.vars) vars.emplace_back(v.name);
    std::string msg = std::string(what) + " for '" + str(var.text) + "', which is not a VAR of '" +
                      t.ir.name + "'" + dsl::did_you_mean(var.text, vars);
    report(DiagKind::FlowForUndeclaredVar, var.range, msg);
    return -1;
  }
  auto [sit, inserted] = seen.emplace(var.text, var.range);
  if (!inserted) {
    report(DiagKind::DuplicateFlow, var.range,
           std::string("a second ") + what + " for '" + str(var.text) + "' in '" + t.ir.name + "'")
        .note("the first is here", sit->second);
    return -1;
  }
  return it->second;
}

// ENTRY x = e (a reset), or ENTRY x IN [lo, hi] (a range: bounds that read no INPUT, lo <= hi).
void Sema::check_type_entry(TypeInfo& t, TypeScope& scope, const ast::EntryDecl& d,
                            SeenTargets& seen) {
  Typed v = lower_expr(d.value, scope, ctx_);
  std::optional<Typed> hi;
  if (d.hi) hi = lower_expr(*d.hi, scope, ctx_);
  const int var = model_target(t, d.var, "ENTRY", seen);
  if (var < 0) return;
  const auto& vi = t.vars[static_cast<std::size_t>(var)];
  const std::string name = "'" + str(d.var.text) + "'";
  if (!hi) {
    if (require_dim(v, vi.unit.dim, d.value, "the ENTRY value of " + name, ctx_))
      t.entries.push_back({var, std::move(v.e), loc_(d.range)});
    return;
  }
  const bool lo_ok = require_dim(v, vi.unit.dim, d.value, "the ENTRY lower bound of " + name, ctx_);
  if (!require_dim(*hi, vi.unit.dim, *d.hi, "the ENTRY upper bound of " + name, ctx_) || !lo_ok)
    return;
  const ast::Expr* input_at = reads_input(v.e) ? &d.value : reads_input(hi->e) ? &*d.hi : nullptr;
  if (input_at) {
    report(DiagKind::InputInEntryRange, input_at->range,
           "the ENTRY range of " + name +
               " reads an INPUT: its bounds are fixed on entry by the parameters and the "
               "state before it");
    return;
  }
  RangeEntryInfo r{var, std::move(v.e), std::move(hi->e), loc_(d.range), d.range};
  if (!entry_range_ordered(r.lo, r.hi, r.declared, "ENTRY " + str(d.var.text))) return;
  t.range_entries.push_back(std::move(r));
}

void Sema::check_type_model(TypeInfo& t) {
  const ast::Primitive& p = *t.decl;
  TypeScope scope(t);
  SeenTargets seen_entry, seen_flow;
  for (const auto& d : p.entries) check_type_entry(t, scope, d, seen_entry);
  for (const auto& d : p.flows) {
    Typed v = lower_expr(d.rhs, scope, ctx_);
    const int var = model_target(t, d.var, "FLOW", seen_flow);
    if (var < 0) continue;
    const auto& vi = t.vars[static_cast<std::size_t>(var)];
    if (!require_dim(v, vi.unit.dim / Dim::time(), d.rhs, "the flow " + str(d.var.text) + "'",
                     ctx_))
      continue;
    t.flows.push_back({var, std::move(v.e), loc_(d.range)});
  }
  // INVARIANT: several are one conjunction.
  for (const auto& d : p.invariants) {
    Typed v = lower_expr(d.predicate, scope, ctx_);
    if (!require_predicate(v, d.predicate, "the invariant", ctx_)) continue;
    if (!t.invariant) {
      t.invariant = std::move(v.e);
    } else {  // one flat AND however many invariants (make_op splices the first argument)
      const ir::SourceLoc loc = t.invariant->loc;
      t.invariant = ir::make_op(ir::Op::And, {std::move(*t.invariant), std::move(v.e)}, loc);
    }
  }
  check_type_events(t, scope);
}

// EVENTs, in declaration order (the integer jumpTo() returns).
void Sema::check_type_events(TypeInfo& t, TypeScope& scope) {
  for (const auto& d : t.decl->events) {
    if (!declare(t, d.name.text, d.name.range, "event")) continue;
    EventInfo ev;
    ev.name = d.name.text;
    ev.fault = d.fault;
    ev.declared = d.range;
    ev.loc = loc_(d.range);
    if (d.when) {
      Typed v = lower_expr(*d.when, scope, ctx_);
      if (require_predicate(v, *d.when, "the WHEN condition of '" + str(d.name.text) + "'", ctx_))
        ev.guard = std::move(v.e);
    }
    t.event_index.emplace(d.name.text, static_cast<int>(t.events.size()));
    t.ir.events.push_back(str(d.name.text));
    if (d.fault) t.ir.fault_events.push_back(str(d.name.text));
    t.events.push_back(std::move(ev));
  }
}

}  // namespace mmca::compiler::detail
