// bench_sweep [REPEATS] [--no-sweeps | --sim-only [MODEL[:METHOD]]]: one table, one run.
//  1. Per simulation: mmca's Simulator (one Simulator reused as a sweep does) against
//     scipy.integrate.solve_ivp with terminal events (bench/sweep/scipy_models.py: the same
//     models, tolerances rtol 1e-8, atol 1e-10), like with like (dopri5 against RK45, bdf and
//     rodas against BDF and Radau, auto against LSODA), with the difference of the final states
//     and the work of one run on both sides (steps, right-hand sides, Jacobians, LUs).
//  2. Rodas4 against CVODE's BDF on stiff chains of growing size (Options::auto_rodas_max_vars).
//  3. Sweep throughput (runs/s) of `mmca sweep` over --jobs 1, 2 and mpirun -np 1, 2, with the
//     outputs compared byte for byte: a model sweep over two parameters (compiled once; long
//     enough to amortize mpirun's launch), its fixed cost, and a robot sweep (Stay runs).
#include <sys/resource.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/compiler/compiler.hpp"
#include "mmca/simulation/simulator.hpp"

using namespace mmca;
using Clock = std::chrono::steady_clock;

namespace {
constexpr double kRtol = 1e-8, kAtol = 1e-10;

struct Model {
  const char* name;
  const char* spec;
  std::vector<std::pair<std::string, double>> init;
};

// One row: an mmca method against its peer in solve_ivp: the explicit Dormand-Prince pair
// against RK45 (the same pair), BDF against BDF and Radau (implicit), auto against LSODA (both
// switch to BDF when they detect stiffness).
struct Row {
  int model;
  simulation::Method method;
  const char* scipy;
};

std::string run_capture(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  pclose(p);
  return out;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// The door's run as the structure check compares it: the events [from, event, to] (to null when
// ignored or a fault stop) and the result.
nlohmann::json structure_of(const ir::Program& p, const simulation::Result& r) {
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : r.events) {
    const auto& from = p.nodes[static_cast<std::size_t>(e.from)];
    events.push_back(
        {from.name, e.event >= 0 ? from.events[static_cast<std::size_t>(e.event)].name : "",
         e.ignored || e.fault ? nlohmann::json(nullptr) : nlohmann::json(p.node_name(e.to))});
  }
  return {{"events", events}, {"result", simulation::outcome_name(r.outcome)}};
}

// CPU seconds (user + system) of the children that have ended so far.
double children_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  auto sec = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return sec(u.ru_utime) + sec(u.ru_stime);
}

// Wall-clock and CPU seconds of a command. The CPU time tells what the wall clock cannot on a
// loaded machine: with J threads and no parallel overhead it stays that of one thread.
std::pair<double, double> seconds_of(const std::string& cmd) {
  const auto t0 = Clock::now();
  const double c0 = children_cpu_s();
  if (std::system(cmd.c_str()) != 0) return {std::nan(""), std::nan("")};
  return {std::chrono::duration<double>(Clock::now() - t0).count(), children_cpu_s() - c0};
}

// CPU seconds of this process: on a loaded machine it counts only the time it ran.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// A stiff chain of n cells, x_i' = K·(x_{i−1} − 2x_i + x_{i+1}) (x_0 = x_{n+1} = 0, K = 1e4/s)
// from x_1 = 1 over 10 s: eigenvalues from ≈ −Kπ²/(n+1)² to ≈ −4K, a tridiagonal Jacobian.
std::string chain_spec(int n) {
  std::string s =
      "INTERFACE Sim\n  CHANNEL s[1] : m RATE 100 Hz;\nEND\nINTERFACE = Sim;\nINITNODE = "
      "Diffuse;\nPRIMITIVE Chain\n  PARAM K : 1/s = 10000;\n";
  auto x = [](int i) { return "x" + std::to_string(i); };
  for (int i = 1; i <= n; ++i) s += "  VAR " + x(i) + " : 1;\n";
  for (int i = 1; i <= n; ++i) {
    std::string rhs = "-2 * " + x(i);
    if (i > 1) rhs += " + " + x(i - 1);
    if (i < n) rhs += " + " + x(i + 1);
    s += "  FLOW " + x(i) + "' = K * (" + rhs + ");\n";
  }
  s += "  EVENT Never WHEN x1 >= 2;\nEND\nBEGIN\n  NAME = Diffuse;\n  TYPE = Chain;\nEND\n"
       "VERIFY\n  INIT x1 = 1;\n  HORIZON = 10 s;\nEND\n";
  return s;
}

