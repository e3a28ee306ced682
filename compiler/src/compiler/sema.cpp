// Semantic analysis and lowering: the checks of docs/language.md section 6 (names, types,
// parameters, units, ranges, models, VERIFY, structure) and the construction of ir::Program
// with every parameter folded into the node's expressions in SI.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>

#include "internal.hpp"

namespace mmca::compiler::detail {

namespace {

using ir::Dim;

std::string str(std::string_view s) {
  return std::string(s);
}

std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

bool in_range(double v, const ir::Range& r) {
  // Bounds and values went through the same unit conversions: allow for their rounding.
  const double tol = 1e-9 * std::max({1.0, std::abs(r.lo), std::abs(r.hi)});
  return v >= r.lo - tol && v <= r.hi + tol;
}

struct ParamInfo {
  const ast::ParamDecl* decl = nullptr;
  ir::ParamDecl ir;
  ir::Unit unit;  // declared unit (Quantity)
  std::string unit_name;
  bool ok = true;  // declaration valid
  std::optional<ir::ParamValue> default_value;
};

struct VarInfo {
  std::string_view name;
  ir::Unit unit;
  std::optional<ir::Range> range;
  SourceRange declared;
  ir::SourceLoc loc;
};

struct EventInfo {
  std::string_view name;
  std::optional<ir::Expr> guard;  // template
  SourceRange declared;
  ir::SourceLoc loc;
};

struct FlowInfo {
  int var = -1;  // type-local
  ir::Expr tmpl;
  ir::SourceLoc loc;
};

struct TypeInfo {
  const ast::Primitive* decl = nullptr;
  int index = -1;
  bool checkable = true;  // no syntax error inside: nodes of this type are checked against it
  ir::PrimitiveType ir;
  std::vector<ParamInfo> params;
  std::unordered_map<std::string_view, int> param_index;
  std::vector<VarInfo> vars;
  std::unordered_map<std::string_view, int> var_index;
  std::vector<ir::Input> inputs;
  std::vector<FlowInfo> flows;
  std::vector<FlowInfo> entries;
  std::optional<ir::Expr> invariant;
  std::vector<EventInfo> events;
  std::unordered_map<std::string_view, int> event_index;
  std::vector<std::string> param_names;  // for "did you mean"
  std::vector<bool> param_used;          // used in a model expression
  std::vector<int> var_map;              // type-local var -> program var (set when first used)
  std::unordered_map<std::string_view, Symbol> symbols;
};

class TypeScope final : public Scope {
 public:
  explicit TypeScope(TypeInfo& t) : t_(t) {}
  const Symbol* find(std::string_view name) const override {
    auto it = t_.symbols.find(name);
    if (it == t_.symbols.end()) return nullptr;
    if (it->second.kind == Symbol::Kind::Param || it->second.kind == Symbol::Kind::Bool)
      t_.param_used[static_cast<std::size_t>(it->second.index)] = true;
    return &it->second;
  }
  std::vector<std::string> names() const override {
    std::vector<std::string> n;
    for (const auto& [k, v] : t_.symbols) n.emplace_back(k);
    std::sort(n.begin(), n.end());
    return n;
  }
  std::string what() const override {
    return "the model of primitive '" + str(t_.ir.name) + "' (its PARAMs, VARs, INPUTs, pi)";
  }

 private:
  TypeInfo& t_;
};

class MapScope final : public Scope {
 public:
  std::unordered_map<std::string_view, Symbol> symbols;
  std::string description;
  const Symbol* find(std::string_view name) const override {
    auto it = symbols.find(name);
    return it == symbols.end() ? nullptr : &it->second;
  }
  std::vector<std::string> names() const override {
    std::vector<std::string> n;
    for (const auto& [k, v] : symbols) n.emplace_back(k);
    std::sort(n.begin(), n.end());
    return n;
  }
  std::string what() const override { return description; }
};

Symbol pi_symbol() {
  Symbol s;
  s.kind = Symbol::Kind::Constant;
  s.value = std::numbers::pi;
  s.dim = Dim::none();
  return s;
}

class Analyzer {
 public:
  Analyzer(const dsl::SourceManager& sources, const Loaded& loaded,
           dsl::DiagnosticEngine& diagnostics, bool check_only,
           const std::vector<ParamOverride>& overrides)
      : sources_(sources),
        loaded_(loaded),
        diag_(diagnostics),
        check_only_(check_only),
        loc_(sources),
        ctx_{sources, diagnostics, loc_},
        overrides_(overrides) {}

  std::optional<ir::Program> run(CompileResult& counts) {
    // Names are for display; the IR's JSON must be valid UTF-8 whatever bytes a path holds.
    for (int i = 0; i < sources_.file_count(); ++i)
      program_.files.push_back(dsl::valid_utf8(sources_.name(i)));
    check_library_items();
    collect_declarations();
    for (auto& t : types_) check_type(t);
    check_var_units();
    check_interface();
    const auto& spec = loaded_.files[0].ast;
    check_nodes(spec);
    check_initnode(spec);
    check_verify(spec);
    finish_clock(program_, clock_used());
    counts.node_count = program_.nodes.size();
    counts.variable_count = program_.variables.size();
    counts.type_count = program_.types.size();
    if (diag_.has_errors()) return std::nullopt;
    check_structure();
    if (check_only_) return std::nullopt;
    return std::move(program_);
  }

