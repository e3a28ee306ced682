// The compiler: loads a spec and the libraries it names, checks it (section 6 of the language
// reference) and lowers it to the IR. Analyses and the runtime call this to compile in-process.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mmca/dsl/diagnostics.hpp"
#include "mmca/dsl/source_manager.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::compiler {

/// A node parameter's value that replaces the one the spec gives (simulations and sweeps of a
/// parameter: `mmca simulate --param Pull.Speed=0.2`). SI; numeric parameters only. The caller
/// checks the name and the declared range (the compiler substitutes what matches).
struct ParamOverride {
  std::string node;
  std::string param;
  double value = 0.0;
  /// Keep the parameter a slot of the model expressions instead of folding it: every use is a
  /// Const leaf whose `index` is the parameter's position in Node::params (holding `value`),
  /// never folded into its neighbours, so rebind_param() can give the program another value
  /// without compiling again (a sweep over the parameter compiles once).
  bool slot = false;
};

struct Options {
  std::vector<std::string> lib_dirs;  // --lib DIR, searched first, in order
  bool use_mmca_path = true;          // then the colon-separated MMCA_PATH
  bool use_robot_lib = true;          // then the installed robot library (robots/lib)
  std::string robot_lib_dir;  // the robot library's directory; empty: default_robot_lib_dir()
  /// Diagnostics only (`mmca check`): every check runs, but the nodes' models are not
  /// instantiated and CompileResult::program stays empty. Lowering reports nothing of its own,
  /// so the diagnostics are the same as a full compile's.
  bool check_only = false;
  /// Parameter values to use instead of the spec's (and in the folded model expressions).
  std::vector<ParamOverride> param_overrides;
  /// The graph-structure warnings W0801-W0803 (unreachable node, no path to End, unmapped
  /// event), from ir::compute_structure. `mmca verify` turns them off: its discrete pass reports
  /// the same findings from the same computation, with the reachability evidence.
  bool structure_warnings = true;
  /// Files read from these texts instead of the disk, by canonical path (the language server's
  /// open, unsaved documents: dsl::SourceManager::set_unsaved).
  std::map<std::string, std::string> unsaved_files;
};

struct CompileResult {
  /// Owns every file read (spec, libraries, imports); diagnostics and IR locations refer to it.
  dsl::SourceManager sources;
  std::vector<dsl::Diagnostic> diagnostics;
  /// Set when no error was reported (and Options::check_only was false).
  std::optional<ir::Program> program;
  /// What was checked (set even with check_only): nodes, model variables, primitive types.
  std::size_t node_count = 0;
  std::size_t variable_count = 0;
  std::size_t type_count = 0;

  bool has_errors() const;
};

/// The robot library next to the running executable: `<exe dir>/../share/mmca/lib` (the
/// install layout; the build tree mirrors it with a link to robots/lib), symlinks resolved.
/// Found at run time from /proc/self/exe, so an installed binary holds no build-tree path.
/// Empty when the executable's path cannot be read.
std::string default_robot_lib_dir();

/// Sets parameter `param` (index into node.params) of a node compiled with it as a slot
/// (ParamOverride::slot) to `value` (SI): node.params and every slot of it in the node's flows,
/// entry resets, invariant and guards. The result is the program a compile with that value
/// would give, except that constant subtrees holding the slot stay unfolded (they evaluate to
/// the same numbers). Returns the number of slots set (0 when the model does not read it).
int rebind_param(ir::Node& node, std::size_t param, double value);

/// Compiles the spec at `path`. Never throws for bad user input: problems are diagnostics.
CompileResult compile_file(const std::string& path, const Options& options = {});
/// Compiles `text` as if it were the file `name` (tests, fuzzing, in-memory specs).
CompileResult compile_source(const std::string& name, const std::string& text,
                             const Options& options = {});

}  // namespace mmca::compiler
