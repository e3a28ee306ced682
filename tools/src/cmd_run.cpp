// mmca run SPEC: runs a spec (or a compiled .ir.json) on the runtime engine against an interface
// backend (the simulated Puma560_XR4000 by default), in simulated time unless --realtime.
//
// Prints every transition with its time, the cycle statistics and, when the interface reports
// the end-effector (the sim's probe columns), its peak and RMS deviation from where it was at the
// first cycle: the seed paper's Figures 6 and 7. --trace writes a CSV of every cycle (with the
// model variables), --plot the node time line, the model variables and an SVG figure of the
// base motion and the end-effector deviation.
//
// Exit status: 0 the run ended (End reached or the duration elapsed), 1 errors in the spec or in
// binding it to the interface, 2 usage or I/O errors, 3 a runtime fault (the safe stop was taken:
// the reason is printed).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/analysis/certificate.hpp"
#include "mmca/dsl/diagnostics.hpp"
#include "mmca/hardware/client.hpp"
#include "mmca/hardware/net_backend.hpp"
#include "mmca/ir/bounds.hpp"
#include "mmca/ir/limits.hpp"
#include "mmca/report/graph.hpp"
#include "mmca/report/monitor.hpp"
#include "mmca/runtime/session.hpp"
#include "mmca/sim/door_primitives.hpp"
#include "mmca/sim/register.hpp"
#include "mmca/sim/run_setup.hpp"
#include "mmca/sim/world_report.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/door_plot.hpp"
#include "mmca/tools/frontend_options.hpp"
#include "mmca/tools/option_checks.hpp"
#include "mmca/tools/run_plots.hpp"
#include "mmca/tools/run_summary.hpp"
#include "mmca/tools/run_verification.hpp"
#include "mmca/tools/signals.hpp"

