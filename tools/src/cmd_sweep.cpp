// mmca sweep SPEC: a stability sweep — one continuous-time simulation per point of a box of
// initial values and node parameters (from --axis, else the spec's SWEEP lines and INIT ranges),
// each run classified; the summary counts the classes, finds the boundary between them and the
// worst case of every SAFE property. Threads (--jobs) and MPI ranks (under mpirun) share the
// runs; the output is byte-identical whatever their numbers.
//
// Exit status: 0 the sweep ran, 1 errors in the spec, 2 usage or I/O errors.
#include <sched.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/ir/output_file.hpp"
#include "mmca/runtime/registry.hpp"
#include "mmca/sim/register.hpp"
#include "mmca/simulation/mpi.hpp"
#include "mmca/simulation/report.hpp"
#include "mmca/simulation/setup.hpp"
#include "mmca/simulation/svg.hpp"
#include "mmca/simulation/sweep.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"
#include "mmca/tools/option_checks.hpp"
#include "mmca/tools/robot_sweep.hpp"
#include "sweep_ranks.hpp"

namespace mmca::tools {
namespace {

struct SweepCliOptions {
  FrontendOptions front;
  std::string format = "text";
  std::vector<std::string> axes, metrics;
  int samples = 64;
  std::string method = "grid";
  std::uint64_t seed = 1;
  int jobs = 1;
  int init_steps = 5;
  std::string output, plot;
  double horizon = 0.0, rtol = simulation::Options{}.rtol, atol = simulation::Options{}.atol;
  double rate = -1.0;  // < 0: the interface's rate
  std::string integrator = "auto";
  int zeno_jumps = 100;
  double zeno_window = 1e-3;
  bool quiet = false;
  std::string scenario = "translate";  // robot sweeps
  std::string rank_times;              // --rank-times PREFIX
};

const std::vector<std::string> kColors = {"#2ca02c", "#98df8a", "#ff7f0e", "#ffbb78",
                                          "#d62728", "#9467bd", "#8c564b", "#7f7f7f"};

// Progress on stderr: a bar redrawn in place on a terminal, a line per 10 % otherwise.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled), tty_(isatty(2) != 0) {}
  void operator()(std::size_t done, std::size_t total) {
    if (!enabled_ || total == 0) return;
    const auto now = std::chrono::steady_clock::now();
    const double el = std::chrono::duration<double>(now - start_).count();
    const int decile = static_cast<int>(10 * done / total);
    if (tty_ ? (done < total && el - last_ < 0.2) : (decile == last_decile_ && done < total))
      return;
    last_ = el;
    last_decile_ = decile;
    const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    const int width = 30, fill = static_cast<int>(width * done / total);
    std::fprintf(stderr, "%ssweep [%s%s] %zu/%zu runs, %.1f runs/s, ETA %.1f s%s", tty_ ? "\r" : "",
                 std::string(static_cast<std::size_t>(fill), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - fill), '.').c_str(), done, total,
                 rate, eta, tty_ && done < total ? "" : "\n");
  }

 private:
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_ = -1.0;
  int last_decile_ = -1;
};

std::string map_svg(const std::string& spec, const std::vector<simulation::Axis>& axes,
                    const nlohmann::json& runs, const nlohmann::json& summary) {
  simulation::svg::Map m;
  m.title = std::filesystem::path(spec).filename().string() + ": stability map (" +
            std::to_string(runs.size()) + " runs)";
  for (const auto& a : axes) m.axes.push_back(a.name);
  std::vector<std::string> classes(std::begin(simulation::kClasses),
                                   std::end(simulation::kClasses));
  m.class_names = classes;
  m.class_colors = kColors;
  for (const auto& r : runs) {
    simulation::svg::Point p;
    for (const auto& a : axes) p.coords.push_back(r["point"][a.name].get<double>());
    const auto cls = r["class"].get<std::string>();
    p.cls = static_cast<int>(std::find(classes.begin(), classes.end(), cls) - classes.begin());
    p.label =
        "#" + std::to_string(r["index"].get<std::size_t>()) + " " + r["point"].dump() + ": " + cls;
    m.points.push_back(std::move(p));
  }
  if (!summary["safe"].empty() && summary["safe"][0].contains("index"))
    m.worst = summary["safe"][0]["index"].get<int>();
  return simulation::svg::stability_map(m);
}

