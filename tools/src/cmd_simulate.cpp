// mmca simulate SPEC: one run of the spec's hybrid automaton with CVODE, in the runtime's sampled
// cycle at the interface's rate (events at the cycle instants, docs/language.md 5.6), or with
// --rate 0 in continuous time (events located by root finding, docs/simulation.md). Prints the
// events, the final state, the solver statistics and the result (end, horizon, zeno,
// invariant_violation, error); --trace writes the dense trace as CSV, --plot an SVG of every
// variable over time.
//
// Exit status: 0 the simulation ran (whatever its result), 1 errors in the spec, 2 usage or I/O
// errors (bad --init/--param/--event values included), 3 the solver failed (result `error`).
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/simulation/report.hpp"
#include "mmca/simulation/setup.hpp"
#include "mmca/simulation/simulator.hpp"
#include "mmca/simulation/svg.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"
#include "mmca/tools/option_checks.hpp"

namespace mmca::tools {
namespace {

constexpr int kExitSolver = 3;

struct SimulateOptions {
  FrontendOptions front;
  std::string format = "text";
  std::vector<std::string> init, params, events;
  double horizon = 0.0;
  double rate = -1.0;  // < 0: the interface's rate
  double rtol = simulation::Options{}.rtol, atol = simulation::Options{}.atol;
  std::string method = "auto";
  int zeno_jumps = 100;
  double zeno_window = 1e-3;
  std::string trace, plot;
  double trace_dt = 0.0;
};

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};

std::string plot_svg(const std::string& spec, const ir::Program& p, const simulation::Result& r) {
  std::vector<simulation::svg::Panel> panels;
  const auto n = static_cast<std::size_t>(r.trace.nvars);
  for (std::size_t v = 0; v < n; ++v) {
    simulation::svg::Series s{p.variables[v].name, kPalette[v % 6], r.trace.time, {}};
    for (std::size_t k = 0; k < r.trace.time.size(); ++k) s.y.push_back(r.trace.x[k * n + v]);
    panels.push_back({p.variables[v].name + " (SI)", {std::move(s)}});
  }
  std::vector<double> marks;
  for (const auto& e : r.events) marks.push_back(e.time_s);
  const std::string title = std::filesystem::path(spec).filename().string() + ": " +
                            simulation::outcome_name(r.outcome) +
                            " at t = " + std::to_string(r.time_s) + " s, " +
                            std::to_string(r.events.size()) + " events (dashed)";
  return simulation::svg::time_series(title, "t (s)", panels, marks);
}

// Parses the word options into the simulator's; false (after printing why) on a bad one.
bool parse_words(const SimulateOptions& o, std::vector<std::pair<std::string, double>>& inits,
                 std::vector<std::pair<std::string, double>>& params,
                 std::vector<simulation::ScheduledEvent>& events) {
  try {
    for (const auto& s : o.init) inits.push_back(simulation::parse_assignment(s));
    for (const auto& s : o.params) params.push_back(simulation::parse_assignment(s));
    for (const auto& s : o.events) {
      const auto at = s.find('@');
      if (at == std::string::npos || at == 0)
        throw std::invalid_argument("--event '" + s + "': expected EVENT@SECONDS");
      const auto t = simulation::parse_assignment("t=" + s.substr(at + 1)).second;
      if (t < 0.0) throw std::invalid_argument("--event '" + s + "': negative time");
      events.push_back({t, s.substr(0, at)});
    }
  } catch (const std::exception& e) {
    std::cerr << "mmca simulate: error: " << e.what() << "\n";
    return false;
  }
  return true;
}

// The spec compiled with the --param values; nullopt, or the exit status after printing why.
std::optional<int> compile_spec(const SimulateOptions& o,
                                const std::vector<std::pair<std::string, double>>& params,
                                compiler::CompileResult& compiled) {
  try {
    compiled = simulation::compile_with_params(o.front.spec, o.front.compiler_options(), params);
  } catch (const std::exception& e) {
    std::cerr << "mmca simulate: error: --param: " << e.what() << "\n";
    return kExitUsage;
  }
  if (compiled.program) return std::nullopt;
  FrontendOptions text = o.front;
  text.format = o.format == "json" ? OutputFormat::Json : OutputFormat::Text;
  print_diagnostics(text, "simulate", compiled.diagnostics, compiled.sources);
  return kExitErrors;
}

// The simulator's options from the command line's (the schedule is already in so); false after
// printing why (a --rate the interface cannot have).
bool simulator_options(const SimulateOptions& o, const ir::Program& p, simulation::Options& so) {
  so.method = *simulation::parse_method(o.method);
  so.rtol = o.rtol;
  so.atol = o.atol;
  if (o.horizon > 0.0) so.horizon_s = o.horizon;
  so.zeno_jumps = o.zeno_jumps;
  so.zeno_window_s = o.zeno_window;
  so.trace = !o.trace.empty() || !o.plot.empty();
  try {
    so.cycle_s = simulation::cycle_for_rate(p, o.rate);
  } catch (const std::exception& e) {
    std::cerr << "mmca simulate: error: " << e.what() << "\n";
    return false;
  }
  so.trace_dt_s = o.trace_dt;
  return true;
}

// --trace (CSV) and --plot (SVG), atomically; the files written, or nullopt after printing why.
std::optional<std::vector<std::string>> write_outputs(const SimulateOptions& o,
                                                      const ir::Program& p,
                                                      const simulation::Result& r) {
  std::vector<std::string> written;
  try {
    if (!o.trace.empty()) {
      write_file_atomically(o.trace, simulation::trace_csv(p, r));
      written.push_back(o.trace);
    }
    if (!o.plot.empty()) {
      std::filesystem::create_directories(o.plot);
      const std::string f = (std::filesystem::path(o.plot) / "trace.svg").string();
      write_file_atomically(f, plot_svg(o.front.spec, p, r));
      written.push_back(f);
    }
  } catch (const std::exception& e) {
    std::cerr << "mmca simulate: error: " << e.what() << "\n";
    return std::nullopt;
  }
  return written;
}

void print_json(const SimulateOptions& o, const simulation::Options& so, const nlohmann::json& j,
                const std::vector<std::string>& written) {
  nlohmann::json doc = {
      {"command", "simulate"},
      {"file", o.front.spec},
      {"options",
       {{"method", o.method},
        {"rtol", so.rtol},
        {"atol", so.atol},
        {"cycle", so.cycle_s},
        {"horizon", so.horizon_s ? nlohmann::json(*so.horizon_s) : nlohmann::json(nullptr)}}}};
  doc.update(j);
  doc["written"] = written;
  std::cout << doc.dump(2) << "\n";
}

void print_text(const ir::Program& p, const simulation::Options& so, const simulation::Result& r,
                const nlohmann::json& j, const std::vector<std::string>& written) {
  for (const auto& e : j["events"])
    std::cout << "t=" << e["time"].get<double>() << " s  " << e["from"].get<std::string>() << " --"
              << (e["event"].is_null() ? "?" : e["event"].get<std::string>()) << "--> "
              << (e["ignored"].get<bool>() ? "(ignored)"
                  : e["fault"].get<bool>() ? "(fault stop)"
                                           : e["to"].get<std::string>())
              << "\n";
  std::cout << (so.cycle_s > 0.0 ? "sampled cycle, T = " + std::to_string(so.cycle_s) + " s"
                                 : std::string("continuous time"))
            << "\n";
  std::cout << "result: " << simulation::outcome_name(r.outcome) << " at t=" << r.time_s << " s in "
            << p.node_name(r.node) << "\n";
  if (!r.message.empty()) std::cout << "  " << r.message << "\n";
  std::cout << "final state:";
  for (const auto& [k, v] : j["final"]["state"].items()) std::cout << " " << k << "=" << v;
  std::cout << "\nsolver: " << r.stats.steps << " steps, " << r.stats.rhs_evals
            << " RHS evaluations, " << r.stats.root_evals << " root evaluations, " << r.stats.jumps
            << " jumps";
  if (r.stiff_switch_s)
    std::cout << "; stiff from t=" << *r.stiff_switch_s << " s: "
              << simulation::method_name(
                     simulation::auto_stiff_method(so, static_cast<int>(p.variables.size())));
  std::cout << "\n";
  for (const auto& s : j["safe"])
    std::cout << "SAFE " << s["label"].get<std::string>() << ": worst margin " << s["worst_margin"]
              << " at t=" << s["worst_time"]
              << (s["first_violation"].is_null() ? std::string()
                                                 : ", violated at t=" + s["first_violation"].dump())
              << "\n";
  for (const auto& f : written) std::cout << "wrote " << f << "\n";
}

int run(const SimulateOptions& o) {
  if (!spec_readable(o.front, "simulate")) return kExitUsage;
  std::vector<std::pair<std::string, double>> inits, params;
  simulation::Options so;
  if (!parse_words(o, inits, params, so.schedule)) return kExitUsage;
  compiler::CompileResult compiled;
  if (const auto rc = compile_spec(o, params, compiled)) return *rc;
  const ir::Program& p = *compiled.program;
  std::vector<double> x0 = simulation::initial_state(p);
  try {
    simulation::apply_inits(p, x0, inits);
  } catch (const std::exception& e) {
    std::cerr << "mmca simulate: error: --init: " << e.what() << "\n";
    return kExitUsage;
  }
  if (!simulator_options(o, p, so)) return kExitUsage;
  auto [monitors, labels] = simulation::safe_monitors(p);
  so.monitors = std::move(monitors);
  simulation::Result r;
  try {
    simulation::Simulator sim(p, so);
    r = sim.run(x0);
  } catch (const std::exception& e) {
    std::cerr << "mmca simulate: error: " << e.what() << "\n";
    return kExitUsage;
  }
  const auto written = write_outputs(o, p, r);
  if (!written) return kExitUsage;
  const nlohmann::json j = simulation::to_json(p, r, labels);
  if (o.format == "json")
    print_json(o, so, j, *written);
  else
    print_text(p, so, r, j, *written);
  return r.outcome == simulation::Outcome::Error ? kExitSolver : kExitOk;
}

CommandAction setup(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  add_frontend_options(app, o->front, false);
  app.add_option("--format", o->format, "output: text (default) or json")
      ->check(CLI::IsMember({"text", "json"}))
      ->type_name("text|json");
  app.add_option("--init", o->init, "initial value of a model variable, SI (repeatable)")
      ->type_name("VAR=VALUE");
  app.add_option("--param", o->params, "a node parameter's value, SI (repeatable)")
      ->type_name("NODE.PARAM=VALUE");
  app.add_option("--event", o->events, "a sensor-driven event at a time (repeatable)")
      ->type_name("EVENT@S");
  app.add_option("--horizon", o->horizon, "simulated time, s (default: VERIFY HORIZON, else 10)")
      ->check(in_range({0.0, 1e6, "s", true}))
      ->type_name("S");
  app.add_option("--rate", o->rate,
                 "control rate, Hz (default: the interface's fastest channel, as the runtime; 0: "
                 "continuous time, events located by root finding)")
      ->check(in_range({0.0, 1e5, "Hz"}))
      ->type_name("HZ");
  add_tolerance_options(app, o->rtol, o->atol);
  app.add_option("--method", o->method,
                 "auto (default: dopri5, rodas or bdf once stiffness is detected), bdf (stiff), "
                 "rodas (stiff, Rosenbrock Rodas4), ros4 (stiff, 4-stage Rosenbrock), adams or "
                 "dopri5 (explicit Dormand-Prince 5(4))")
      ->check(CLI::IsMember({"bdf", "adams", "dopri5", "auto", "rodas", "ros4"}));
  app.add_option("--zeno-jumps", o->zeno_jumps, "Zeno guard: more than N jumps ... (default 100)")
      ->check(in_range({1, 1e8, "", false, true}));
  app.add_option("--zeno-window", o->zeno_window, "... within this many seconds (default 1e-3)")
      ->check(in_range({0.0, 1e6, "s"}));
  app.add_option("--trace", o->trace, "write the dense trace as CSV")
      ->check(non_empty_path())
      ->type_name("FILE");
  app.add_option("--trace-dt", o->trace_dt,
                 "trace grid, s (default 0: every solver step and event)")
      ->check(in_range({0.0, 1e6, "s"}));
  app.add_option("--plot", o->plot, "write DIR/trace.svg (every variable over time)")
      ->type_name("DIR")
      ->check(non_empty_path());
  app.footer(
      "Exit status: 0 simulated (any result), 1 errors in the spec, 2 usage or I/O error, 3 the "
      "solver failed.");
  return [o] { return run(*o); };
}

const bool registered = register_command(
    {"simulate",
     "Simulate the spec's hybrid automaton (CVODE; the runtime's sampled cycle, or continuous "
     "time)",
     setup});

}  // namespace
}  // namespace mmca::tools