// CPU microseconds per run of one Simulator (the first run excluded), and its last result.
std::pair<double, simulation::Result> cpu_us_per_run(const ir::Program& p,
                                                     const simulation::Options& o,
                                                     const std::vector<double>& x0, int repeats) {
  simulation::Simulator sim(p, o);
  simulation::Result r = sim.run(x0);
  const double c0 = process_cpu_s();
  for (int i = 0; i < repeats; ++i) r = sim.run(x0);
  return {(process_cpu_s() - c0) * 1e6 / repeats, r};
}

// Rodas4 (and ros4) against CVODE's BDF on stiff chains of growing size: the numbers behind
// Options::auto_rodas_max_vars (Rodas4 factors its matrix on every step, BDF rarely).
void dimension_table(int repeats) {
  std::printf("\nstiff chain of n cells (rtol %g atol %g): rodas against bdf, CPU us per run\n",
              kRtol, kAtol);
  std::printf("%5s %10s %10s %8s %7s %7s %10s %9s %7s\n", "n", "rodas_cpu", "bdf_cpu", "bdf/rodas",
              "r_steps", "b_steps", "max|dx|", "ros4_cpu", "4_steps");
  for (const int n : {2, 4, 8, 16, 32, 64}) {
    auto c = compiler::compile_source("chain.mmca", chain_spec(n));
    if (!c.program) {
      std::fprintf(stderr, "bench_sweep: the chain of %d does not compile\n", n);
      return;
    }
    const ir::Program& p = *c.program;
    const auto x0 = simulation::initial_state(p);
    simulation::Options o;
    o.rtol = kRtol;
    o.atol = kAtol;
    o.method = simulation::Method::Rodas;
    const int reps = std::max(3, repeats * 4 / (n + 4));
    const auto [ur, rr] = cpu_us_per_run(p, o, x0, reps);
    o.method = simulation::Method::Bdf;
    const auto [ub, rb] = cpu_us_per_run(p, o, x0, reps);
    o.method = simulation::Method::Ros4;
    const auto [u4, r4] = cpu_us_per_run(p, o, x0, reps);
    double dx = 0.0;
    for (std::size_t k = 0; k < rr.x.size(); ++k) dx = std::max(dx, std::abs(rr.x[k] - rb.x[k]));
    std::printf("%5d %10.1f %10.1f %7.2fx %7ld %7ld %10.2e %9.1f %7ld\n", n, ur, ub, ub / ur,
                rr.stats.steps, rb.stats.steps, dx, u4, r4.stats.steps);
  }
}

double load_average() {
  double l[1] = {0.0};
  return getloadavg(l, 1) == 1 ? l[0] : std::nan("");
}

// Whether two files hold the same bytes (a sweep's output over --jobs and ranks).
bool same_bytes(const std::string& a, const std::string& b) {
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  if (!fa || !fb) return false;
  return std::string(std::istreambuf_iterator<char>(fa), {}) ==
         std::string(std::istreambuf_iterator<char>(fb), {});
}

