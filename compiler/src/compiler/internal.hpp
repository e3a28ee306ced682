// Internals of mmca::compiler shared by its translation units: the loaded files, the symbol
// tables of the checked declarations and the expression lowering.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "mmca/compiler/compiler.hpp"
#include "mmca/dsl/ast.hpp"
#include "mmca/dsl/diagnostics.hpp"
#include "mmca/dsl/source_manager.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::compiler::detail {

namespace ast = dsl::ast;
using dsl::DiagKind;
using dsl::SourceRange;

/// One parsed file. files[0] is the spec; the others are libraries and imports.
struct LoadedFile {
  dsl::FileId id = dsl::kNoFile;
  ast::File ast;
  bool library = false;
};

/// Everything the loader produced.
struct Loaded {
  std::vector<LoadedFile> files;
  const ast::InterfaceHeader* interface_header = nullptr;  // the spec's INTERFACE = X;
  bool interface_missing = false;  // X.mmca was searched and not found (already reported)
};

/// Loads the libraries and imports of files[0] (already parsed into `out.files`).
void load_dependencies(dsl::SourceManager& sources, dsl::DiagnosticEngine& diagnostics,
                       const Options& options, Loaded& out);

/// Checks the loaded files and lowers them into result.program (unless options.check_only),
/// which is reset if an error was reported; fills the counts of the result.
void analyze(const dsl::SourceManager& sources, const Loaded& loaded,
             dsl::DiagnosticEngine& diagnostics, const Options& options, CompileResult& result);

// ---- locations ----------------------------------------------------------------------------

/// Converts byte ranges to ir::SourceLoc (1-based, inclusive end), with a per-file cache of the
/// last line looked up: lowering walks forward through a file, so most queries hit it.
class LocResolver {
 public:
  explicit LocResolver(const dsl::SourceManager& sources)
      : sources_(sources), hints_(static_cast<std::size_t>(sources.file_count()), 0) {}
  ir::SourceLoc operator()(const SourceRange& r) const;

 private:
  const dsl::SourceManager& sources_;
  mutable std::vector<std::size_t> hints_;  // per file: the line of the last query
};

// ---- expression lowering ------------------------------------------------------------------

/// What a name in an expression refers to.
struct Symbol {
  enum class Kind { Param, Var, Input, Constant, Node, Bool } kind = Kind::Constant;
  int index = -1;  // Param: index in the type; Var: type-local or program index; Input; Node
  ir::Dim dim;
  double value = 0.0;         // Constant
  bool symbol_param = false;  // Param of kind SYMBOL (no numeric value)
  SourceRange declared;       // where the name was declared (for notes)
};

class Scope {
 public:
  virtual ~Scope() = default;
  virtual const Symbol* find(std::string_view name) const = 0;
  /// Names for "did you mean".
  virtual std::vector<std::string> names() const = 0;
  /// What the scope is, for messages ("primitive 'Follow_Arc'", "the VERIFY block").
  virtual std::string what() const = 0;
};

/// A lowered expression. Params of a primitive are placeholders: Const nodes with index >= 0
/// (the parameter's index), replaced by instantiate().
struct Typed {
  ir::Expr e;
  bool ok = true;
  bool unitless_literal = false;  // a number written without a unit: takes the context's unit
};

struct ExprContext {
  const dsl::SourceManager& sources;
  dsl::DiagnosticEngine& diagnostics;
  const LocResolver& loc;
};

Typed lower_expr(const ast::Expr& e, const Scope& scope, ExprContext& ctx);
/// Requires a number of dimension `dim` (a unitless literal takes it); reports E0506 / E0509.
bool require_dim(Typed& t, ir::Dim dim, const ast::Expr& where, const std::string& what,
                 ExprContext& ctx);
/// Requires a predicate; reports E0509.
bool require_predicate(const Typed& t, const ast::Expr& where, const std::string& what,
                       ExprContext& ctx);

/// Replaces parameter placeholders by constants (SI), maps type-local variable indices to
/// program indices, and folds constant subtrees.
/// `slots` (empty, or one flag per parameter): parameters kept as slots (ParamOverride::slot).
ir::Expr instantiate(const ir::Expr& tmpl, const std::vector<double>& param_si,
                     const std::vector<int>& var_map, const std::vector<char>& slots = {});
/// Folds constant subtrees of `e` in place (never placeholders; never to a non-finite value).
void fold_constants(ir::Expr& e);
/// Folds one node whose arguments are already folded (fold_constants without the recursion).
void fold_node(ir::Expr& e);
/// A constant that is not a parameter's placeholder.
bool is_plain_const(const ir::Expr& e);

// Dimension exponents are int8 in the IR; anything beyond +-32 is a mistake, not physics.
inline constexpr int kMaxDimPower = 32;  // |exponent| of m, kg, s, rad in any unit of a model
/// A resolved unit: dimension and factor to SI. nullopt if a factor is unknown (the parser has
/// reported it) or, reported here (E0606), if a power leaves [-32, 32] or the factor to SI is
/// not a finite nonzero number.
std::optional<ir::Unit> resolve_unit(const ast::Unit& unit, dsl::DiagnosticEngine& diagnostics);
/// a * b, a / b (divide) and a^n with every exponent checked against [-32, 32]: nullopt beyond.
std::optional<ir::Dim> checked_product(ir::Dim a, ir::Dim b, bool divide);
std::optional<ir::Dim> checked_power(ir::Dim a, int n);
/// "m", "rad/s", "1/s": the unit as written, for messages.
std::string unit_text(const dsl::SourceManager& sources, const ast::Unit& unit);
/// A dimension for messages: "m/s", "1 (dimensionless)".
std::string dim_text(ir::Dim dim);

// ---- the time-in-node clock t_node (language.md 5.6; clock.cpp) ------------------------------

/// Whether `e` reads the variable `index` (type-local or program index, as `e` has them).
bool reads_var(const ir::Expr& e, int index);
/// Completes the program's clock variable (`ir::kClockName`) once every node is lowered: when
/// `used` (some expression reads it) it moves to the end of `variables`, is marked builtin, and
/// every node gets the flow t_node' = 1 and the entry reset t_node = 0; otherwise it is removed.
/// Variable indices in every expression are renumbered to match.
void finish_clock(ir::Program& program, bool used);
/// Whether a program-level expression (a node's, or VERIFY's) reads the clock.
bool program_reads_clock(const ir::Program& program);

}  // namespace mmca::compiler::detail