 private:
  // ---- helpers ------------------------------------------------------------------------------
  dsl::Diagnostic& report(DiagKind k, SourceRange r, std::string message) {
    return diag_.report(k, r, std::move(message));
  }
  SourceRange file_start(const ast::File& f) const { return {f.file, 0, 0}; }

  // A quantity in SI, given the unit a bare number takes. Reports E0506.
  std::optional<double> quantity_si(const ast::Quantity& q, const ir::Unit& expected,
                                    const std::string& expected_name, const std::string& what) {
    if (!q.unit) return q.value * expected.to_si;
    auto u = resolve_unit(*q.unit);
    if (!u) return std::nullopt;  // unknown unit, reported by the parser
    if (u->dim != expected.dim) {
      report(DiagKind::UnitMismatch, q.range,
             what + ": '" + str(sources_.text(q.range)) + "' is not convertible to " +
                 expected_name + " (" + dim_text(u->dim) + " vs " + dim_text(expected.dim) + ")");
      return std::nullopt;
    }
    return q.value * u->to_si;
  }

  std::optional<ir::Range> range_si(const ast::Range& r, const ir::Unit& expected,
                                    const std::string& expected_name, const std::string& what) {
    auto lo = quantity_si(r.lo, expected, expected_name, what);
    auto hi = quantity_si(r.hi, expected, expected_name, what);
    if (!lo || !hi) return std::nullopt;
    if (*lo > *hi) {
      report(DiagKind::InvalidRange, r.range, what + ": the lower bound exceeds the upper bound");
      return std::nullopt;
    }
    return ir::Range{*lo, *hi};
  }

  std::string shown(double si, const ParamInfo& p) const {
    if (p.ir.kind != ir::ParamKind::Quantity) return format_number(si);
    std::string s = format_number(si / p.unit.to_si);
    if (p.unit_name != "1") s += " " + p.unit_name;
    return s;
  }
  std::string shown_range(const ir::Range& r, const ParamInfo& p) const {
    std::string s =
        "[" + format_number(r.lo / p.unit.to_si) + ", " + format_number(r.hi / p.unit.to_si) + "]";
    if (p.ir.kind == ir::ParamKind::Quantity && p.unit_name != "1") s += " " + p.unit_name;
    return s;
  }

  const char* kind_text(const ParamInfo& p) const {
    switch (p.ir.kind) {
      case ir::ParamKind::Quantity:
        return "a number";
      case ir::ParamKind::Symbol:
        return "a symbol (a name)";
      case ir::ParamKind::Int:
        return "an integer";
      case ir::ParamKind::Bool:
        return "TRUE or FALSE";
    }
    return "";
  }
  static std::string value_text(const ast::Value& v) {
    switch (v.kind) {
      case ast::Value::Kind::Quantity:
        return "a number";
      case ast::Value::Kind::Ident:
        return "the name '" + str(v.ident.text) + "'";
      case ast::Value::Kind::String:
        return "a string";
      case ast::Value::Kind::Bool:
        return v.boolean ? "TRUE" : "FALSE";
      case ast::Value::Kind::List:
        return "a list";
      case ast::Value::Kind::Error:
        return "an invalid value";
    }
    return "";
  }