// Sweep throughput over --jobs 1, 2 and mpirun -np 1, 2, each output compared byte for byte with
// the --jobs 1 one: the oscillator over a 250 x 240 grid of its two parameters (60000 runs,
// compiled once, the values rebound on the IR per run: ~20 s of work, so that the launch of
// mpirun is amortized), the same sweep with 2 runs (the fixed cost: process start, MPI launch,
// compile), and a robot sweep of 4 closed-loop Stay runs.
void sweep_table(const std::string& src) {
  const std::string exe = std::string(MMCA_EXE) + " sweep " + src;
  const std::string osc = exe +
                          "/examples/simulation/oscillator.mmca --axis Swing.C=-0.3:1:250 "
                          "--axis Swing.K=0.5:4:240 -q";
  const std::string tiny = exe +
                           "/examples/simulation/oscillator.mmca --axis Swing.C=-0.3:1:2 "
                           "--axis Swing.K=0.5:4:1 -q";
  const std::string robot = exe +
                            "/examples/stay/stay.mmca --axis run.odometry_delay=0:0.3:2 "
                            "--axis run.estimator=none,kalman -q";
  const char* mpi_env =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -np ";
  const bool mpi = std::system("command -v mpirun >/dev/null 2>&1") == 0;
  char dir_template[] = "/tmp/bench_sweep_XXXXXX";
  const char* dir = mkdtemp(dir_template);
  if (dir == nullptr) return;
  std::printf(
      "\nsweep throughput (wall clock of the whole command, process start included; cpu = "
      "user + system of all its threads and ranks; same = the output's bytes equal --jobs 1's; "
      "load average %.2f before)\n",
      load_average());
  std::printf("%-44s %-16s %9s %9s %8s %9s %5s\n", "sweep", "configuration", "seconds", "runs/s",
              "scaling", "cpu_s", "same");
  int k = 0;
  for (const auto& [name, cmd, runs] :
       {std::tuple{"oscillator.mmca, 60000 runs (C x K)", osc, 60000.0},
        std::tuple{"oscillator.mmca, 2 runs (the fixed cost)", tiny, 2.0},
        std::tuple{"stay.mmca, 4 robot runs (delay x estimator)", robot, 4.0}}) {
    const std::string base_out = std::string(dir) + "/" + std::to_string(k) + "_jobs1.json";
    double base = 0;
    std::vector<std::pair<std::string, std::string>> configs = {
        {"--jobs 1", cmd + " --jobs 1 -o " + base_out},
        {"--jobs 2", cmd + " --jobs 2 -o " + std::string(dir) + "/" + std::to_string(k) + "_j2"}};
    for (int n : mpi ? std::vector<int>{1, 2} : std::vector<int>{})
      configs.emplace_back("mpirun -np " + std::to_string(n),
                           std::string(mpi_env) + std::to_string(n) + " " + cmd + " -o " + dir +
                               "/" + std::to_string(k) + "_np" + std::to_string(n));
    for (const auto& [label, c] : configs) {
      const auto [sec, cpu] = seconds_of(c + " > /dev/null");
      if (base == 0) base = sec;
      const std::string out = c.substr(c.rfind(" -o ") + 4);
      std::printf("%-44s %-16s %9.2f %9.1f %7.2fx %9.2f %5s\n", name, label.c_str(), sec,
                  runs / sec, base / sec, cpu, same_bytes(base_out, out) ? "yes" : "NO");
    }
    ++k;
  }
  std::filesystem::remove_all(dir);
}
// The per-simulation table's models and rows.
const std::vector<Model>& models() {
  static const std::vector<Model> m = {
      {"ball", "/examples/simulation/bouncing_ball.mmca", {{"h", 1.0}}},
      {"door", "/examples/door_opening/door_verified.mmca", {}},
      {"robertson", "/bench/sweep/robertson.mmca", {}},
  };
  return m;
}

const std::vector<Row>& rows() {
  using M = simulation::Method;
  static const std::vector<Row> r = {
      {0, M::Dopri5, "RK45"}, {0, M::Auto, "LSODA"}, {1, M::Dopri5, "RK45"}, {1, M::Auto, "LSODA"},
      {2, M::Bdf, "BDF"},     {2, M::Bdf, "Radau"},  {2, M::Rodas, "BDF"},   {2, M::Rodas, "Radau"},
      {2, M::Rodas, "LSODA"}, {2, M::Ros4, "BDF"},   {2, M::Ros4, "Radau"},  {2, M::Ros4, "LSODA"},
      {2, M::Auto, "LSODA"}};
  return r;
}