namespace mmca::tools {
namespace {

constexpr int kExitFault = 3;

struct RunOptions {
  FrontendOptions front;
  std::string format = "text";
  std::string backend = "sim";
  double rate_hz = 0.0;
  double duration_s = 0.0;
  sim::RunScenario scenario;
  std::string trace;
  std::string plot;
  std::string world;      // --world FILE|none
  std::string behaviors;  // --behaviors FILE: the arbiter's configuration
  bool realtime = false;
  std::vector<std::string> init;
  std::vector<std::string> sim;
  std::vector<std::string> events;
  int substeps = 4;
  CLI::Option* monitor = nullptr;  // --monitor [HOST:PORT]: given when count() > 0
  std::string monitor_address;
  double monitor_wait_s = 0.0;
  // backend net (docs/hardware.md)
  std::string connect = "tcp://127.0.0.1:7700";
  std::string keys;
  std::string certificate;
  bool allow_unverified = false;
  bool invariant_monitors = false;  // --invariant-monitors (always on for net)
};

// ---- small helpers --------------------------------------------------------------------------

bool split_pair(const std::string& s, char sep, std::string& key, std::string& value) {
  const auto pos = s.find(sep);
  if (pos == std::string::npos || pos == 0 || pos + 1 >= s.size()) return false;
  key = s.substr(0, pos);
  value = s.substr(pos + 1);
  return true;
}

bool parse_double(const std::string& s, double& out) {
  const auto v = ir::parse_finite(s);
  if (v) out = *v;
  return v.has_value();
}

void usage_error(const std::string& message) {
  std::cerr << "mmca run: error: " << message << "\n";
}

// ---- the session's options from the command line ----------------------------------------------

/// --sim, --init and --event into the session's options; false (after the message) on a
/// malformed value.
bool session_options(const RunOptions& opts, runtime::SessionOptions& so) {
  runtime::InterfaceOptions extra;
  for (const auto& kv : opts.sim) {
    std::string k, v;
    if (!split_pair(kv, '=', k, v))
      return usage_error("--sim " + kv + ": expected KEY=VALUE"), false;
    extra[k] = v;
  }
  so.backend = opts.backend;
  so.interface_options =
      opts.backend == "sim" ? sim::interface_options(opts.scenario, extra) : extra;
  so.engine.monitors = opts.invariant_monitors || opts.backend != "sim";
  if (opts.backend == "net") {
    so.interface_options.emplace("connect", opts.connect);
    so.interface_options.emplace("keys", opts.keys);
  }
  so.engine.mode = opts.realtime ? runtime::ClockMode::RealTime : runtime::ClockMode::Simulated;
  so.automaton.name = std::filesystem::path(opts.front.spec).filename().string();
  so.automaton.rate_hz = opts.rate_hz;
  so.automaton.model_substeps = opts.substeps;
  sim::add_estimator_options(so.automaton, opts.scenario, so.interface_options);
  for (const auto& kv : opts.init) {
    std::string k, v;
    double value = 0.0;
    if (!split_pair(kv, '=', k, v) || !parse_double(v, value))
      return usage_error("--init " + kv + ": expected VAR=NUMBER (SI units)"), false;
    so.automaton.initial_values[k] = value;
  }
  for (const auto& ev : opts.events) {
    std::string name, at;
    double t = 0.0;
    if (!split_pair(ev, '@', name, at) || !parse_double(at, t) || t < 0.0)
      return usage_error("--event " + ev + ": expected EVENT@SECONDS"), false;
    so.injections.push_back({t, name});
  }
  return true;
}

/// --event and --init name what the program declares; else a usage error with "did you mean".
bool check_names(const ir::Program& program, const runtime::SessionOptions& so) {
  for (const std::string& name : runtime::unknown_event_names(program, so.injections)) {
    std::vector<std::string> events;
    for (const auto& n : program.nodes)
      for (const auto& e : n.events) events.push_back(e.name);
    std::string message = "--event " + name;
    message += "@...: no node declares an event '" + name + "'";
    message += dsl::did_you_mean(name, events);
    usage_error(message);
    return false;
  }
  std::vector<std::string> vars;
  for (const auto& v : program.variables)
    if (!v.builtin) vars.push_back(v.name);
  for (const auto& [name, value] : so.automaton.initial_values) {
    if (std::find(vars.begin(), vars.end(), name) != vars.end()) continue;
    std::string message = "--init " + name;
    message += "=...: the program has no model variable '" + name + "'";
    message += dsl::did_you_mean(name, vars);
    usage_error(message);
    return false;
  }
  return true;
}

void print_transition(const runtime::TransitionRow& row) {
  if (row.kind == "ignored") {
    std::cout << "t=" << format_fixed(row.t_s) << " s  " << row.from << ": event " << row.event
              << (row.injected ? " (injected)" : "") << " has no transition (ignored)\n";
  } else {
    std::cout << "t=" << format_fixed(row.t_s) << " s  " << row.from << " -> " << row.to << "  ["
              << row.event << (row.injected ? ", injected" : "") << "]\n";
  }
}

// A forced transition is said on stderr in every output format.
void warn_forced(const runtime::TransitionRow& row) {
  if (row.forced)
    std::cerr << "mmca run: warning: t=" << format_fixed(row.t_s) << " s: the injected event "
              << row.event
              << " has a WHEN guard; the transition was forced whatever the guard's value\n";
}

// ---- outputs ----------------------------------------------------------------------------------

/// The trace CSV and the figures; returns the files written. Throws on an I/O error.
std::vector<std::string> write_outputs(const RunOptions& opts, const runtime::Session& session,
                                       const sim::Deviation& dev, const RunVerification& ver) {
  std::vector<std::string> written;
  const runtime::TraceTable& trace = session.trace();
  if (!opts.trace.empty()) {
    std::ostringstream csv;
    if (ver.unverified)
      csv << "# UNVERIFIED program run on backend " << opts.backend
          << " (--allow-unverified), IR sha256 " << ver.ir_sha256 << "\n";
    auto columns = sim::trace_csv_columns(trace, dev);
    for (auto& c : sim::world_csv_columns(trace)) columns.push_back(std::move(c));
    runtime::add_model_columns(columns, trace, *session.engine().program(0));
    runtime::write_csv(csv, trace, columns,
                       [&](const runtime::TraceRecord& r) { return session.node_name(r); });
    write_file_atomically(opts.trace, csv.str());
    written.push_back(opts.trace);
  }
  if (opts.plot.empty()) return written;
  for (auto& f :
       write_timeline_plots(opts.plot, trace, *session.engine().program(0), session.transitions(),
                            std::filesystem::path(opts.front.spec).filename().string()))
    written.push_back(std::move(f));
  if (!run_plots_available(trace)) {
    std::cerr << "mmca run: note: base.svg, ee.svg and figure.svg need an interface that reports "
                 "the base pose and the end-effector (backend sim)\n";
    return written;
  }
  const sim::RunScenario& sc = opts.scenario;
  std::ostringstream title;
  title << std::filesystem::path(opts.front.spec).filename().string() << ": scenario "
        << sc.scenario << ", odometry " << format_fixed(sc.odometry_rate_hz, 0) << " Hz / "
        << format_fixed(sc.odometry_delay_s * 1e3, 0) << " ms, estimator " << sc.estimator
        << "; peak " << format_fixed(dev.peak_mm, 1) << " mm";
  for (auto& f : write_run_plots(opts.plot, trace, dev, title.str(), sc.scenario == "rotate"))
    written.push_back(std::move(f));
  if (const auto* s = dynamic_cast<const sim::SimInterface*>(
          &const_cast<runtime::Session&>(session).interface());
      s != nullptr && s->config().world) {
    const std::string t = std::filesystem::path(opts.front.spec).filename().string() + " in " +
                          std::filesystem::path(s->config().world->source).filename().string();
    for (auto& f :
         write_door_plots(opts.plot, trace, *s->config().world, s->config().base.radius_m, t))
      written.push_back(std::move(f));
  }
  return written;
}

/// SIGINT/SIGTERM during the run: the engine is asked to stop (again every 10 ms, so a stop
/// between two injection chunks is not lost); the command then takes the safe stop and still
/// writes its outputs and summary (stop_reason "signal"). A second signal exits at once.
class SignalWatch {
 public:
  explicit SignalWatch(runtime::Engine& engine) : thread_([this, &engine] { watch(engine); }) {
    enable_safe_stop();
  }
  ~SignalWatch() {
    done_.store(true);
    thread_.join();
  }
  SignalWatch(const SignalWatch&) = delete;
  SignalWatch& operator=(const SignalWatch&) = delete;

