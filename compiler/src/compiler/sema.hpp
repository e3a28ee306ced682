// The semantic checker's shared context. The checks of docs/language.md section 6 run as a
// pipeline of phases over one Sema object, one file per phase:
//   sema_declarations.cpp  library items, the declaration tables, variable units, the interface
//   sema_types.cpp         primitive types: PARAMs, VARs, INPUTs, the model (contracts), EVENTs
//   sema_nodes.cpp         nodes, transitions, parameter values, INITNODE
//   sema_lower.cpp         a node's model instantiated with its parameters (the lowering)
//   sema_verify.cpp        the VERIFY block
//   sema_structure.cpp     reachability and unmapped events (warnings)
//   sema_values.cpp        quantities, ranges and parameter values (shared by the phases)
// sema.cpp runs them in order (Sema::run).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "internal.hpp"

namespace mmca::compiler::detail {

inline std::string str(std::string_view s) {
  return std::string(s);
}

std::string format_number(double v);
/// v in r, allowing for the rounding of the unit conversions both went through.
bool in_range(double v, const ir::Range& r);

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
  bool fault = false;             // FAULT EVENT
  SourceRange declared;
  ir::SourceLoc loc;
};

struct FlowInfo {
  int var = -1;  // type-local
  ir::Expr tmpl;
  ir::SourceLoc loc;
};

struct RangeEntryInfo {  // ENTRY x IN [lo, hi]
  int var = -1;          // type-local
  ir::Expr lo, hi;
  ir::SourceLoc loc;
  SourceRange declared;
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
  std::vector<RangeEntryInfo> range_entries;
  std::optional<ir::Expr> invariant;
  std::vector<EventInfo> events;
  std::unordered_map<std::string_view, int> event_index;
  std::vector<std::string> param_names;  // for "did you mean"
  std::vector<bool> param_used;          // used in a model expression
  std::vector<int> var_map;              // type-local var -> program var (set when first used)
  std::unordered_map<std::string_view, Symbol> symbols;
};

/// The names of a primitive's model: its PARAMs, VARs, INPUTs and pi. Marks the parameters a
/// model expression uses (a used parameter takes a single value, not a list).
class TypeScope final : public Scope {
 public:
  explicit TypeScope(TypeInfo& t) : t_(t) {}
  const Symbol* find(std::string_view name) const override;
  std::vector<std::string> names() const override;
  std::string what() const override;

 private:
  TypeInfo& t_;
};

class MapScope final : public Scope {
 public:
  std::unordered_map<std::string_view, Symbol> symbols;
  std::string description;
  const Symbol* find(std::string_view name) const override;
  std::vector<std::string> names() const override;
  std::string what() const override { return description; }
};

Symbol pi_symbol();

/// One analysis of one loaded spec: the tables the phases fill and read, and the program built.
class Sema {
 public:
  Sema(const dsl::SourceManager& sources, const Loaded& loaded, dsl::DiagnosticEngine& diagnostics,
       bool check_only, const std::vector<ParamOverride>& overrides,
       bool structure_warnings = true);

  /// The pipeline; nullopt with check_only or after an error.
  std::optional<ir::Program> run(CompileResult& counts);

 private:
  // ---- shared helpers (sema.cpp, sema_values.cpp) -------------------------------------------
  dsl::Diagnostic& report(DiagKind k, SourceRange r, std::string message) {
    return diag_.report(k, r, std::move(message));
  }
  SourceRange file_start(const ast::File& f) const { return {f.file, 0, 0}; }
  /// A quantity in SI, given the unit a bare number takes. Reports E0506.
  std::optional<double> quantity_si(const ast::Quantity& q, const ir::Unit& expected,
                                    const std::string& expected_name, const std::string& what);
  std::optional<ir::Range> range_si(const ast::Range& r, const ir::Unit& expected,
                                    const std::string& expected_name, const std::string& what);
  std::string shown(double si, const ParamInfo& p) const;
  std::string shown_range(const ir::Range& r, const ParamInfo& p) const;
  /// A node's (or a default's) value for parameter p. Reports E0503, E0505, E0506.
  std::optional<ir::ParamValue> param_value(const ast::Value& v, const ParamInfo& p,
                                            const std::string& who);
  bool param_numbers(const ast::Value& v, const ParamInfo& p, const std::string& who,
                     ir::ParamValue& out);
  bool check_param_range(double si, SourceRange where, const ParamInfo& p, const std::string& who);