void print_text(const nlohmann::json& doc) {
  const auto& s = doc["summary"];
  std::cout << "sweep: " << s["runs"] << " runs (" << doc["sampling"].get<std::string>()
            << ") over";
  for (const auto& a : doc["axes"]) std::cout << " " << a["name"].get<std::string>();
  std::cout << "\nclasses:";
  for (const auto& [k, v] : s["classes"].items())
    if (v.get<int>() > 0) std::cout << " " << k << "=" << v;
  std::cout << "\n";
  // The most frequent paths through the automaton (which nodes the sweep exercised).
  std::vector<std::pair<int, std::string>> paths;
  if (s.contains("paths"))
    for (const auto& [path, n] : s["paths"].items()) paths.emplace_back(n.get<int>(), path);
  std::sort(paths.begin(), paths.end(), [](const auto& a, const auto& b) { return a > b; });
  constexpr std::size_t kShownPaths = 5;
  for (std::size_t k = 0; k < std::min(paths.size(), kShownPaths); ++k)
    std::cout << "path: " << paths[k].first << " runs " << paths[k].second << "\n";
  if (paths.size() > kShownPaths)
    std::cout << "path: ... and " << paths.size() - kShownPaths << " other paths\n";
  if (!s["boundary"].empty())
    std::cout << "boundary: " << s["boundary"].size() << " neighbouring pairs of different "
              << "classes, e.g. " << s["boundary"][0]["classes"].dump() << " near "
              << s["boundary"][0]["midpoint"].dump() << "\n";
  for (const auto& w : s["safe"])
    std::cout << "SAFE " << w["label"].get<std::string>() << ": " << w["violating_runs"]
              << " violating runs; worst margin " << w.value("worst_margin", nlohmann::json())
              << " at " << w.value("point", nlohmann::json()).dump() << "\n";
  for (const auto& r : s["reach"])
    std::cout << "REACH " << r["node"].get<std::string>() << " WITHIN " << r["within"] << ": "
              << r["reached_runs"] << " reached, " << r["missed_runs"] << " missed\n";
}

// Writes -o FILE and DIR/<svg_name> (with --plot, when there is a picture; an XML prolog added
// to a bare <svg>), then prints the document (json) or its text form. Exit 0, or 2 on an I/O
// error (nothing half-written).
int finish(const SweepCliOptions& o, const nlohmann::json& doc, const std::string& svg_name,
           const std::string& svg, void (*print)(const nlohmann::json&),
           const std::vector<std::string>* texts = nullptr) {
  // Serialized once, on the sweep's --jobs threads (the largest piece of its serial tail).
  std::string text;
  if (!o.output.empty() || o.format == "json") text = simulation::dump_document(doc, o.jobs, texts);
  try {
    if (!o.output.empty()) write_file_atomically(o.output, text + "\n");
    if (!o.plot.empty() && !svg.empty()) {
      std::filesystem::create_directories(o.plot);
      const char* prolog =
          svg.rfind("<svg", 0) == 0 ? "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" : "";
      write_file_atomically((std::filesystem::path(o.plot) / svg_name).string(), prolog + svg);
    }
  } catch (const std::exception& e) {
    std::cerr << "mmca sweep: error: " << e.what() << "\n";
    return kExitUsage;
  }
  if (o.format == "json")
    std::cout << text << "\n";
  else
    print(doc);
  return kExitOk;
}

