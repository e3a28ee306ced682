// The compiler: loads a spec and the libraries it names, checks it (section 6 of the language
// reference) and lowers it to the IR. Analyses and the runtime call this to compile in-process.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mmca/dsl/diagnostics.hpp"
#include "mmca/dsl/source_manager.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::compiler {

struct Options {
  std::vector<std::string> lib_dirs;  // --lib DIR, searched first, in order
  bool use_mmca_path = true;          // then the colon-separated MMCA_PATH
  bool use_robot_lib = true;          // then the installed robot library (robots/lib)
};

struct CompileResult {
  /// Owns every file read (spec, libraries, imports); diagnostics and IR locations refer to it.
  dsl::SourceManager sources;
  std::vector<dsl::Diagnostic> diagnostics;
  /// Set when no error was reported.
  std::optional<ir::Program> program;

  bool has_errors() const;
};

/// Compiles the spec at `path`. Never throws for bad user input: problems are diagnostics.
CompileResult compile_file(const std::string& path, const Options& options = {});
/// Compiles `text` as if it were the file `name` (tests, fuzzing, in-memory specs).
CompileResult compile_source(const std::string& name, const std::string& text,
                             const Options& options = {});

}  // namespace mmca::compiler
