// Semantic analysis and lowering: the checks of docs/language.md section 6 (names, types,
// parameters, units, ranges, models, VERIFY, structure) and the construction of ir::Program
// with every parameter folded into the node's expressions in SI. The phases are in sema_*.cpp.
#include "sema.hpp"

#include <algorithm>
#include <numbers>

#include "mmca/ir/validate.hpp"

namespace mmca::compiler::detail {

const Symbol* TypeScope::find(std::string_view name) const {
  auto it = t_.symbols.find(name);
  if (it == t_.symbols.end()) return nullptr;
  if (it->second.kind == Symbol::Kind::Param || it->second.kind == Symbol::Kind::Bool)
    t_.param_used[static_cast<std::size_t>(it->second.index)] = true;
  return &it->second;
}

std::vector<std::string> TypeScope::names() const {
  std::vector<std::string> n;
  for (const auto& [k, v] : t_.symbols) n.emplace_back(k);
  std::sort(n.begin(), n.end());
  return n;
}

std::string TypeScope::what() const {
  return "the model of primitive '" + str(t_.ir.name) + "' (its PARAMs, VARs, INPUTs, pi)";
}

const Symbol* MapScope::find(std::string_view name) const {
  auto it = symbols.find(name);
  return it == symbols.end() ? nullptr : &it->second;
}

std::vector<std::string> MapScope::names() const {
  std::vector<std::string> n;
  for (const auto& [k, v] : symbols) n.emplace_back(k);
  std::sort(n.begin(), n.end());
  return n;
}

Symbol pi_symbol() {
  Symbol s;
  s.kind = Symbol::Kind::Constant;
  s.value = std::numbers::pi;
  s.dim = ir::Dim::none();
  return s;
}

Sema::Sema(const dsl::SourceManager& sources, const Loaded& loaded,
           dsl::DiagnosticEngine& diagnostics, bool check_only,
           const std::vector<ParamOverride>& overrides, bool structure_warnings)
    : sources_(sources),
      loaded_(loaded),
      diag_(diagnostics),
      check_only_(check_only),
      structure_warnings_(structure_warnings),
      loc_(sources),
      ctx_{sources, diagnostics, loc_},
      overrides_(overrides) {}

std::optional<ir::Program> Sema::run(CompileResult& counts) {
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
  if (structure_warnings_) check_structure();
  if (check_only_) return std::nullopt;
  // The IR's rules, the same the reader applies: what the compiler writes, the reader accepts.
  for (const auto& problem : ir::validate(program_))
    report(DiagKind::ValueOutOfRange, file_start(spec),
           "internal error: the compiled program breaks the IR rule at " + problem.pointer + ": " +
               problem.message);
  if (diag_.has_errors()) return std::nullopt;
  return std::move(program_);
}

void analyze(const dsl::SourceManager& sources, const Loaded& loaded,
             dsl::DiagnosticEngine& diagnostics, const Options& options, CompileResult& result) {
  result.program = Sema(sources, loaded, diagnostics, options.check_only, options.param_overrides,
                        options.structure_warnings)
                       .run(result);
}

}  // namespace mmca::compiler::detail