void print_robot_text(const nlohmann::json& doc) {
  const auto& s = doc["summary"];
  auto mm = [](const nlohmann::json& v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f mm", v.get<double>());
    return std::string(b);
  };
  std::cout << "sweep: " << s["runs"] << " robot runs (scenario "
            << doc["scenario"].get<std::string>() << ") over";
  for (const auto& a : doc["axes"]) std::cout << " " << a["name"].get<std::string>();
  std::cout << "\n";
  if (!s["worst"].is_null())
    std::cout << "worst peak end-effector deviation: " << mm(s["worst"]["peak_deviation_mm"])
              << " at " << s["worst"]["point"].dump() << "\n";
  for (const auto& [axis, levels] : s["levels"].items())
    for (const auto& [level, v] : levels.items())
      std::cout << axis << " = " << level << ": worst peak " << mm(v["worst_peak_mm"])
                << ", mean peak " << mm(v["mean_peak_mm"]) << "\n";
}

// A rank that may run on fewer CPUs than its --jobs threads (mpirun binds each rank to one core
// by default when it starts at most 2) runs them in turn on those: said by rank 0, on stderr.
void warn_if_bound(const simulation::mpi::World& world, int jobs) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (!world.active || sched_getaffinity(0, sizeof set, &set) != 0) return;
  const int cpus = CPU_COUNT(&set);
  if (cpus >= jobs) return;
  std::cerr << "mmca sweep: warning: --jobs " << jobs << " but this rank may run on " << cpus
            << " CPU" << (cpus == 1 ? "" : "s") << " (mpirun's binding): start it with "
            << "mpirun --bind-to none, or --map-by slot:PE=" << jobs << "\n";
}

// A model sweep over MPI ranks: rank r runs the points i ≡ r (mod ranks). Rank 0 keeps its own
// records as JSON; every other rank sends its records compact (simulation::encode_run: the text
// of each, made by the worker that ran it, and the fields the summary and the map read), so rank 0
// parses no JSON and serializes only its own share. Returns, on rank 0, the records in index
// order (another rank's: their summary fields only) with `texts` (non-empty for those); on the
// other ranks an empty array.
nlohmann::json gather_compact(RankGuard& guard, ShareTimes& times,
                              const simulation::mpi::World& world,
                              const std::vector<simulation::Axis>& axes,
                              const simulation::SweepRunner& runner,
                              const std::vector<std::vector<double>>& points,
                              std::vector<std::string>& texts) {
  const std::size_t share =
      (points.size() + static_cast<std::size_t>(world.size - world.rank) - 1) /
      static_cast<std::size_t>(world.size);
  times.start();
  if (world.rank != 0) {
    std::string mine = runner.run_encoded(points, world.rank, world.size);
    times.share_done(share);
    guard.gather(
        [&] { return simulation::mpi::gather_bytes(world, std::move(mine), guard.notice()); });
    times.gathered();
    return nlohmann::json::array();
  }
  nlohmann::json own = runner.run(points, 0, world.size);
  times.share_done(share);
  guard.note_cut(own);
  const auto bytes = guard.gather(
      [&] { return simulation::mpi::gather_bytes(world, std::string(), guard.notice()); });
  times.gathered();
  std::vector<std::vector<simulation::DecodedRun>> other(bytes.size());
  for (std::size_t r = 1; r < bytes.size(); ++r) simulation::decode_runs(axes, bytes[r], other[r]);
  // Point i is rank (i mod ranks)'s (i div ranks)-th record: the ranks' lists interleave.
  nlohmann::json runs = nlohmann::json::array();
  texts.assign(points.size(), std::string());
  const std::size_t ranks = bytes.size();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t r = i % ranks, k = i / ranks;
    if (r == 0) {
      runs.push_back(std::move(own.at(k)));
    } else {
      auto& d = other[r].at(k);
      runs.push_back(std::move(d.fields));
      texts[i] = std::move(d.text);
    }
  }
  return runs;
}