 private:
  void watch(runtime::Engine& engine) const {
    while (!done_.load()) {
      if (stop_signal() != 0) engine.request_stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// --monitor: the live view (report/include/mmca/report/monitor.hpp) on the session's engine,
// fed with its trace records; waits up to --monitor-wait s for a first viewer.
std::unique_ptr<report::Monitor> start_monitor(const RunOptions& opts, runtime::Session& session,
                                               const ir::Program& program) {
  report::MonitorOptions mo;
  if (!report::parse_listen_address(opts.monitor_address, mo)) {
    usage_error("--monitor " + opts.monitor_address + ": expected [HOST:]PORT");
    return nullptr;
  }
  mo.title = std::filesystem::path(opts.front.spec).filename().string();
  try {
    const dsl::SourceManager no_sources;  // parameter names without their source text
    mo.graph_svg = report::svg_element(report::render_svg(
        report::to_dot(program, no_sources, std::filesystem::path(opts.front.spec).stem().string(),
                       {true, false})));
  } catch (const std::exception& e) {
    std::cerr << "mmca run: warning: no graph on the live page: " << e.what() << "\n";
  }
  auto m = std::make_unique<report::Monitor>(session.engine(), mo);
  try {
    m->start();
  } catch (const std::exception& e) {
    std::cerr << "mmca run: error: --monitor: " << e.what() << "\n";
    return nullptr;
  }
  session.on_record([mp = m.get()](const runtime::TraceRecord& r) { mp->on_record(r); });
  const bool v6 = mo.address.find(':') != std::string::npos;
  std::cerr << "mmca run: monitor: http://" << (v6 ? "[" + mo.address + "]" : mo.address) << ":"
            << m->port() << "/" << std::endl;
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(opts.monitor_wait_s);
  while (m->viewers() == 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return m;
}

// ---- the command
// ------------------------------------------------------------------------------

// The world of the run (sim::configure_world) and the net backend's endpoint and rate.
// Returns the exit status of a refusal (said), or -1 to go on.
int configure_backend(const RunOptions& opts, const ir::Program& program,
                      runtime::SessionOptions& so, std::unique_ptr<sim::WorldRegistries>& world) {
  try {
    world = sim::configure_world({opts.backend, opts.front.spec, opts.world, opts.behaviors},
                                 so.interface_options);
  } catch (const sim::RunSetupError& e) {
    usage_error(e.what());
    return e.kind() == sim::RunSetupError::Kind::Input ? kExitErrors : kExitUsage;
  }
  if (opts.backend == "net") {
    try {
      hardware::configure_net_backend(runtime::global_interfaces(), program, opts.rate_hz,
                                      so.interface_options);
    } catch (const std::invalid_argument& e) {
      return usage_error(e.what()), kExitUsage;
    }
  }
  return -1;
}

// A fault or a signal ends the run with the safe stop taken: said, and its exit status.
int exit_status(const runtime::RunResult& result, int signal) {
  if (const auto& fault = result.fault) {
    std::cerr << "mmca run: fault at t=" << format_fixed(fault->t_s) << " s ("
              << runtime::fault_kind_name(fault->kind) << "): " << fault->message
              << "; safe stop taken (arm held, base velocity zero)\n";
    return kExitFault;
  }
  if (signal != 0) {
    std::cerr << "mmca run: stopped by signal " << signal
              << " at t=" << format_fixed(result.t_end_s)
              << " s; safe stop taken (arm held, base velocity zero)\n";
    return exit_status_for_signal(signal);
  }
  return kExitOk;
}

// The session of the engine over the interface (the world's registries when there is a
// world); null with `status` set (said) when binding fails.
std::unique_ptr<runtime::Session> make_session(const std::shared_ptr<const ir::Program>& program,
                                               const runtime::SessionOptions& so,
                                               sim::WorldRegistries* world, int& status) {
  try {
    return world ? std::make_unique<runtime::Session>(program, so, world->interfaces,
                                                      world->primitives)
                 : std::make_unique<runtime::Session>(program, so);
  } catch (const runtime::BindError& e) {
    std::cerr << "mmca run: error: " << e.what() << "\n";
    status = kExitErrors;
  } catch (const std::invalid_argument& e) {
    std::cerr << "mmca run: error: " << e.what() << "\n";
    status = kExitUsage;
  }
  return nullptr;
}

int run(const RunOptions& given) {
  RunOptions opts = given;
  const bool monitoring = opts.monitor && opts.monitor->count() > 0;
  if (monitoring && !opts.realtime) {
    std::cerr << "mmca run: note: --monitor runs against the wall clock (as with --realtime)\n";
    opts.realtime = true;
  }
  const bool json = opts.format == "json";
  FrontendOptions front = opts.front;
  if (json) front.format = OutputFormat::Json;
  if (!spec_readable(front, "run")) return kExitUsage;
  int warnings = 0;
  auto program = load_program(front, "run", json, &warnings);
  if (!program) return kExitErrors;

  runtime::SessionOptions so;
  if (!session_options(opts, so) || !check_names(*program, so)) return kExitUsage;
  RunVerification verification;
  if (!check_verification({opts.backend, opts.certificate, opts.allow_unverified}, *program,
                          verification, so))
    return kExitErrors;
  sim::register_sim(runtime::global_primitives(), runtime::global_interfaces());
  std::unique_ptr<sim::WorldRegistries> world;
  if (const int status = configure_backend(opts, *program, so, world); status >= 0) return status;
  int status = kExitOk;
  const std::unique_ptr<runtime::Session> session = make_session(program, so, world.get(), status);
  if (!session) return status;
  session->on_transition([json](const runtime::TransitionRow& row) {
    if (!json) print_transition(row);
    warn_forced(row);
  });
  std::unique_ptr<report::Monitor> monitor;
  if (monitoring && !(monitor = start_monitor(opts, *session, *program))) return kExitUsage;
  const double duration = opts.duration_s > 0.0
                              ? opts.duration_s
                              : sim::default_duration_s(session->interface(), opts.scenario);
  runtime::RunResult result;
  {
    const SignalWatch watch(session->engine());
    // Said once the safe stop is armed, so a person (or a test) knows when a signal is taken
    // as a stop rather than as an exit.
    if (opts.realtime)
      std::cerr << "mmca run: running against the wall clock for " << format_fixed(duration)
                << " s; SIGINT or SIGTERM takes the safe stop\n";
    result = session->run(duration);
  }
  const int signal = stop_signal();
  if (signal != 0) session->interface().safe_stop(result.t_end_s, "stopped by a signal");
  if (monitor) {  // the viewers get the final state, then the server stops
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    monitor->stop();
  }

  const sim::Deviation dev = sim::end_effector_deviation(session->trace());
  std::vector<std::string> written;
  try {
    written = write_outputs(opts, *session, dev, verification);
  } catch (const std::exception& e) {
    std::cerr << "mmca run: error: " << e.what() << "\n";
    return kExitUsage;
  }
  const RunFacts facts{opts.front.spec, opts.backend, opts.realtime,
                       opts.invariant_monitors || opts.backend != "sim", opts.scenario};
  const RunSummary summary{
      facts,       *session,
      result,      signal != 0 ? "signal" : runtime::stop_reason_name(result.reason),
      dev,         duration,
      warnings,    written,
      verification};
  json ? print_json_summary(summary) : print_text_summary(summary);
  return exit_status(result, signal);
}

// The scripted base disturbance and how Stay keeps the end-effector.
void add_scenario_options(CLI::App& app, RunOptions& opts) {
  app.add_option("--scenario", opts.scenario.scenario,
                 "scripted base disturbance: none, translate, rotate")
      ->check(CLI::IsMember({"none", "translate", "rotate"}));
  app.add_option("--speed", opts.scenario.speed,
                 "base speed of the scenario: m/s for translate (default 0.2), rad/s for "
                 "rotate (0.4)")
      ->check(in_range({1e-6, 10.0, "m/s or rad/s"}))
      ->type_name("V");
  app.add_option("--odometry-delay", opts.scenario.odometry_delay_s,
                 "odometry latency, s (default 0.1)")
      ->check(in_range({0.0, 60.0, "s"}))
      ->type_name("S");
  app.add_option("--odometry-rate", opts.scenario.odometry_rate_hz,
                 "odometry rate, Hz (default 10)")
      ->check(in_range({0.01, ir::kMaxRateHz, "Hz"}))
      ->type_name("HZ");
  app.add_option("--estimator", opts.scenario.estimator,
                 "base pose estimator of Stay: none, predict, kalman")
      ->check(CLI::IsMember({"none", "predict", "kalman"}));
  app.add_option("--compensation", opts.scenario.compensation,
                 "how Stay and the door primitives keep the end-effector while the base moves: "
                 "ik (closed-form IK, default) or null_space (eq. (1): Jbar and the projector)")
      ->check(CLI::IsMember({"ik", "null_space"}));
}

// The trace, the plots, and the world the sim backend runs in.
void add_output_options(CLI::App& app, RunOptions& opts) {
  app.add_option("--trace", opts.trace, "write a CSV row per cycle")
      ->check(non_empty_path())
      ->type_name("FILE");
  app.add_option("--plot", opts.plot,
                 "write SVG plots (nodes.svg, model.svg, base.svg, ee.svg, figure.svg) into DIR")
      ->check(non_empty_path())
      ->type_name("DIR");
  app.add_option("--behaviors", opts.behaviors,
                 "the base arbiter's JSON file (arbiter, gains, priorities, enabled behaviors); "
                 "replaces the world's \"base\" object")
      ->type_name("FILE");
  app.add_option("--world", opts.world,
                 "a JSON world file (the door world; default: world.json beside the spec), or "
                 "none")
      ->type_name("FILE|none");
}

// The live view and the wall clock.
void add_live_options(CLI::App& app, RunOptions& opts) {
  opts.monitor =
      app.add_option("--monitor", opts.monitor_address,
                     "serve the live view (read-only) on [HOST:]PORT, default 127.0.0.1 and a free "
                     "port (printed); implies --realtime")
          ->expected(0, 1)
          ->type_name("[HOST:PORT]");
  app.add_option("--monitor-wait", opts.monitor_wait_s,
                 "with --monitor: wait up to S seconds for a first viewer before starting")
      ->check(in_range({0.0, 600.0, "s"}))
      ->type_name("S");
  app.add_flag("--realtime", opts.realtime,
               "run against the wall clock (absolute-deadline sleeps, SCHED_FIFO when permitted)");
}

// Initial values, injected events, backend options and the model primitives' steps.
void add_model_options(CLI::App& app, RunOptions& opts) {
  app.add_option("--init", opts.init, "initial value of a model variable, SI (repeatable)")
      ->type_name("VAR=VALUE");
  app.add_option("--event", opts.events, "inject a sensor-driven event at a time (repeatable)")
      ->type_name("EVENT@S");
  app.add_option("--sim", opts.sim,
                 "an interface option of the backend (repeatable; see docs/runtime.md)")
      ->type_name("KEY=VALUE");
  app.add_option("--substeps", opts.substeps, "RK4 steps per cycle of model primitives (default 4)")
      ->check(in_range({1, 1000, "", false, true}));
}

// A non-sim backend: the net endpoint and keys, the certificate, the invariant monitors.
void add_backend_options(CLI::App& app, RunOptions& opts) {
  app.add_option("--connect", opts.connect,
                 "backend net: the hw-server's endpoint (default tcp://127.0.0.1:7700)")
      ->type_name("ENDPOINT");
  app.add_option("--keys", opts.keys, "backend net: key directory (mmca keygen)")->type_name("DIR");
  app.add_option("--certificate", opts.certificate,
                 "the program's certificate (mmca verify --certificate); required on every "
                 "backend but sim")
      ->type_name("FILE");
  app.add_flag("--allow-unverified", opts.allow_unverified,
               "run without a certificate on a non-sim backend (printed and recorded)");
  app.add_flag("--invariant-monitors", opts.invariant_monitors,
               "check the node invariants every cycle on backend sim too (always on otherwise)");
}

CommandAction setup(CLI::App& app) {
  auto opts = std::make_shared<RunOptions>();
  add_frontend_options(app, opts->front, false);
  app.add_option("--format", opts->format, "output: text (default) or json")
      ->check(CLI::IsMember({"text", "json"}))
      ->type_name("text|json");
  app.add_option("--backend", opts->backend, "interface backend (default sim)")->type_name("NAME");
  app.add_option("--rate", opts->rate_hz,
                 "control rate in Hz (default: the spec's fastest channel)")
      ->check(in_range({ir::kMinRateHz, ir::kMaxRateHz, "Hz"}))
      ->type_name("HZ");
  app.add_option(
         "--duration", opts->duration_s,
         "engine time to run, s (default: the scenario plus 0.5 s, else 120 s or until End)")
      ->check(in_range({0.0, 1e6, "s", true}))
      ->type_name("S");
  add_scenario_options(app, *opts);
  add_output_options(app, *opts);
  add_live_options(app, *opts);
  add_model_options(app, *opts);
  add_backend_options(app, *opts);
  app.footer(
      "Exit status: 0 the run ended (End or duration), 1 errors in the spec or binding, 2 "
      "usage "
      "or I/O error, 3 a runtime fault (safe stop taken).");
  return [opts] { return run(*opts); };
}

const bool registered = register_command(
    {"run", "Run a spec on the runtime engine against the simulated (or a real) interface", setup});

}  // namespace
}  // namespace mmca::tools