std::string row_key(const Row& r) {
  return std::string(models()[static_cast<std::size_t>(r.model)].name) + ":" + r.scipy;
}

// scipy's side of every row (bench/sweep/scipy_models.py), its door read from the IR of the same
// spec (mmca compile), never written by hand; an empty object when it failed. ir_ok: the compile
// of the door worked.
nlohmann::json scipy_reference(const std::string& src, int repeats, bool& ir_ok) {
  std::string keys;
  for (const auto& r : rows())
    if (keys.find(" " + row_key(r) + " ") == std::string::npos && !keys.ends_with(" " + row_key(r)))
      keys += " " + row_key(r);
  const auto ir_dir = std::filesystem::temp_directory_path() /
                      ("bench_sweep_ir_" + std::to_string(static_cast<long>(getpid())));
  std::filesystem::create_directories(ir_dir);
  const std::string door_ir = (ir_dir / "door.ir.json").string();
  ir_ok = std::system((std::string(MMCA_EXE) + " compile " + src + models()[1].spec + " -o " +
                       door_ir + " > /dev/null")
                          .c_str()) == 0;
  if (!ir_ok) std::cerr << "bench_sweep: mmca compile of the door sample failed\n";
  const std::string py = run_capture(
      "/usr/bin/python3 " + src + "/bench/sweep/scipy_models.py " + num(kRtol) + " " + num(kAtol) +
      " " + std::to_string(std::max(3, repeats / 20)) + " --ir door=" + door_ir + keys);
  std::filesystem::remove_all(ir_dir);
  try {
    return nlohmann::json::parse(py);
  } catch (const std::exception&) {
    std::cerr << "bench_sweep: scipy reference failed (is /usr/bin/python3 with scipy there?)\n";
  }
  return nlohmann::json::object();
}

// The table's line of one row: mmca's Simulator over `repeats` runs (the first excluded) against
// scipy's figures for the same model (ref, when it has them). False when the row is invalid: a
// model read from the IR whose initial state or events are not mmca's, or no scipy result.
bool measure_row(const Row& row, const nlohmann::json& ref, int repeats, bool sim_only,
                 const std::string& src) {
  const Model& m = models()[static_cast<std::size_t>(row.model)];
  auto c = compiler::compile_file(src + m.spec);
  if (!c.program) throw std::runtime_error(std::string(m.spec) + " does not compile");
  const ir::Program& p = *c.program;
  simulation::Options o;
  o.method = row.method;
  o.rtol = kRtol;
  o.atol = kAtol;
  simulation::Simulator sim(p, o);
  auto x0 = simulation::initial_state(p);
  for (const auto& [k, v] : m.init) x0[static_cast<std::size_t>(*p.find_variable(k))] = v;
  simulation::Result r = sim.run(x0);
  const auto t0 = Clock::now();
  const double c0 = process_cpu_s();
  for (int i = 0; i < repeats; ++i) r = sim.run(x0);
  const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / repeats;
  const double cpu_us = (process_cpu_s() - c0) * 1e6 / repeats;
  double scipy_us = std::nan(""), scipy_cpu = std::nan(""), dx = std::nan(""), dt = std::nan("");
  std::array<long, 4> work{-1, -1, -1, -1};  // scipy's steps, nfev, njev, nlu
  bool valid = true;
  if (ref.contains(row_key(row))) {
    const auto& s = ref[row_key(row)];
    scipy_us = s["seconds"].get<double>() * 1e6;
    scipy_cpu = s["cpu_seconds"].get<double>() * 1e6;
    dt = std::abs(s["t"].get<double>() - r.time_s);
    for (std::size_t k = 0; k < work.size(); ++k)
      work[k] = s.value(std::array{"steps", "nfev", "njev", "nlu"}[k], -1L);
    dx = 0.0;
    for (std::size_t k = 0; k < r.x.size() && k < s["state"].size(); ++k)
      dx = std::max(dx, std::abs(s["state"][k].get<double>() - r.x[k]));
    // A model read from the IR: the same initial state and the same event sequence, or the row
    // compares two different models.
    if (s.contains("events")) {
      const auto mine = structure_of(p, r);
      const nlohmann::json x0_json = x0;
      if (s["x0"] != x0_json || s["events"] != mine["events"] || s["result"] != mine["result"]) {
        valid = false;
        std::cerr << "bench_sweep: MODEL DRIFT in " << m.name << ": mmca x0 " << x0_json.dump()
                  << " events " << mine["events"].dump() << " " << mine["result"].dump()
                  << "; scipy x0 " << s["x0"].dump() << " events " << s["events"].dump() << " "
                  << s["result"].dump() << "\n";
      }
    }
  } else if (!sim_only) {
    valid = false;
    std::cerr << "bench_sweep: scipy gave no result for " << row_key(row) << "\n";
  }
  std::printf(
      "%-10s %6s %6s %9.1f %9.1f %10.1f %10.1f %7.0fx %7.0fx %10.2e %10.2e %6ld %6ld %5ld %7ld "
      "%6ld %5ld %5ld\n",
      m.name, simulation::method_name(row.method), row.scipy, us, cpu_us, scipy_us, scipy_cpu,
      scipy_us / us, scipy_cpu / cpu_us, dx, dt, r.stats.steps, r.stats.rhs_evals,
      r.stats.jac_evals, work[0], work[1], work[2], work[3]);
  return valid;
}

