// mmca verify SPEC: the CI gate. Compiles the spec, runs every analysis pass that exists and the
// VERIFY properties they can decide, prints the findings like compiler diagnostics (text, JSON or
// SARIF) and optionally a JUnit report. Exit status: 0 all pass, 1 an error finding or a failed
// property (or any warning with --werror), 2 usage or I/O error.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <memory>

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

  nlohmann::json findings = nlohmann::json::array();
  for (const analysis::Finding& f : report.findings)
    findings.push_back(analysis::finding_to_json(f, locations));
  nlohmann::json properties = nlohmann::json::array();
  for (const analysis::PropertyOutcome& p : report.properties)
    properties.push_back(analysis::property_to_json(p, locations));
  nlohmann::json passes = nlohmann::json::array();
  for (const analysis::PassOutcome& o : report.passes)
    passes.push_back({{"name", o.name},
                      {"description", o.description},
                      {"seconds", o.seconds},
                      {"findings", o.result.findings.size()},
                      {"summary", o.result.summary},
                      {"details", o.result.details}});
  const bool fails = analysis::gate_fails(report) || dsl::has_errors(diagnostics);
  std::vector<dsl::RuleInfo> rules = analysis::analysis_rules();
  for (const dsl::RuleInfo& r : analysis::property_rules()) rules.push_back(r);
  print_diagnostics(opts, "verify", diagnostics, result.sources,
                    {{"findings", findings},
                     {"properties", properties},
                     {"passes", passes},
                     {"gate", fails ? "failed" : "passed"}},
                    rules);

  if (opts.format == OutputFormat::Text) {
    for (const analysis::PassOutcome& o : report.passes)
      for (const std::string& line : o.result.summary) std::cout << line << "\n";
    int failed = 0, passed = 0, unchecked = 0;
    for (const analysis::PropertyOutcome& p : report.properties) {
      std::cout << "property " << analysis::property_status_name(p.status) << ": " << p.text
                << "\n";
      failed += p.status == analysis::PropertyStatus::Failed;
      passed += p.status == analysis::PropertyStatus::Passed;
      unchecked += p.status == analysis::PropertyStatus::NotChecked;
    }
    const int errors = dsl::count(diagnostics, dsl::Severity::Error);
    const int warnings = dsl::count(diagnostics, dsl::Severity::Warning);
    std::cout << "verify: " << (fails ? "FAILED" : "passed") << " (" << errors << " error"
              << (errors == 1 ? "" : "s") << ", " << warnings << " warning"
              << (warnings == 1 ? "" : "s") << "; properties: " << passed << " passed, " << failed
              << " failed, " << unchecked << " not checked)\n";
  }
  if (!write_junit(&report, &locations)) return kExitUsage;
  if (!args.certificate.empty()) {
    if (fails) {
      std::cerr << "mmca verify: no certificate written: the gate failed\n";
    } else {
      try {
        const analysis::Certificate c =
            analysis::make_certificate(program, report, MMCA_VERSION, opts.spec);
        write_file_atomically(args.certificate, analysis::certificate_to_json(c).dump(2) + "\n");
        if (opts.format == OutputFormat::Text)
          std::cout << "wrote certificate " << args.certificate << " (IR sha256 " << c.ir_sha256
                    << ")\n";
      } catch (const std::exception& e) {
        std::cerr << "mmca verify: error: " << e.what() << "\n";
        return kExitUsage;
      }
    }
  }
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
