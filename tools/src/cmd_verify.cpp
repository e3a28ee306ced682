// mmca verify SPEC: the CI gate. Compiles the spec, runs every analysis pass that exists and the
// VERIFY properties they can decide, prints the findings like compiler diagnostics (text, JSON or
// SARIF) and optionally a JUnit report. Exit status: 0 all pass, 1 an error finding or a failed
// property (or any warning with --werror), 2 usage or I/O error.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <memory>
#include <utility>

#include "mmca/analysis/certificate.hpp"
#include "mmca/analysis/verify.hpp"
#include "mmca/ir/limits.hpp"
#include "mmca/simulation/verify_pass.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"
#include "mmca/tools/option_checks.hpp"

namespace mmca::tools {
namespace {

struct VerifyArgs {
  FrontendOptions frontend;
  std::string junit;
  std::string certificate;
  double rate_hz = 0;
};

std::vector<std::string> error_lines(const std::vector<dsl::Diagnostic>& diagnostics,
                                     const dsl::SourceManager& sources) {
  std::vector<std::string> lines;
  for (const dsl::Diagnostic& d : diagnostics) {
    if (d.severity != dsl::Severity::Error) continue;
    std::string where;
    if (d.range.valid()) {
      const dsl::ResolvedRange r = sources.resolve(d.range);
      where = sources.name(d.range.file) + ":" + std::to_string(r.start.line) + ":" +
              std::to_string(r.start.column) + ": ";
    }
    lines.push_back(where + "error: " + d.message + " [" + d.code + "]");
  }
  return lines;
}

// --certificate: written only when the gate passed (a failed gate is said, not an error).
bool write_certificate(const VerifyArgs& args, const ir::Program& program,
                       const analysis::VerifyReport& report, bool fails) {
  if (fails) {
    std::cerr << "mmca verify: no certificate written: the gate failed\n";
    return true;
  }
  try {
    const analysis::Certificate c =
        analysis::make_certificate(program, report, MMCA_VERSION, args.frontend.spec);
    write_file_atomically(args.certificate, analysis::certificate_to_json(c).dump(2) + "\n");
    if (args.frontend.format == OutputFormat::Text)
      std::cout << "wrote certificate " << args.certificate << " (IR sha256 " << c.ir_sha256
                << ")\n";
  } catch (const std::exception& e) {
    std::cerr << "mmca verify: error: " << e.what() << "\n";
    return false;
  }
  return true;
}

int run(VerifyArgs& args) {
  FrontendOptions& opts = args.frontend;
  if (!spec_readable(opts, "verify")) return kExitUsage;
  if (args.rate_hz < 0) {
    std::cerr << "mmca verify: error: --rate must be positive\n";
    return kExitUsage;
  }
  // The graph structure (unreachable nodes, no path to End, unmapped events) is the discrete
  // pass's to report here, with its evidence: the compiler does not warn about it too.
  compiler::Options copts = opts.compiler_options();
  copts.structure_warnings = false;
  compiler::CompileResult result = load_spec(opts, copts);
  std::vector<dsl::Diagnostic> diagnostics = std::move(result.diagnostics);
  if (opts.werror) dsl::promote_warnings(diagnostics);
  // the compiler's own errors, for the JUnit "compile" testcase (findings are added below)
  const std::vector<std::string> compile_errors = error_lines(diagnostics, result.sources);

  auto write_junit = [&](const analysis::VerifyReport* report,
                         const analysis::LocationMap* locations) {
    if (args.junit.empty()) return true;
    try {
      write_file_atomically(args.junit,
                            analysis::render_junit(opts.spec, compile_errors, report, locations));
    } catch (const std::exception& e) {
      std::cerr << "mmca verify: error: " << e.what() << "\n";
      return false;
    }
    return true;
  };

  if (!result.program || dsl::has_errors(diagnostics)) {
    print_diagnostics(opts, "verify", diagnostics, result.sources,
                      {{"findings", nlohmann::json::array()},
                       {"properties", nlohmann::json::array()},
                       {"passes", nlohmann::json::array()}});
    if (!write_junit(nullptr, nullptr)) return kExitUsage;
    return kExitErrors;
  }

  const ir::Program& program = *result.program;
  analysis::AnalysisOptions options;
  if (args.rate_hz > 0) options.rate_hz = args.rate_hz;
  // Every pass of the analysis library, then the simulation of the spec's SWEEP (its own
  // library: mmca_analysis does not depend on mmca_simulation).
  std::vector<std::unique_ptr<analysis::Pass>> all_passes = analysis::default_passes();
  all_passes.push_back(simulation::make_sweep_pass({opts.spec, opts.compiler_options()}));
  analysis::VerifyReport report = analysis::run_verify(program, options, all_passes);
  if (opts.werror) analysis::promote_warnings(report.findings);
  const analysis::LocationMap locations(program, result.sources);

  for (const analysis::Finding& f : report.findings)
    diagnostics.push_back(analysis::to_diagnostic(f, locations));
  for (const analysis::PropertyOutcome& p : report.properties)
    diagnostics.push_back(analysis::property_diagnostic(p, locations));

  const bool fails = analysis::gate_fails(report) || dsl::has_errors(diagnostics);
  std::vector<dsl::RuleInfo> rules = analysis::analysis_rules();
  for (const dsl::RuleInfo& r : analysis::property_rules()) rules.push_back(r);
  nlohmann::json extra = analysis::report_to_json(report, locations);
  extra["gate"] = fails ? "failed" : "passed";
  print_diagnostics(opts, "verify", diagnostics, result.sources, std::move(extra), rules);
  if (opts.format == OutputFormat::Text)
    std::cout << analysis::render_text_summary(
        report, dsl::count(diagnostics, dsl::Severity::Error),
        dsl::count(diagnostics, dsl::Severity::Warning), fails);
  if (!write_junit(&report, &locations)) return kExitUsage;
  if (!args.certificate.empty() && !write_certificate(args, program, report, fails))
    return kExitUsage;
  return fails ? kExitErrors : kExitOk;
}

CommandAction setup(CLI::App& app) {
  auto args = std::make_shared<VerifyArgs>();
  add_frontend_options(app, args->frontend);
  app.add_option("--junit", args->junit,
                 "write a JUnit XML report (a testcase per pass and per "
                 "VERIFY property)")
      ->type_name("FILE")
      ->check(non_empty_path());
  app.add_option("--certificate", args->certificate,
                 "when the gate passes, write a certificate of the IR (for mmca run on a "
                 "non-sim backend and mmca hw-server)")
      ->type_name("FILE")
      ->check(non_empty_path());
  app.add_option("--rate", args->rate_hz,
                 "sample rate for sample_skip in Hz (default: the interface's fastest channel)")
      ->check(in_range({ir::kMinRateHz, ir::kMaxRateHz, "Hz"}))
      ->type_name("HZ");
  app.footer(
      "Exit status: 0 every analysis and property passed, 1 an error finding or a failed "
      "property (or a warning with --werror), 2 usage or I/O error. Properties that no analysis "
      "can decide yet are reported as 'not checked', never as passed.");
  return [args] { return run(*args); };
}

const bool registered = register_command(
    {"verify", "Run every analysis and the VERIFY properties: the CI gate (exit 1 on failure)",
     setup});

}  // namespace
}  // namespace mmca::tools
