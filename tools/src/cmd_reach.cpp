// mmca reach SPEC: sound reachability (analysis/include/mmca/analysis/reach/reach.hpp). Prints
// the verdict of every SAFE and REACH property (safe / unsafe with a simulated counterexample /
// reached / unreached / unknown with the reason), the bounds of every variable per node, and
// with --plot DIR an SVG per pair of variables. Exit status: 0 no property violated, 1 a
// property unsafe or unreached, or errors in the spec, 2 usage or I/O error.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include "mmca/analysis/finding.hpp"
#include "mmca/analysis/reach/reach.hpp"
#include "mmca/analysis/reach/report.hpp"
#include "mmca/ir/limits.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"
#include "mmca/tools/option_checks.hpp"

namespace mmca::tools {
namespace {

struct ReachArgs {
  FrontendOptions frontend;
  std::string format = "text";
  double horizon = 0, step = 0, rate = -1;
  int order = 20, max_jumps = 50, max_splits = 64;
  std::string plot;
};

void print_text(const analysis::reach::ReachResult& r, const ir::Program& p) {
  using analysis::format_number;
  std::cout << "reach: horizon " << format_number(r.horizon_s) << " s, step "
            << format_number(r.step_s) << " s, " << r.total_segments << " segments, "
            << r.total_jumps << " jumps, " << format_number(r.seconds) << " s"
            << (r.complete ? "" : " (incomplete)") << "\n";
  for (const auto& pr : r.properties)
    std::cout << "  "
              << (pr.kind == "SAFE" ? "SAFE " + (pr.label.empty() ? "#" + std::to_string(pr.index)
                                                                  : "\"" + pr.label + "\"")
                                    : pr.label)
              << ": " << analysis::reach::verdict_name(pr.verdict) << " (" << pr.reason << ")\n";
  for (std::size_t k = 0; k < p.nodes.size(); ++k) {
    const auto& nb = r.nodes[k];
    if (nb.box.is_empty()) continue;
    std::cout << "  node " << p.nodes[k].name << ": " << nb.segments << " segments, " << nb.jumps
              << " jumps;";
    for (std::size_t i = 0; i < p.variables.size(); ++i)
      std::cout << " " << p.variables[i].name << " in ["
                << format_number(nb.box.lo()[static_cast<Eigen::Index>(i)]) << ", "
                << format_number(nb.box.hi()[static_cast<Eigen::Index>(i)]) << "]";
    std::cout << "\n";
  }
  for (const std::string& n : r.notes) std::cout << "  note: " << n << "\n";
}

int write_plots(const ReachArgs& args, const analysis::reach::ReachResult& r,
                const ir::Program& p) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(args.plot, ec);
  if (ec) {
    std::cerr << "mmca reach: error: cannot create " << args.plot << ": " << ec.message() << "\n";
    return kExitUsage;
  }
  const int n = static_cast<int>(p.variables.size());
  for (const auto& [i, j] : analysis::reach::plot_pairs(p)) {
    int safe = -1;
    if (p.verify && !p.verify->safe.empty()) safe = 0;
    auto name = [&](int k) {
      return k == n ? std::string("t") : p.variables[static_cast<std::size_t>(k)].name;
    };
    const std::string file =
        (fs::path(args.plot) / ("reach_" + name(i) + "_" + name(j) + ".svg")).string();
    try {
      write_file_atomically(file, analysis::reach::render_svg(r, p, i, j, safe));
    } catch (const std::exception& e) {
      std::cerr << "mmca reach: error: " << e.what() << "\n";
      return kExitUsage;
    }
  }
  return kExitOk;
}

int run(ReachArgs& args) {
  FrontendOptions& opts = args.frontend;
  if (!spec_readable(opts, "reach")) return kExitUsage;
  if (args.horizon < 0 || args.step < 0 || args.order < 1 || args.max_jumps < 0 ||
      args.max_splits < 0) {
    std::cerr << "mmca reach: error: --horizon, --step must be positive, --order >= 1, "
                 "--max-jumps and --max-splits >= 0\n";
    return kExitUsage;
  }
  opts.format = args.format == "json" ? OutputFormat::Json : OutputFormat::Text;
  compiler::CompileResult result = load_spec(opts);
  std::vector<dsl::Diagnostic> diagnostics;
  for (dsl::Diagnostic& d : result.diagnostics)
    if (d.severity == dsl::Severity::Error) diagnostics.push_back(std::move(d));
  if (!result.program || dsl::has_errors(diagnostics)) {
    print_diagnostics(opts, "reach", diagnostics, result.sources,
                      {{"properties", nlohmann::json::array()}});
    return kExitErrors;
  }
  const ir::Program& program = *result.program;
  analysis::reach::ReachSettings s;
  if (args.horizon > 0) s.horizon_s = args.horizon;
  if (args.step > 0) s.step_s = args.step;
  if (args.rate >= 0) s.rate_hz = args.rate;
  s.order = args.order;
  s.max_jumps = args.max_jumps;
  s.max_splits = args.max_splits;
  s.progress = [](long segments, double t) {
    std::cerr << "\rmmca reach: " << segments << " segments, t >= " << std::setprecision(4) << t
              << " s   " << std::flush;
  };
  analysis::reach::ReachResult r;
  try {
    r = analysis::reach::analyze(program, s, !args.plot.empty() || args.format == "json");
  } catch (const std::exception& e) {
    std::cerr << "\nmmca reach: error: " << opts.spec << ": " << e.what() << "\n";
    return kExitErrors;
  }
  if (r.total_segments >= 2000) std::cerr << "\n";
  if (!args.plot.empty() && write_plots(args, r, program) != kExitOk) return kExitUsage;
  if (args.format == "json") {
    nlohmann::json j = analysis::reach::to_json(r, program, s);
    j["command"] = "reach";
    j["file"] = opts.spec;
    std::cout << j.dump(2) << "\n";
  } else {
    print_text(r, program);
  }
  for (const auto& pr : r.properties)
    if (pr.verdict == analysis::reach::Verdict::Unsafe ||
        pr.verdict == analysis::reach::Verdict::Unreached)
      return kExitErrors;
  return kExitOk;
}

CommandAction setup(CLI::App& app) {
  auto args = std::make_shared<ReachArgs>();
  add_frontend_options(app, args->frontend, false);
  app.add_option("--format", args->format, "output format")->check(CLI::IsMember({"text", "json"}));
  app.add_option("--horizon", args->horizon, "time horizon in s (default: VERIFY HORIZON, else 10)")
      ->check(in_range({0.0, 1e6, "s", true}))
      ->type_name("T");
  app.add_option("--step", args->step,
                 "flowpipe time step in s (default: min(horizon/1000, period/2))")
      ->check(in_range({0.0, 1e3, "s", true}))
      ->type_name("D");
  app.add_option("--order", args->order, "zonotope order kept after each step (default 20)")
      ->check(in_range({1, 1000, "", false, true}));
  app.add_option("--max-jumps", args->max_jumps, "bound on jumps per branch (default 50)")
      ->check(in_range({0, 100000, "", false, true}));
  app.add_option("--max-splits", args->max_splits,
                 "initial-set parts tried for a SAFE not proved on the whole set (default 64)")
      ->check(in_range({0, 100000, "", false, true}));
  app.add_option("--rate", args->rate,
                 "cycle rate in Hz (default: the interface's fastest; 0 continuous)")
      ->check(in_range({0.0, ir::kMaxRateHz, "Hz"}))
      ->type_name("HZ");
  app.add_option("--plot", args->plot, "write SVG projections of the flowpipe into DIR")
      ->check(non_empty_path())
      ->type_name("DIR");
  app.footer(
      "Exit status: 0 no property violated, 1 a property unsafe or unreached (or spec errors), "
      "2 usage or I/O error.");
  return [args] { return run(*args); };
}

const bool registered = register_command(
    {"reach", "Sound reachability: flowpipes, SAFE and REACH verdicts, bounds", setup});

}  // namespace
}  // namespace mmca::tools
