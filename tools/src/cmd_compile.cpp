// mmca compile SPEC -o OUT.ir.json: the IR that the analyses and the runtime read.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>

#include "mmca/ir/ir_json.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"
#include "mmca/tools/option_checks.hpp"

namespace mmca::tools {
namespace {

struct CompileOptions {
  FrontendOptions front;
  std::string output;
};

CommandAction setup(CLI::App& app) {
  auto opts = std::make_shared<CompileOptions>();
  add_frontend_options(app, opts->front);
  app.add_option("-o,--output", opts->output,
                 "the IR file to write (default: SPEC's name with .ir.json, in the current "
                 "directory)")
      ->type_name("FILE")
      ->check(non_empty_path());
  app.footer(
      "Nothing is written when the spec has errors. Exit status: 0 written, 1 errors in "
      "the spec, 2 usage or I/O error.");
  return [opts] {
    const FrontendOptions& front = opts->front;
    if (!spec_readable(front, "compile")) return static_cast<int>(kExitUsage);
    std::string output = opts->output;
    if (output.empty()) output = std::filesystem::path(front.spec).stem().string() + ".ir.json";
    const compiler::CompileResult result = compile_spec(front);
    nlohmann::json extra = nlohmann::json::object();
    int code = diagnostics_exit_code(result.diagnostics);
    if (result.program) {
      try {
        ir::write_ir_file(*result.program, output);
        extra["output"] = output;
      } catch (const std::exception& e) {
        print_diagnostics(front, "compile", result.diagnostics, result.sources, extra);
        std::cerr << "mmca compile: error: " << e.what() << "\n";
        return static_cast<int>(kExitUsage);
      }
    }
    print_diagnostics(front, "compile", result.diagnostics, result.sources, extra);
    if (front.format == OutputFormat::Text && result.program)
      std::cout << "wrote " << output << "\n";
    return code;
  };
}

const bool registered = register_command(
    {"compile", "Compile a spec to the IR (-o spec.ir.json) for the analyses and the runtime",
     setup});

}  // namespace
}  // namespace mmca::tools
