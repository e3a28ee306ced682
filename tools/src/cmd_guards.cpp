// mmca guards SPEC: the guard-consistency analysis alone (dead guards, overlaps with a witness,
// blocking, entry states outside the invariant, guards a sampled runtime can step over).
// Exit status: 0 no error finding (warnings allowed unless --werror), 1 errors, 2 usage or I/O.
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

#include "mmca/analysis/guards.hpp"
#include "mmca/analysis/verify.hpp"
#include "mmca/ir/limits.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"
#include "mmca/tools/option_checks.hpp"

namespace mmca::tools {
namespace {

struct GuardsArgs {
  FrontendOptions frontend;
  double rate_hz = 0;
};

int run(GuardsArgs& args) {
  FrontendOptions& opts = args.frontend;
  if (!spec_readable(opts, "guards")) return kExitUsage;
  if (args.rate_hz < 0) {
    std::cerr << "mmca guards: error: --rate must be positive\n";
    return kExitUsage;
  }
  compiler::CompileResult result = load_spec(opts);
  std::vector<dsl::Diagnostic> diagnostics;
  // Only the compiler's errors here: its warnings are `mmca check`'s business.
  for (dsl::Diagnostic& d : result.diagnostics)
    if (d.severity == dsl::Severity::Error) diagnostics.push_back(std::move(d));
  if (!result.program || dsl::has_errors(diagnostics)) {
    print_diagnostics(opts, "guards", diagnostics, result.sources,
                      {{"findings", nlohmann::json::array()}});
    return kExitErrors;
  }
  const ir::Program& program = *result.program;
  analysis::AnalysisOptions options;
  if (args.rate_hz > 0) options.rate_hz = args.rate_hz;
  std::vector<std::unique_ptr<analysis::Pass>> passes;
  passes.push_back(std::make_unique<analysis::GuardPass>());
  analysis::VerifyReport report = analysis::run_verify(program, options, passes);
  if (opts.werror) analysis::promote_warnings(report.findings);
  const analysis::LocationMap locations(program, result.sources);

  nlohmann::json findings = nlohmann::json::array();
  for (const analysis::Finding& f : report.findings) {
    diagnostics.push_back(analysis::to_diagnostic(f, locations));
    findings.push_back(analysis::finding_to_json(f, locations));
  }
  const auto& pass = report.passes.front();
  print_diagnostics(
      opts, "guards", diagnostics, result.sources,
      {{"findings", findings}, {"summary", pass.result.summary}, {"details", pass.result.details}},
      analysis::analysis_rules());
  if (opts.format == OutputFormat::Text)
    for (const std::string& line : pass.result.summary) std::cout << line << "\n";
  return dsl::has_errors(diagnostics) ? kExitErrors : kExitOk;
}

CommandAction setup(CLI::App& app) {
  auto args = std::make_shared<GuardsArgs>();
  add_frontend_options(app, args->frontend);
  app.add_option("--rate", args->rate_hz,
                 "sample rate for sample_skip in Hz (default: the interface's fastest channel)")
      ->check(in_range({ir::kMinRateHz, ir::kMaxRateHz, "Hz"}))
      ->type_name("HZ");
  app.footer(
      "Exit status: 0 no error finding (warnings allowed unless --werror), 1 errors, "
      "2 usage or I/O error.");
  return [args] { return run(*args); };
}

const bool registered = register_command(
    {"guards", "Guard consistency: dead guards, overlaps, blocking, entry states, sample skips",
     setup});

}  // namespace
}  // namespace mmca::tools