  // A node's (or a default's) value for parameter p. Reports E0503, E0505, E0506.
  std::optional<ir::ParamValue> param_value(const ast::Value& v, const ParamInfo& p,
                                            const std::string& who) {
    ir::ParamValue out;
    out.name = p.ir.name;
    out.kind = p.ir.kind;
    out.dim = p.ir.dim;
    out.loc = loc_(v.range);
    auto ill = [&](const std::string& expected) -> std::optional<ir::ParamValue> {
      report(DiagKind::IllTypedParameter, v.range,
             who + ": parameter '" + p.ir.name + "' takes " + expected + ", found " + value_text(v))
          .note("'" + p.ir.name + "' declared here", p.decl->range_of_decl);
      return std::nullopt;
    };
    auto check_range = [&](double si, SourceRange where) {
      if (p.ir.range && !in_range(si, *p.ir.range)) {
        report(DiagKind::ValueOutOfRange, where,
               who + ": " + p.ir.name + " = " + shown(si, p) + " is out of its range " +
                   shown_range(*p.ir.range, p))
            .note("the range is declared here", p.decl->range_of_decl);
        return false;
      }
      return true;
    };
    const std::string what = who + ": parameter '" + p.ir.name + "'";
    switch (p.ir.kind) {
      case ir::ParamKind::Quantity: {
        if (v.kind == ast::Value::Kind::Quantity) {
          auto si = quantity_si(v.quantity, p.unit, p.unit_name, what);
          if (!si || !check_range(*si, v.range)) return std::nullopt;
          out.number = *si;
          return out;
        }
        if (v.kind == ast::Value::Kind::List) {
          bool ok = true;
          for (const auto& el : v.list) {
            if (el.kind != ast::Value::Kind::Quantity) {
              report(DiagKind::IllTypedParameter, el.range,
                     what + " takes a list of numbers, found " + value_text(el));
              ok = false;
              continue;
            }
            auto si = quantity_si(el.quantity, p.unit, p.unit_name, what);
            if (!si || !check_range(*si, el.range)) {
              ok = false;
              continue;
            }
            out.numbers.push_back(*si);
          }
          if (!ok) return std::nullopt;
          out.number = out.numbers.empty() ? 0.0 : out.numbers[0];
          return out;
        }
        return ill(std::string("a number in ") + p.unit_name);
      }
      case ir::ParamKind::Symbol:
        if (v.kind == ast::Value::Kind::Ident) {
          out.symbol = str(v.ident.text);
          return out;
        }
        if (v.kind == ast::Value::Kind::String) {
          out.symbol = dsl::valid_utf8(v.string);
          return out;
        }
        return ill("a symbol (a name)");
      case ir::ParamKind::Int:
        if (v.kind == ast::Value::Kind::Quantity && v.quantity.is_integer && !v.quantity.unit) {
          if (!check_range(v.quantity.value, v.range)) return std::nullopt;
          out.number = v.quantity.value;
          return out;
        }
        return ill("an integer without a unit");
      case ir::ParamKind::Bool:
        if (v.kind == ast::Value::Kind::Bool) {
          out.number = v.boolean ? 1.0 : 0.0;
          return out;
        }
        return ill("TRUE or FALSE");
    }
    return std::nullopt;
  }

  // ---- files --------------------------------------------------------------------------------
  void check_library_items() {
    for (std::size_t i = 1; i < loaded_.files.size(); ++i) {
      const auto& f = loaded_.files[i].ast;
      const std::string name = sources_.name(f.file);
      auto bad = [&](SourceRange r, const char* what) {
        report(DiagKind::AutomatonInLibrary, r,
               std::string(what) + " in '" + name +
                   "', which is loaded as a library (only the spec may hold the automaton)");
      };
      for (const auto& h : f.interface_headers) bad(h.range, "an 'INTERFACE = ' header");
      for (const auto& h : f.initnode_headers) bad(h.range, "an 'INITNODE' header");
      for (const auto& n : f.nodes) bad(n.begin_range, "a node");
      for (const auto& v : f.verifies) bad(v.range, "a VERIFY block");
    }
  }

  void collect_declarations() {
    for (const auto& lf : loaded_.files) {
      for (const auto& d : lf.ast.interfaces) {
        auto [it, inserted] = interfaces_.emplace(d.name.text, &d);
        if (!inserted && !d.name.text.empty())
          report(DiagKind::DuplicateDeclaration, d.name.range,
                 "interface '" + str(d.name.text) + "' is declared twice")
              .note("first declared here", it->second->name.range);
      }
      for (const auto& p : lf.ast.primitives) {
        if (p.name.text.empty()) continue;
        auto [it, inserted] = type_index_.emplace(p.name.text, static_cast<int>(types_.size()));
        if (!inserted) {
          report(DiagKind::DuplicateDeclaration, p.name.range,
                 "primitive '" + str(p.name.text) + "' is declared twice")
              .note("first declared here",
                    types_[static_cast<std::size_t>(it->second)].decl->name.range);
          continue;
        }
        TypeInfo t;
        t.decl = &p;
        t.index = static_cast<int>(types_.size());
        t.checkable = !p.syntax_error;
        types_.push_back(std::move(t));
        type_names_.emplace_back(p.name.text);
      }
    }
  }

  // ---- primitive types ----------------------------------------------------------------------
  template <class Decl>
  bool declare(TypeInfo& t, std::string_view name, SourceRange where, const char* what) {
    if (name == ir::kClockName) {
      report(DiagKind::ReservedName, where,
             std::string(what) + " '" + str(name) + "' in primitive '" + t.ir.name +
                 "': t_node is the built-in time-in-node clock (s), declared in every primitive");
      return false;
    }
    auto it = declared_.find(name);
    if (it != declared_.end()) {
      report(DiagKind::DuplicateDeclaration, where,
             std::string(what) + " '" + str(name) + "' is declared twice in primitive '" +
                 t.ir.name + "'")
          .note("first declared here", it->second);
      return false;
    }
    declared_.emplace(name, where);
    return true;
  }

