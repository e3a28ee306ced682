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
#include <stdexcept>

#include "mmca/ir/output_file.hpp"
#include "mmca/tools/command.hpp"

namespace mmca::tools {

compiler::Options FrontendOptions::compiler_options() const {
  compiler::Options o;
  o.lib_dirs = lib_dirs;
  return o;
}

void add_frontend_options(CLI::App& app, FrontendOptions& opts, bool with_format) {
  app.add_option("spec", opts.spec, "the .mmca spec")->required();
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
  } else {
    std::ifstream in(opts.spec, std::ios::binary);
    if (!in) reason = std::strerror(errno);
  }
  if (reason.empty()) return true;
  std::cerr << "mmca " << command << ": error: cannot open '" << opts.spec << "': " << reason
            << "\n";
  return false;
}

compiler::CompileResult compile_spec(const FrontendOptions& opts, bool check_only) {
  compiler::Options options = opts.compiler_options();
  options.check_only = check_only;
  compiler::CompileResult result = compiler::compile_file(opts.spec, options);
  if (opts.werror) {
    dsl::promote_warnings(result.diagnostics);
    if (dsl::has_errors(result.diagnostics)) result.program.reset();
  }
  return result;
}

void print_diagnostics(const FrontendOptions& opts, const std::string& command,
                       const std::vector<dsl::Diagnostic>& diagnostics,
                       const dsl::SourceManager& sources, const nlohmann::json& extra,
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
      const nlohmann::json d = dsl::render_json(diagnostics, sources);
      for (auto it = d.begin(); it != d.end(); ++it) j[it.key()] = it.value();
      if (extra.is_object())
        for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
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