// A sweep of `mmca run` on the simulated robot (every --axis is run.*): robot_sweep.hpp.
int run_robot(const SweepCliOptions& o, const simulation::mpi::World& world, RankGuard& guard,
              ShareTimes& times, std::shared_ptr<const ir::Program> program) {
  const bool root = world.rank == 0;
  std::vector<RobotAxis> axes;
  try {
    for (const auto& a : o.axes) {
      if (!is_robot_axis(a))
        throw std::invalid_argument("--axis " + a + ": robot axes (run.*) and model axes " +
                                    "cannot be mixed in one sweep");
      axes.push_back(parse_robot_axis(a));
      if (axes.back().name == "run.speed" && o.scenario == "rotate") axes.back().unit = "rad/s";
    }
  } catch (const std::exception& e) {
    std::cerr << "mmca sweep: error: " << e.what() << "\n";
    return guard.stop(kExitUsage);
  }
  sim::register_sim(runtime::global_primitives(), runtime::global_interfaces());
  RobotSweepOptions ro;
  ro.spec = o.front.spec;
  ro.scenario = o.scenario;
  ro.duration_s = o.horizon;
  ro.jobs = o.jobs;
  Progress progress(!o.quiet && root);
  ro.progress = [&progress, n = world.size](std::size_t done, std::size_t mine) {
    progress(done * static_cast<std::size_t>(n), mine * static_cast<std::size_t>(n));
  };
  if (guard.multi()) ro.stop = [&guard] { return guard.heard(); };
  nlohmann::json runs;
  try {
    times.start();
    auto mine = run_robot_sweep(std::move(program), axes, ro, world.rank, world.size);
    times.share_done(mine.size());
    guard.note_cut(mine);
    runs = guard.gather([&] {
      return simulation::mpi::gather_runs(world, std::move(mine), kExitErrors, guard.notice());
    });
    times.gathered();
  } catch (const RankGuard::Stop& stop) {
    return stop.status;
  } catch (const std::exception& e) {
    std::cerr << "mmca sweep: error: " << e.what() << "\n";
    return guard.stop(kExitErrors);
  }
  if (!root) return times.write_after(o.rank_times, world, kExitOk);
  nlohmann::json ax = nlohmann::json::array();
  for (const auto& a : axes)
    ax.push_back(a.categorical()
                     ? nlohmann::json{{"name", a.name}, {"kind", "levels"}, {"levels", a.levels}}
                     : nlohmann::json{{"name", a.name}, {"kind", "run"}, {"values", a.values}});
  nlohmann::json doc = {{"command", "sweep"},     {"kind", "robot"}, {"file", o.front.spec},
                        {"scenario", o.scenario}, {"axes", ax},      {"runs", runs}};
  doc["summary"] = robot_summary(axes, runs);
  const std::string svg =
      o.plot.empty() ? std::string()
                     : robot_map_svg(std::filesystem::path(o.front.spec).filename().string() +
                                         ": peak end-effector deviation, scenario " + o.scenario,
                                     axes, runs);
  return times.write_after(o.rank_times, world,
                           finish(o, doc, "deviation.svg", svg, print_robot_text));
}