  void check_type(TypeInfo& t) {
    const ast::Primitive& p = *t.decl;
    t.ir.name = str(p.name.text);
    t.ir.loc = loc_(p.range);
    declared_.clear();
    // PARAMs
    for (const auto& d : p.params) {
      if (!declare<ast::ParamDecl>(t, d.name.text, d.name.range, "parameter")) continue;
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
          auto u = resolve_unit(d.type.unit);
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
    // VARs
    for (const auto& d : p.vars) {
      if (!declare<ast::VarDecl>(t, d.name.text, d.name.range, "variable")) continue;
      VarInfo v;
      v.name = d.name.text;
      v.declared = d.name.range;
      v.loc = loc_(d.decl_range);
      auto u = resolve_unit(d.unit);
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
    // INPUTs
    for (const auto& d : p.inputs) {
      if (!declare<ast::InputDecl>(t, d.name.text, d.name.range, "input")) continue;
      auto u = resolve_unit(d.unit);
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
    if (!t.symbols.count("pi")) t.symbols.emplace("pi", pi_symbol());
    declare_clock(t);

    TypeScope scope(t);
    // ENTRY and FLOW
    auto model_target = [&](const ast::Ident& var, const char* what,
                            std::unordered_map<std::string_view, SourceRange>& seen) -> int {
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
        std::string msg = std::string(what) + " for '" + str(var.text) +
                          "', which is not a VAR of '" + t.ir.name + "'" +
                          dsl::did_you_mean(var.text, vars);
        report(DiagKind::FlowForUndeclaredVar, var.range, msg);
        return -1;
      }
      auto [sit, inserted] = seen.emplace(var.text, var.range);
      if (!inserted) {
        report(
            DiagKind::DuplicateFlow, var.range,
            std::string("a second ") + what + " for '" + str(var.text) + "' in '" + t.ir.name + "'")
            .note("the first is here", sit->second);
        return -1;
      }
      return it->second;
    };
    std::unordered_map<std::string_view, SourceRange> seen_entry, seen_flow;
    for (const auto& d : p.entries) {
      Typed v = lower_expr(d.value, scope, ctx_);
      const int var = model_target(d.var, "ENTRY", seen_entry);
      if (var < 0) continue;
      const auto& vi = t.vars[static_cast<std::size_t>(var)];
      if (!require_dim(v, vi.unit.dim, d.value, "the ENTRY value of '" + str(d.var.text) + "'",
                       ctx_))
        continue;
      t.entries.push_back({var, std::move(v.e), loc_(d.range)});
    }
    for (const auto& d : p.flows) {
      Typed v = lower_expr(d.rhs, scope, ctx_);
      const int var = model_target(d.var, "FLOW", seen_flow);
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
      } else {
        ir::Expr both;
        both.op = ir::Op::And;
        both.boolean = true;
        both.loc = t.invariant->loc;
        both.args.push_back(std::move(*t.invariant));
        both.args.push_back(std::move(v.e));
        t.invariant = std::move(both);
      }
    }
    // EVENTs, in declaration order (the integer jumpTo() returns).
    for (const auto& d : p.events) {
      if (!declare<ast::EventDecl>(t, d.name.text, d.name.range, "event")) continue;
      EventInfo ev;
      ev.name = d.name.text;
      ev.declared = d.range;
      ev.loc = loc_(d.range);
      if (d.when) {
        Typed v = lower_expr(*d.when, scope, ctx_);
        if (require_predicate(v, *d.when, "the WHEN condition of '" + str(d.name.text) + "'", ctx_))
          ev.guard = std::move(v.e);
      }
      t.event_index.emplace(d.name.text, static_cast<int>(t.events.size()));
      t.ir.events.push_back(str(d.name.text));
      t.events.push_back(std::move(ev));
    }
    t.ir.has_model = t.vars.size() > 1 || !t.flows.empty() || !t.entries.empty() ||  // > clock
                     t.invariant.has_value() ||
                     std::any_of(t.events.begin(), t.events.end(),
                                 [](const EventInfo& e) { return e.guard.has_value(); });
    program_.types.push_back(t.ir);
  }

  // The built-in clock t_node, the last VAR of every type (language.md 5.6; clock.cpp).
  void declare_clock(TypeInfo& t) {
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
  bool clock_used() const {
    for (const TypeInfo& t : types_) {
      const auto it = t.var_index.find(ir::kClockName);
      if (it == t.var_index.end()) continue;
      const int c = it->second;
      auto reads = [&](const ir::Expr& e) { return reads_var(e, c); };
      for (const auto& f : t.flows)
        if (reads(f.tmpl)) return true;
      for (const auto& f : t.entries)
        if (reads(f.tmpl)) return true;
      if (t.invariant && reads(*t.invariant)) return true;
      for (const auto& e : t.events)
        if (e.guard && reads(*e.guard)) return true;
    }
    return program_reads_clock(program_);
  }

  // One variable per name across all types: every declaration must agree on the unit.
  void check_var_units() {
    std::unordered_map<std::string_view, const VarInfo*> first;
    for (const auto& t : types_) {
      for (const auto& v : t.vars) {
        auto [it, inserted] = first.emplace(v.name, &v);
        if (inserted) continue;
        const VarInfo& f = *it->second;
        if (f.unit.dim != v.unit.dim ||
            std::abs(f.unit.to_si - v.unit.to_si) > 1e-12 * f.unit.to_si)
          report(DiagKind::ConflictingVarUnits, v.declared,
                 "variable '" + str(v.name) + "' is declared with unit " + dim_text(v.unit.dim) +
                     (f.unit.dim == v.unit.dim ? " (another scale)" : "") + " here and " +
                     dim_text(f.unit.dim) + " before (one variable, one unit)")
              .note("first declared here", f.declared);
      }
    }
  }

  // ---- interface ----------------------------------------------------------------------------
  void check_interface() {
    if (!loaded_.interface_header) return;
    auto it = interfaces_.find(loaded_.interface_header->name.text);
    if (it == interfaces_.end()) return;  // not found: reported by the loader
    const ast::InterfaceDecl& d = *it->second;
    program_.interface.name = str(d.name.text);
    program_.interface.loc = loc_(d.range);
    std::unordered_map<std::string_view, SourceRange> seen;
    for (const auto& c : d.channels) {
      auto [sit, inserted] = seen.emplace(c.name.text, c.name.range);
      if (!inserted) {
        report(DiagKind::DuplicateDeclaration, c.name.range,
               "channel '" + str(c.name.text) + "' is declared twice")
            .note("first declared here", sit->second);
        continue;
      }
      ir::Channel ch;
      ch.name = str(c.name.text);
      ch.loc = loc_(c.range);
      if (c.size < 1 || c.size > 1024) {
        report(DiagKind::ValueOutOfRange, c.size_range,
               "channel '" + ch.name + "' has " + std::to_string(c.size) +
                   " elements; a channel has 1 to 1024");
        continue;
      }
      ch.size = static_cast<int>(c.size);
      if (c.unit_list && static_cast<std::int64_t>(c.units.size()) != c.size) {
        report(DiagKind::UnitMismatch, c.range,
               "channel '" + ch.name + "' has " + std::to_string(c.size) + " elements but " +
                   std::to_string(c.units.size()) + " units");
        continue;
      }
      bool ok = true;
      for (int i = 0; i < ch.size; ++i) {
        auto u = resolve_unit(c.units[c.unit_list ? static_cast<std::size_t>(i) : 0]);
        if (!u) {
          ok = false;
          break;
        }
        ch.units.push_back(u->dim);
      }
      if (!ok) continue;
      auto rate = quantity_si(c.rate, ir::Unit{Dim::none() / Dim::time(), 1.0}, "Hz",
                              "rate of channel '" + ch.name + "'");
      if (!rate) continue;
      if (!(*rate > 0.0)) {
        report(DiagKind::ValueOutOfRange, c.rate.range,
               "the rate of channel '" + ch.name + "' must be positive");
        continue;
      }
      ch.rate_hz = *rate;
      program_.interface.channels.push_back(std::move(ch));
    }
  }

  // ---- nodes --------------------------------------------------------------------------------
  void check_nodes(const ast::File& spec) {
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
    node_names_.reserve(accepted.size() + 1);
    for (const auto* n : accepted) node_names_.emplace_back(n->names[0].value.text);
    node_names_.emplace_back("End");
    program_.nodes.reserve(accepted.size());
    accepted_ = accepted;
    for (const auto* n : accepted) program_.nodes.push_back(check_node(*n));
    node_names_.pop_back();
  }

  ir::Node check_node(const ast::Node& n) {
    ir::Node out;
    const ast::NodeField& nm = n.names[0];
    out.name = str(nm.value.text);
    out.loc = loc_(n.range);
    out.name_loc = loc_(nm.value.range);
    const std::string who = "node '" + out.name + "'";

    // TYPE
    TypeInfo* type = nullptr;
    if (n.types.empty()) {
      if (!n.syntax_error)
        report(DiagKind::MissingNodeType, nm.range, who + " has no 'TYPE = primitive;'");
    } else {
      for (std::size_t i = 1; i < n.types.size(); ++i)
        report(DiagKind::DuplicateNodeItem, n.types[i].range, "a second TYPE in " + who)
            .note("the first is here", n.types[0].range);
      const ast::Ident& tn = n.types[0].value;
      auto it = type_index_.find(tn.text);
      if (it == type_index_.end()) {
        auto& d = report(DiagKind::UnknownType, tn.range,
                         "unknown primitive type '" + str(tn.text) + "'" +
                             dsl::did_you_mean(tn.text, type_names_));
        if (loaded_.interface_missing)
          d.note("the interface library was not found, so its primitives are unknown");
        out.type = str(tn.text);
      } else {
        type = &types_[static_cast<std::size_t>(it->second)];
        out.type = type->ir.name;
        out.type_index = type->index;
      }
    }

    // Transitions: targets always; events only against a checkable type.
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
    if (!type || !type->checkable) return out;

    // Parameters.
    // Scratch buffers reused across nodes: no allocation per node on the common path.
    auto& given = scratch_given_;
    given.assign(type->params.size(), nullptr);
    for (const auto& pa : n.params) {
      auto it = type->param_index.find(pa.name.text);
      if (it == type->param_index.end()) {
        report(DiagKind::UnknownParameter, pa.name.range,
               "primitive '" + type->ir.name + "' has no parameter '" + str(pa.name.text) + "'" +
                   dsl::did_you_mean(pa.name.text, type->param_names))
            .note("'" + type->ir.name + "' is declared here", type->decl->name.range);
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
    param_si.assign(type->params.size(), 0.0);
    auto& slots = scratch_slots_;
    slots.assign(type->params.size(), 0);
    if (!check_only_) out.params.reserve(type->params.size());
    bool params_ok = true;
    for (std::size_t i = 0; i < type->params.size(); ++i) {
      const ParamInfo& p = type->params[i];
      std::optional<ir::ParamValue> v;
      if (given[i]) {
        if (!p.ok) {
          params_ok = false;
          continue;
        }
        v = param_value(given[i]->value, p, who);
        if (v) v->loc = loc_(given[i]->range);
        if (v && !v->numbers.empty() && type->param_used[i]) {
          report(DiagKind::IllTypedParameter, given[i]->value.range,
                 who + ": parameter '" + p.ir.name + "' is used in the model of '" + type->ir.name +
                     "' and takes a single value, not a list");
          v.reset();
        }
      } else if (p.decl->default_value) {
        v = p.default_value;
        if (v) v->loc = p.ir.loc;
      } else if (!n.syntax_error) {
        report(DiagKind::MissingParameter, nm.value.range,
               who + " does not set the required parameter '" + p.ir.name + "' of '" +
                   type->ir.name + "'")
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
          slots[i] = o.slot ? 1 : 0;
        }
      }
      param_si[i] = v->number;
      if (!check_only_) out.params.push_back(std::move(*v));
    }
    if (!params_ok) return out;

    // The model, instantiated with this node's values.
    if (type->var_map.empty() && !type->vars.empty()) {
      for (const auto& v : type->vars) {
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
        type->var_map.push_back(it->second);
      }
    }
    if (check_only_) return out;  // the checks are done; instantiation reports nothing
    out.inputs = type->inputs;
    out.flows.reserve(type->flows.size());
    for (const auto& f : type->flows)
      out.flows.push_back({type->var_map[static_cast<std::size_t>(f.var)],
                           instantiate(f.tmpl, param_si, type->var_map, slots), f.loc});
    for (const auto& f : type->entries)
      out.entry.push_back({type->var_map[static_cast<std::size_t>(f.var)],
                           instantiate(f.tmpl, param_si, type->var_map, slots), f.loc});
    if (type->invariant)
      out.invariant = instantiate(*type->invariant, param_si, type->var_map, slots);
    out.events.reserve(type->events.size());
    for (const auto& e : type->events) {
      ir::Event ev;
      ev.name = str(e.name);
      ev.loc = e.loc;
      if (e.guard) ev.guard = instantiate(*e.guard, param_si, type->var_map, slots);
      out.events.push_back(std::move(ev));
    }
    return out;
  }

  void check_initnode(const ast::File& spec) {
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

  // ---- VERIFY -------------------------------------------------------------------------------
  void check_verify(const ast::File& spec) {
    if (spec.verifies.empty()) return;
    for (std::size_t i = 1; i < spec.verifies.size(); ++i)
      report(DiagKind::DuplicateVerifyItem, spec.verifies[i].range, "a second VERIFY block")
          .note("the first is here", spec.verifies[0].range);
    const ast::Verify& v = spec.verifies[0];
    ir::Verify out;
    out.loc = loc_(v.range);

    MapScope scope;
    scope.description = "the VERIFY block (model variables, node names, End, pi)";
    for (std::size_t i = 0; i < program_.nodes.size(); ++i) {
      Symbol s;
      s.kind = Symbol::Kind::Node;
      s.index = static_cast<int>(i);
      scope.symbols.emplace(node_names_[i], s);
    }
    {
      Symbol s;
      s.kind = Symbol::Kind::Node;
      s.index = ir::kEndNode;
      scope.symbols.emplace("End", s);
    }
    scope.symbols.emplace("pi", pi_symbol());
    std::vector<std::string> var_names;
    for (std::size_t i = 0; i < program_.variables.size(); ++i) {
      Symbol s;
      s.kind = Symbol::Kind::Var;
      s.index = static_cast<int>(i);
      s.dim = program_.variables[i].dim;
      scope.symbols.insert_or_assign(std::string_view(program_.variables[i].name), s);
      var_names.push_back(program_.variables[i].name);
    }
    auto var_of = [&](const ast::Ident& id) -> int {
      auto it = var_index_.find(id.text);
      if (it != var_index_.end()) return it->second;
      report(DiagKind::UnknownVariable, id.range,
             "'" + str(id.text) + "' is no model variable of the automaton's nodes" +
                 dsl::did_you_mean(id.text, var_names));
      return -1;
    };
    auto var_unit = [&](int var) {
      const ir::Dim d = program_.variables[static_cast<std::size_t>(var)].dim;
      return std::make_pair(ir::Unit{d, 1.0}, dim_text(d));
    };
    const ir::Unit seconds{Dim::time(), 1.0};

    std::unordered_map<int, SourceRange> init_seen;
    for (const auto& it : v.inits) {
      const int var = var_of(it.var);
      if (var < 0) continue;
      auto [sit, inserted] = init_seen.emplace(var, it.item_range);
      if (!inserted) {
        report(DiagKind::DuplicateVerifyItem, it.item_range,
               "a second INIT for '" + str(it.var.text) + "'")
            .note("the first is here", sit->second);
        continue;
      }
      const auto [unit, name] = var_unit(var);
      const std::string what = "INIT of '" + str(it.var.text) + "'";
      ir::InitRange ini;
      ini.var = var;
      ini.loc = loc_(it.item_range);
      if (it.value) {
        auto x = quantity_si(*it.value, unit, name, what);
        if (!x) continue;
        ini.range = {*x, *x};
      } else {
        auto r = range_si(*it.range, unit, name, what);
        if (!r) continue;
        ini.range = *r;
      }
      out.init.push_back(ini);
    }
    for (std::size_t i = 0; i < v.horizons.size(); ++i) {
      if (i > 0) {
        report(DiagKind::DuplicateVerifyItem, v.horizons[i].range, "a second HORIZON")
            .note("the first is here", v.horizons[0].range);
        continue;
      }
      auto h = quantity_si(v.horizons[i].value, seconds, "s", "HORIZON");
      if (!h) continue;
      if (!(*h > 0.0)) {
        report(DiagKind::ValueOutOfRange, v.horizons[i].value.range,
               "the HORIZON must be positive");
        continue;
      }
      out.horizon_s = *h;
    }
    for (const auto& s : v.safes) {
      Typed p = lower_expr(s.predicate, scope, ctx_);
      if (!require_predicate(p, s.predicate, "a SAFE property", ctx_)) continue;
      ir::SafeProperty sp;
      sp.label = dsl::valid_utf8(s.label.value_or(""));
      sp.predicate = std::move(p.e);
      sp.loc = loc_(s.range);
      out.safe.push_back(std::move(sp));
    }
    for (const auto& r : v.reaches) {
      int node = ir::kEndNode;
      if (r.node.text != "End") {
        auto it = node_index_.find(r.node.text);
        if (it == node_index_.end()) {
          node_names_.emplace_back("End");
          report(DiagKind::UnknownTarget, r.node.range,
                 "REACH names no node: '" + str(r.node.text) + "'" +
                     dsl::did_you_mean(r.node.text, node_names_));
          node_names_.pop_back();
          continue;
        }
        node = it->second;
      }
      auto w = quantity_si(r.within, seconds, "s", "REACH ... WITHIN");
      if (!w) continue;
      if (!(*w > 0.0)) {
        report(DiagKind::ValueOutOfRange, r.within.range, "the time bound must be positive");
        continue;
      }
      out.reach.push_back({node, *w, loc_(r.range)});
    }
    for (const auto& s : v.sweeps) {
      ir::SweepAxis ax;
      ax.loc = loc_(s.item_range);
      if (s.steps < 2 || s.steps > 100000) {
        report(DiagKind::InvalidSweep, s.steps_range,
               "a sweep axis takes 2 to 100000 STEPS, found " + std::to_string(s.steps));
        continue;
      }
      ax.steps = static_cast<int>(s.steps);
      if (!s.second) {
        const int var = var_of(s.first);
        if (var < 0) continue;
        const auto [unit, name] = var_unit(var);
        auto r = range_si(s.range, unit, name, "SWEEP of '" + str(s.first.text) + "'");
        if (!r) continue;
        ax.var = var;
        ax.range = *r;
      } else {
        auto it = node_index_.find(s.first.text);
        if (it == node_index_.end()) {
          report(DiagKind::UnknownTarget, s.first.range,
                 "SWEEP names no node: '" + str(s.first.text) + "'" +
                     dsl::did_you_mean(s.first.text, node_names_));
          continue;
        }
        const ir::Node& node = program_.nodes[static_cast<std::size_t>(it->second)];
        if (node.type_index < 0) continue;  // unknown type: reported
        const TypeInfo& t = types_[static_cast<std::size_t>(node.type_index)];
        auto pit = t.param_index.find(s.second->text);
        if (pit == t.param_index.end()) {
          std::vector<std::string> names;
          for (const auto& p : t.params) names.push_back(p.ir.name);
          report(DiagKind::InvalidSweep, s.second->range,
                 "node '" + node.name + "' (a " + t.ir.name + ") has no parameter '" +
                     str(s.second->text) + "'" + dsl::did_you_mean(s.second->text, names));
          continue;
        }
        const ParamInfo& p = t.params[static_cast<std::size_t>(pit->second)];
        if (p.ir.kind != ir::ParamKind::Quantity && p.ir.kind != ir::ParamKind::Int) {
          report(DiagKind::InvalidSweep, s.second->range,
                 "parameter '" + p.ir.name + "' is not a number: it cannot be swept");
          continue;
        }
        if (!p.ok) continue;
        const ir::Unit unit = p.ir.kind == ir::ParamKind::Int ? ir::Unit{} : p.unit;
        auto r = range_si(s.range, unit, p.ir.kind == ir::ParamKind::Int ? "1" : p.unit_name,
                          "SWEEP of '" + node.name + "." + p.ir.name + "'");
        if (!r) continue;
        if (p.ir.range && (!in_range(r->lo, *p.ir.range) || !in_range(r->hi, *p.ir.range))) {
          report(DiagKind::ValueOutOfRange, s.range.range,
                 "the sweep of '" + node.name + "." + p.ir.name + "' leaves its range " +
                     shown_range(*p.ir.range, p))
              .note("the range is declared here", p.decl->range_of_decl);
          continue;
        }
        ax.node = it->second;
        ax.param = p.ir.name;
        ax.range = *r;
      }
      out.sweeps.push_back(std::move(ax));
    }
    program_.verify = std::move(out);
  }

  // ---- structure (warnings) -----------------------------------------------------------------
  void check_structure() {
    const std::size_t n = program_.nodes.size();
    if (n == 0 || program_.initial_node < 0) return;
    // Forward reachability from INITNODE and backward reachability from End.
    // Predecessor lists in compressed form: pred[first[k] .. first[k+1]) precede node k.
    std::vector<std::size_t> first(n + 1, 0);
    for (const auto& node : program_.nodes)
      for (const auto& t : node.transitions)
        if (t.target != ir::kEndNode) ++first[static_cast<std::size_t>(t.target) + 1];
    for (std::size_t k = 0; k < n; ++k) first[k + 1] += first[k];
    std::vector<int> pred(first[n]);
    {
      std::vector<std::size_t> fill(first.begin(), first.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        for (const auto& t : program_.nodes[i].transitions)
          if (t.target != ir::kEndNode)
            pred[fill[static_cast<std::size_t>(t.target)]++] = static_cast<int>(i);
    }
    std::vector<char> reaches_end(n, 0), reachable(n, 0);
    std::deque<int> queue;
    for (std::size_t i = 0; i < n; ++i)
      for (const auto& t : program_.nodes[i].transitions)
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
    reachable[static_cast<std::size_t>(program_.initial_node)] = 1;
    queue.push_back(program_.initial_node);
    while (!queue.empty()) {
      const int k = queue.front();
      queue.pop_front();
      for (const auto& t : program_.nodes[static_cast<std::size_t>(k)].transitions)
        if (t.target != ir::kEndNode && !reachable[static_cast<std::size_t>(t.target)]) {
          reachable[static_cast<std::size_t>(t.target)] = 1;
          queue.push_back(t.target);
        }
    }
    const auto& init_name = program_.nodes[static_cast<std::size_t>(program_.initial_node)].name;
    for (std::size_t i = 0; i < n; ++i) {
      const ast::Node& a = *accepted_[i];
      const SourceRange name_range = a.names[0].value.range;
      const auto& node = program_.nodes[i];
      if (!reachable[i])
        report(
            DiagKind::UnreachableNode, name_range,
            "node '" + node.name + "' is not reachable from the initial node '" + init_name + "'");
      else if (!reaches_end[i])
        report(DiagKind::NoPathToEnd, name_range,
               "no path leads from node '" + node.name +
                   "' to End: the automaton never stops "
                   "once it is here");
      // Declared events without a transition: logged and ignored at run time. (The type's
      // events: with check_only the node's own list is not instantiated.)
      const TypeInfo& type = types_[static_cast<std::size_t>(node.type_index)];
      auto& mapped = scratch_mapped_;
      mapped.assign(type.events.size(), 0);
      for (const auto& t : node.transitions) mapped[static_cast<std::size_t>(t.event)] = 1;
      for (std::size_t e = 0; e < type.events.size(); ++e)
        if (!mapped[e]) {
          const TypeInfo& t = type;
          report(DiagKind::UnmappedEvent, name_range,
                 "event '" + str(type.events[e].name) + "' of '" + node.type +
                     "' has no TRANSITION in node '" + node.name +
                     "' (it is logged and ignored at run time)")
              .note("declared here", t.events[e].declared);
        }
    }
  }

  const dsl::SourceManager& sources_;
  const Loaded& loaded_;
  dsl::DiagnosticEngine& diag_;
  bool check_only_;
  LocResolver loc_;
  ExprContext ctx_;
  ir::Program program_;

  std::unordered_map<std::string_view, const ast::InterfaceDecl*> interfaces_;
  const std::vector<ParamOverride>& overrides_;
  std::vector<TypeInfo> types_;
  std::unordered_map<std::string_view, int> type_index_;
  std::vector<std::string> type_names_;
  std::unordered_map<std::string_view, SourceRange> declared_;  // names within one primitive
  std::unordered_map<std::string_view, int> node_index_;
  std::vector<std::string> node_names_;
  std::vector<const ast::Node*> accepted_;
  std::unordered_map<std::string_view, int> var_index_;
  std::vector<const ast::ParamAssign*> scratch_given_;
  std::vector<double> scratch_param_si_;
  std::vector<char> scratch_slots_;
  std::vector<char> scratch_mapped_;
};

}  // namespace

void analyze(const dsl::SourceManager& sources, const Loaded& loaded,
             dsl::DiagnosticEngine& diagnostics, const Options& options, CompileResult& result) {
  result.program = Analyzer(sources, loaded, diagnostics, options.check_only, options.param_overrides)
                       .run(result);
}

}  // namespace mmca::compiler::detail