  // ---- declarations (sema_declarations.cpp) -------------------------------------------------
  void check_library_items();
  void collect_declarations();
  void check_var_units();
  void check_interface();
  std::optional<ir::Channel> check_channel(const ast::Channel& c);

  // ---- primitive types (sema_types.cpp) -----------------------------------------------------
  bool declare(TypeInfo& t, std::string_view name, SourceRange where, const char* what);
  void check_type(TypeInfo& t);
  void check_type_params(TypeInfo& t);
  ParamInfo check_param_decl(TypeInfo& t, const ast::ParamDecl& d);
  void check_type_vars(TypeInfo& t);
  void check_type_inputs(TypeInfo& t);
  void check_type_model(TypeInfo& t);
  using SeenTargets = std::unordered_map<std::string_view, SourceRange>;
  int model_target(TypeInfo& t, const ast::Ident& var, const char* what, SeenTargets& seen);
  void check_type_entry(TypeInfo& t, TypeScope& scope, const ast::EntryDecl& d, SeenTargets& seen);
  void check_type_events(TypeInfo& t, TypeScope& scope);
  /// lo <= hi of an ENTRY range where both are constants; reports E0507 otherwise.
  bool entry_range_ordered(const ir::Expr& lo, const ir::Expr& hi, SourceRange where,
                           const std::string& what);
  void declare_clock(TypeInfo& t);
  bool clock_used() const;

  // ---- nodes (sema_nodes.cpp) ---------------------------------------------------------------
  void check_nodes(const ast::File& spec);
  ir::Node check_node(const ast::Node& n);
  TypeInfo* node_type(const ast::Node& n, const std::string& who, ir::Node& out);
  void node_transitions(const ast::Node& n, const TypeInfo* type, const std::string& who,
                        ir::Node& out);
  bool node_params(const ast::Node& n, const TypeInfo& type, const std::string& who, ir::Node& out);
  void check_initnode(const ast::File& spec);

  // ---- lowering (sema_lower.cpp) ------------------------------------------------------------
  void map_type_vars(TypeInfo& type);
  void lower_node_model(const TypeInfo& type, ir::Node& out);
  /// The type's ENTRY ranges with this node's parameter values: E0507 where one is empty.
  bool node_entry_ranges(const ast::Node& n, const TypeInfo& type, const std::string& who);

  // ---- VERIFY (sema_verify.cpp) -------------------------------------------------------------
  void check_verify(const ast::File& spec);
  MapScope verify_scope() const;
  int verify_var(const ast::Ident& id);
  void verify_inits(const ast::Verify& v, ir::Verify& out);
  void verify_horizon(const ast::Verify& v, ir::Verify& out);
  void verify_safes(const ast::Verify& v, const MapScope& scope, ir::Verify& out);
  void verify_reaches(const ast::Verify& v, ir::Verify& out);
  void verify_sweeps(const ast::Verify& v, ir::Verify& out);
  bool sweep_param_axis(const ast::SweepItem& s, ir::SweepAxis& ax);

  // ---- structure (sema_structure.cpp) -------------------------------------------------------
  void check_structure();

  const dsl::SourceManager& sources_;
  const Loaded& loaded_;
  dsl::DiagnosticEngine& diag_;
  bool check_only_;
  bool structure_warnings_;  // W0801-W0803 (Options::structure_warnings)
  LocResolver loc_;
  ExprContext ctx_;
  ir::Program program_;
  const std::vector<ParamOverride>& overrides_;  // --param Node.Param=V, applied to node values

  std::unordered_map<std::string_view, const ast::InterfaceDecl*> interfaces_;
  std::vector<TypeInfo> types_;
  std::unordered_map<std::string_view, int> type_index_;
  std::vector<std::string> type_names_;
  std::unordered_map<std::string_view, SourceRange> declared_;  // names within one primitive
  std::unordered_map<std::string_view, int> node_index_;
  std::vector<std::string> node_names_;
  std::vector<const ast::Node*> accepted_;
  std::unordered_map<std::string_view, int> var_index_;
  std::vector<std::string> var_names_;  // program variables, for "did you mean"
  // Scratch buffers reused across nodes: no allocation per node on the common path.
  std::vector<const ast::ParamAssign*> scratch_given_;
  std::vector<double> scratch_param_si_;
  std::vector<char> scratch_slots_;  // per parameter: kept as a slot (ParamOverride::slot)
};

}  // namespace mmca::compiler::detail
