// Shared driver helpers for the commands that read a spec (check, compile, graph, and the
// verify/run commands): the common options, compiling with them, printing diagnostics in the
// chosen format and the exit code that follows.
//
//   FrontendOptions opts;
//   add_frontend_options(sub, opts);             // SPEC, --lib DIR..., --format, --werror
//   return [&opts] {
//     if (!spec_readable(opts, "check")) return kExitUsage;
//     auto result = compile_spec(opts);          // --werror applied to result.diagnostics
//     print_diagnostics(opts, "check", result.diagnostics, result.sources);
//     return diagnostics_exit_code(result.diagnostics);
//   };
//
// Formats: text goes to stderr (colored when stderr is a terminal and NO_COLOR is unset);
// json and sarif go to stdout as one document (so `mmca check --format json f.mmca | jq` works).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/compiler/compiler.hpp"
#include "mmca/dsl/diagnostics.hpp"

namespace CLI {
class App;
}

namespace mmca::tools {

enum class OutputFormat { Text, Json, Sarif };

struct FrontendOptions {
  std::string spec;                   // the positional SPEC
  std::vector<std::string> lib_dirs;  // --lib DIR (repeatable), searched before MMCA_PATH
  OutputFormat format = OutputFormat::Text;
  bool werror = false;  // --werror: warnings are errors (and make the exit code 1)

  compiler::Options compiler_options() const;
};

/// Adds SPEC (positional, required), --lib, --werror and, if `with_format`, --format
/// text|json|sarif to `app`. `opts` must outlive the parse and the action.
void add_frontend_options(CLI::App& app, FrontendOptions& opts, bool with_format = true);

/// Checks that the spec can be read. If not, prints "mmca <command>: error: cannot open ...:
/// <reason>" to stderr and returns false: the command then exits with kExitUsage (2).
bool spec_readable(const FrontendOptions& opts, const std::string& command);

/// Compiles opts.spec with opts' library path. With `check_only` only the diagnostics are
/// produced (compiler::Options::check_only). A compiled `.ir.json` is read instead
/// (ir::read_ir_file: throws ir::IrFormatError, which the driver reports with the file and the
/// JSON pointer, exit 1), with its source files for locations. --werror is the caller's.
compiler::CompileResult load_spec(const FrontendOptions& opts, bool check_only = false);
/// The same with explicit compiler options (e.g. Options::structure_warnings off).
compiler::CompileResult load_spec(const FrontendOptions& opts, const compiler::Options& options);
/// load_spec with --werror applied to the diagnostics (a promoted warning drops the program).
compiler::CompileResult compile_spec(const FrontendOptions& opts, bool check_only = false);

/// The program of opts.spec: a compiled `.ir.json` is read as it is, a spec is compiled (its
/// warnings printed unless `quiet`). On failure prints the error (or the diagnostics in
/// opts.format) and returns null: the command then exits with kExitErrors. `warnings` counts
/// the spec's warnings.
std::shared_ptr<const ir::Program> load_program(const FrontendOptions& opts,
                                                const std::string& command, bool quiet,
                                                int* warnings = nullptr);

/// Prints diagnostics in opts.format. JSON is
///   {"command", "file", "ok", "diagnostics": [...], "errors", "warnings"} + `extra` keys
/// (each diagnostic with severity, code, message, file, line, column, end_line, end_column,
/// notes, and extra when set). SARIF is a 2.1.0 log; `rules` describe codes outside the
/// front-end table (an analysis' own codes). Text prints nothing when there is nothing to say.
/// `extra` is taken by value and its keys are moved into the document: a caller that gives up
/// its report (std::move) does not hold it twice (a 100,000-node verify's report is GBs).
void print_diagnostics(const FrontendOptions& opts, const std::string& command,
                       const std::vector<dsl::Diagnostic>& diagnostics,
                       const dsl::SourceManager& sources,
                       nlohmann::json extra = nlohmann::json::object(),
                       const std::vector<dsl::RuleInfo>& rules = {});

/// kExitErrors if any diagnostic is an error (after --werror), else kExitOk.
int diagnostics_exit_code(const std::vector<dsl::Diagnostic>& diagnostics);

/// ir::write_output_file (mmca/ir/output_file.hpp): a regular file is replaced atomically, a
/// device or FIFO written in place, anything else refused. Throws ir::OutputError (a
/// std::runtime_error) with the path and the reason: the command exits 2.
void write_file_atomically(const std::string& path, const std::string& data);

}  // namespace mmca::tools