// The sweep after the guard is up: every early return goes through guard.stop (run()).
int run_spec(const SweepCliOptions& o, const simulation::mpi::World& world, RankGuard& guard) {
  ShareTimes times;
  const bool root = world.rank == 0;
  if (!spec_readable(o.front, "sweep")) return guard.stop(kExitUsage);
  auto compiled = compile_spec(o.front);
  if (!compiled.program) {
    // JSON diagnostics go to stdout: rank 0's alone
    if (root) print_diagnostics(o.front, "sweep", compiled.diagnostics, compiled.sources);
    return guard.stop(kExitErrors);
  }
  if (std::any_of(o.axes.begin(), o.axes.end(), is_robot_axis))
    return run_robot(o, world, guard, times,
                     std::make_shared<const ir::Program>(std::move(*compiled.program)));
  const ir::Program& p = *compiled.program;
  std::vector<simulation::Axis> axes;
  std::vector<std::vector<double>> points;
  simulation::Sampling sampling = o.method == "lhs"     ? simulation::Sampling::Lhs
                                  : o.method == "sobol" ? simulation::Sampling::Sobol
                                                        : simulation::Sampling::Grid;
  simulation::SweepOptions so;
  try {
    for (const auto& a : o.axes) axes.push_back(simulation::parse_axis(p, a));
    if (o.axes.empty()) axes = simulation::spec_axes(p, o.init_steps);
    if (axes.empty())
      throw std::invalid_argument("nothing to sweep: give --axis, or SWEEP lines / INIT ranges");
    points = simulation::sample(axes, sampling, o.samples, o.seed);
    so.sim.method = *simulation::parse_method(o.integrator);
    so.sim.rtol = o.rtol;
    so.sim.atol = o.atol;
    if (o.horizon > 0) so.sim.horizon_s = o.horizon;
    so.sim.zeno_jumps = o.zeno_jumps;
    so.sim.zeno_window_s = o.zeno_window;
    so.sim.cycle_s = simulation::cycle_for_rate(p, o.rate);
    so.metrics = o.metrics;
    so.jobs = o.jobs;
  } catch (const std::exception& e) {
    std::cerr << "mmca sweep: error: " << e.what() << "\n";
    return guard.stop(kExitUsage);
  }
  Progress progress(!o.quiet && root);
  // Rank 0 reports its own share, scaled to the whole sweep; without a progress line no
  // callback at all (parallel_for then takes no lock per run).
  if (!o.quiet && root)
    so.progress = [&progress, n = points.size()](std::size_t done, std::size_t mine) {
      progress(done * n / std::max<std::size_t>(1, mine), n);
    };
  if (guard.multi()) so.stop = [&guard] { return guard.heard(); };
  nlohmann::json runs;
  std::vector<std::string> texts;  // under MPI: the other ranks' records as text, by index
  try {
    simulation::SweepRunner runner(o.front.spec, o.front.compiler_options(), p, axes, so);
    if (guard.multi()) {
      runs = gather_compact(guard, times, world, axes, runner, points, texts);
    } else {
      times.start();
      runs = runner.run(points);
      times.share_done(runs.size());
      times.gathered();
    }
  } catch (const RankGuard::Stop& stop) {
    return stop.status;
  } catch (const std::exception& e) {
    std::cerr << "mmca sweep: error: " << e.what() << "\n";
    return guard.stop(kExitUsage);
  }
  if (!root) return times.write_after(o.rank_times, world, kExitOk);
  const nlohmann::json doc = simulation::sweep_document(p, o.front.spec, axes, sampling,
                                                        points.size(), o.seed, so, std::move(runs));
  const std::string svg =
      o.plot.empty() ? std::string() : map_svg(o.front.spec, axes, doc["runs"], doc["summary"]);
  return times.write_after(
      o.rank_times, world,
      finish(o, doc, "stability.svg", svg, print_text, texts.empty() ? nullptr : &texts));
}

int run(const SweepCliOptions& o) {
  const simulation::mpi::World world = simulation::mpi::world();
  if (world.rank == 0) warn_if_bound(world, o.jobs);  // before the capture: at the start
  RankGuard guard(world);
  // Whatever throws after the guard (a corrupt .ir.json in compile_spec, bad_alloc, an output
  // that cannot be written) ends as the driver would end it — the message, exit 2 for an
  // output error, else 1 — but through guard.stop, so before the gather the rank still brings
  // its failed share to it (no rank waits in a collective the others never enter).
  try {
    return run_spec(o, world, guard);
  } catch (const RankGuard::Stop& stop) {
    return stop.status;
  } catch (const ir::OutputError& e) {
    std::cerr << "mmca sweep: error: " << e.what() << "\n";
    return guard.stop(kExitUsage);
  } catch (const std::exception& e) {
    std::cerr << "mmca sweep: error: " << e.what() << "\n";
    return guard.stop(kExitErrors);
  }
}