void table_header(int repeats) {
  std::printf(
      "per simulation, rtol %g atol %g, continuous-time events (mmca: %d runs of one Simulator; "
      "scipy solve_ivp; wall and CPU microseconds; load average %.2f)\n",
      kRtol, kAtol, repeats, load_average());
  std::printf(
      "(the work of one run: steps, rhs = right-hand sides, jac = Jacobians, lu = factorizations; "
      "mmca's first, then scipy's as solve_ivp counts them, summed over the run's segments)\n");
  std::printf("%-10s %6s %6s %9s %9s %10s %10s %8s %8s %10s %10s %6s %6s %5s %7s %6s %5s %5s\n",
              "model", "mmca", "scipy", "mmca_us", "mmca_cpu", "scipy_us", "scipy_cpu", "speedup",
              "cpu_x", "max|dx|", "|dt_end|", "steps", "rhs", "jac", "s_steps", "s_rhs", "s_jac",
              "s_lu");
}
}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 200;
  // --sim-only [MODEL[:METHOD]]: mmca's per-simulation loop alone (for a profiler; only the
  // rows of MODEL, and of mmca's METHOD, when given), no scipy, no sweeps.
  const bool sim_only = argc > 2 && std::string(argv[2]) == "--sim-only";
  // --no-sweeps: the per-simulation tables with scipy, without the sweep table (which
  // bench/sweep/scaling.sh measures with its controls).
  const bool no_sweeps = argc > 2 && std::string(argv[2]) == "--no-sweeps";
  const std::string only = sim_only && argc > 3 ? argv[3] : "";
  const std::string src = MMCA_SOURCE_DIR;
  bool ir_ok = true;
  const nlohmann::json ref =
      sim_only ? nlohmann::json::object() : scipy_reference(src, repeats, ir_ok);
  bool drift = false;  // a row whose scipy model is not mmca's, or has no scipy result
  table_header(repeats);
  for (const auto& row : rows()) {
    const Model& m = models()[static_cast<std::size_t>(row.model)];
    if (!only.empty() && only != m.name &&
        only != std::string(m.name) + ":" + simulation::method_name(row.method))
      continue;
    try {
      drift = !measure_row(row, ref, repeats, sim_only, src) || drift;
    } catch (const std::exception& e) {
      std::cerr << "bench_sweep: " << e.what() << "\n";
      return 1;
    }
  }
  if (drift || !ir_ok) {
    std::cerr << "bench_sweep: scipy's models are not mmca's (above): the table is invalid\n";
    return 1;
  }
  if (only.empty()) dimension_table(repeats);
  if (sim_only) return 0;
  if (!no_sweeps) sweep_table(src);
  std::printf("load average %.2f after\n", load_average());
  return 0;
}
