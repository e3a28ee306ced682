// mmca check SPEC: the lexical, syntactic and semantic check of a spec and its libraries.
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"

namespace mmca::tools {
namespace {

CommandAction setup(CLI::App& app) {
  auto opts = std::make_shared<FrontendOptions>();
  auto quiet = std::make_shared<bool>(false);
  add_frontend_options(app, *opts);
  app.add_flag("-q,--quiet", *quiet, "print nothing but diagnostics");
  app.footer(
      "Exit status: 0 clean (warnings allowed unless --werror), 1 errors, 2 usage or I/O error.");
  return [opts, quiet] {
    if (!spec_readable(*opts, "check")) return static_cast<int>(kExitUsage);
    // Diagnostics only: every check runs, the models are not instantiated (see Options).
    const compiler::CompileResult result = compile_spec(*opts, /*check_only=*/true);
    const bool ok = !dsl::has_errors(result.diagnostics);
    nlohmann::json extra = nlohmann::json::object();
    if (ok) {
      extra["nodes"] = result.node_count;
      extra["variables"] = result.variable_count;
      extra["types"] = result.type_count;
    }
    print_diagnostics(*opts, "check", result.diagnostics, result.sources, extra);
    if (opts->format == OutputFormat::Text && ok && !*quiet)
      std::cout << opts->spec << ": ok: " << result.node_count << " nodes, "
                << result.variable_count << " model variables, " << result.type_count
                << " primitive types\n";
    return diagnostics_exit_code(result.diagnostics);
  };
}

const bool registered = register_command(
    {"check", "Check a spec: lexical, syntactic and semantic checks (exit 1 on errors)", setup});

}  // namespace
}  // namespace mmca::tools