CommandAction setup(CLI::App& app) {
  auto o = std::make_shared<SweepCliOptions>();
  add_frontend_options(app, o->front, false);
  app.add_option("--format", o->format, "output: text (default) or json (the whole document)")
      ->check(CLI::IsMember({"text", "json"}));
  app.add_option("--axis", o->axes,
                 "a sweep axis (repeatable; default: SWEEP lines, INIT ranges); run.* axes sweep "
                 "the closed-loop robot run (run.speed, run.odometry_delay, run.odometry_rate "
                 "as lo:hi:n; run.estimator, run.scenario as comma-separated levels)")
      ->type_name("VAR=lo:hi:n|NODE.PARAM=lo:hi:n|run.NAME=lo:hi:n|run.NAME=a,b");
  app.add_option("--method", o->method, "sampling: grid (default), lhs or sobol")
      ->check(CLI::IsMember({"grid", "lhs", "sobol"}));
  app.add_option("--samples", o->samples, "points for lhs and sobol (default 64)")
      ->check(in_range({1, 1e7, "", false, true}));
  app.add_option("--seed", o->seed, "seed of the lhs sampler (default 1)")
      ->check(in_range({0, 9007199254740992.0, "", false, true}));
  app.add_option("--jobs,-j", o->jobs, "worker threads (default 1)")
      ->check(in_range({1, 1024, "", false, true}));
  app.add_option("--init-steps", o->init_steps, "grid points of an INIT range axis (default 5)")
      ->check(in_range({1, 100000, "", false, true}));
  app.add_option("--metric", o->metrics, "extra per-run metric (repeatable)")
      ->type_name("max:VAR|min:VAR|final:VAR");
  app.add_option("-o,--output", o->output, "write the JSON document (runs + summary)")
      ->check(non_empty_path())
      ->type_name("FILE");
  app.add_option("--plot", o->plot, "write DIR/stability.svg")
      ->type_name("DIR")
      ->check(non_empty_path());
  app.add_option("--horizon", o->horizon,
                 "simulated time per run, s (default: VERIFY HORIZON; robot sweeps: the scripted "
                 "motion plus 0.5 s)")
      ->check(in_range({0.0, 1e6, "s", true}));
  app.add_option("--rate", o->rate,
                 "control rate of model runs, Hz (default: the interface's fastest channel, as the "
                 "runtime; 0: continuous time)")
      ->check(in_range({0.0, 1e5, "Hz"}))
      ->type_name("HZ");
  add_tolerance_options(app, o->rtol, o->atol);
  app.add_option("--integrator", o->integrator, "auto (default), bdf, rodas, ros4, adams or dopri5")
      ->check(CLI::IsMember({"bdf", "adams", "dopri5", "auto", "rodas", "ros4"}));
  app.add_option("--zeno-jumps", o->zeno_jumps, "Zeno guard: jumps (default 100)")
      ->check(in_range({1, 1e8, "", false, true}));
  app.add_option("--zeno-window", o->zeno_window, "Zeno guard: window, s (default 1e-3)")
      ->check(in_range({0.0, 1e6, "s"}));
  app.add_flag("--quiet,-q", o->quiet, "no progress bar on stderr");
  app.add_option("--scenario", o->scenario,
                 "robot sweeps (run.* axes): the base motion, translate (default) or rotate")
      ->check(CLI::IsMember({"translate", "rotate"}));
  app.add_option("--rank-times", o->rank_times,
                 "write PREFIX.<rank>: the runs of this rank's share, its CPU and wall seconds "
                 "(the load balance of a sweep under mpirun)")
      ->check(non_empty_path())
      ->type_name("PREFIX");
  app.footer(
      "Under mpirun the runs are distributed over the ranks and gathered on rank 0, which alone "
      "writes. Exit status: 0 the sweep ran, 1 errors in the spec, 2 usage or I/O error.");
  return [o] { return run(*o); };
}

const bool registered = register_command(
    {"sweep", "Stability sweep: simulate a box of initial values and parameters, classify runs",
     setup});

}  // namespace
}  // namespace mmca::tools
