#include "mmca/tools/frontend_options.hpp"

#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "mmca/ir/ir_json.hpp"
#include "mmca/ir/output_file.hpp"
#include "mmca/tools/command.hpp"

namespace mmca::tools {

compiler::Options FrontendOptions::compiler_options() const {
  compiler::Options o;
  o.lib_dirs = lib_dirs;
  return o;
}

void add_frontend_options(CLI::App& app, FrontendOptions& opts, bool with_format) {
  app.add_option("spec", opts.spec, "the .mmca spec, or a compiled .ir.json")->required();
  app.add_option("--lib", opts.lib_dirs,
                 "directory searched for INTERFACE libraries (repeatable; before MMCA_PATH and "
                 "the robot library)")
      ->type_name("DIR")
      ->allow_extra_args(false);
  app.add_flag("--werror", opts.werror, "treat warnings as errors");
  if (with_format) {
    const std::map<std::string, OutputFormat> formats = {
        {"text", OutputFormat::Text}, {"json", OutputFormat::Json}, {"sarif", OutputFormat::Sarif}};
    app.add_option("--format", opts.format, "diagnostics format: text (default), json or sarif")
        ->transform(CLI::CheckedTransformer(formats, CLI::ignore_case).description(""))
        ->type_name("text|json|sarif");
  }
}

bool spec_readable(const FrontendOptions& opts, const std::string& command) {
  std::error_code ec;
  std::string reason;
  if (!std::filesystem::exists(opts.spec, ec)) {
    reason = "no such file";
  } else if (std::filesystem::is_directory(opts.spec, ec)) {
    reason = "is a directory";
  } else if (!std::filesystem::is_regular_file(opts.spec, ec)) {
    reason = "not a regular file";  // /dev/zero, a FIFO: an I/O error (exit 2), not a spec error
  } else {
    std::ifstream in(opts.spec, std::ios::binary);
    if (!in) reason = std::strerror(errno);
  }
  if (reason.empty()) return true;
  std::cerr << "mmca " << command << ": error: cannot open '" << opts.spec << "': " << reason
            << "\n";
  return false;
}

namespace {
// A compiled IR as a CompileResult: the program, and its source files (Program::files, in
// order, so the IR's locations resolve) as they are on disk now, or empty if they are gone.
compiler::CompileResult read_ir_result(const std::string& path) {
  compiler::CompileResult result;
  result.program = ir::read_ir_file(path);  // throws IrFormatError naming the file
  for (const std::string& file : result.program->files) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    if (in) text << in.rdbuf();
    result.sources.add_buffer(file, text.str());
  }
  result.node_count = result.program->nodes.size();
  result.variable_count = result.program->variables.size();
  result.type_count = result.program->types.size();
  return result;
}
}  // namespace

compiler::CompileResult load_spec(const FrontendOptions& opts, const compiler::Options& options) {
  if (ir::is_ir_path(opts.spec)) return read_ir_result(opts.spec);
  return compiler::compile_file(opts.spec, options);
}

compiler::CompileResult load_spec(const FrontendOptions& opts, bool check_only) {
  compiler::Options options = opts.compiler_options();
  options.check_only = check_only;
  return load_spec(opts, options);
}

compiler::CompileResult compile_spec(const FrontendOptions& opts, bool check_only) {
  compiler::CompileResult result = load_spec(opts, check_only);
  if (opts.werror) {
    dsl::promote_warnings(result.diagnostics);
    if (dsl::has_errors(result.diagnostics)) result.program.reset();
  }
  return result;
}

std::shared_ptr<const ir::Program> load_program(const FrontendOptions& opts,
                                                const std::string& command, bool quiet,
                                                int* warnings) {
  compiler::CompileResult result;
  try {
    result = compile_spec(opts);
  } catch (const ir::IrFormatError& e) {
    std::cerr << "mmca " << command << ": error: " << e.what() << "\n";  // names the file
    return nullptr;
  }
  if (warnings != nullptr) {
    *warnings = 0;
    for (const auto& d : result.diagnostics) *warnings += d.severity != dsl::Severity::Error;
  }
  if (diagnostics_exit_code(result.diagnostics) != kExitOk || !result.program) {
    FrontendOptions shown = opts;
    if (shown.format == OutputFormat::Sarif) shown.format = OutputFormat::Json;
    print_diagnostics(shown, command, result.diagnostics, result.sources);
    return nullptr;
  }
  if (!quiet) print_diagnostics(opts, command, result.diagnostics, result.sources);
  return std::make_shared<const ir::Program>(std::move(*result.program));
}

void print_diagnostics(const FrontendOptions& opts, const std::string& command,
                       const std::vector<dsl::Diagnostic>& diagnostics,
                       const dsl::SourceManager& sources, nlohmann::json extra,
                       const std::vector<dsl::RuleInfo>& rules) {
  switch (opts.format) {
    case OutputFormat::Text: {
      dsl::TextOptions t;
      t.color = isatty(STDERR_FILENO) && std::getenv("NO_COLOR") == nullptr;
      dsl::render_text(std::cerr, diagnostics, sources, t);
      break;
    }
    case OutputFormat::Json: {
      nlohmann::json j = nlohmann::json::object();
      j["command"] = command;
      j["file"] = opts.spec;
      j["ok"] = !dsl::has_errors(diagnostics);
      nlohmann::json d = dsl::render_json(diagnostics, sources);
      for (auto& [key, value] : d.items()) j[key] = std::move(value);
      if (extra.is_object())
        for (auto& [key, value] : extra.items()) j[key] = std::move(value);
      std::cout << j.dump(2) << "\n";
      break;
    }
    case OutputFormat::Sarif: {
      dsl::SarifTool tool;
      tool.name = "mmca";
      tool.version = MMCA_VERSION;
      tool.rules = rules;
      std::cout << dsl::render_sarif(diagnostics, sources, tool).dump(2) << "\n";
      break;
    }
  }
}

int diagnostics_exit_code(const std::vector<dsl::Diagnostic>& diagnostics) {
  return dsl::has_errors(diagnostics) ? kExitErrors : kExitOk;
}

void write_file_atomically(const std::string& path, const std::string& data) {
  ir::write_output_file(path, data);
}

}  // namespace mmca::tools
