// mmca._reach, mmca._simulate, mmca._sweep: the analyses of `mmca reach`, `mmca simulate` and
// `mmca sweep` on a compiled program. Each returns the command's JSON document as Python objects
// plus numpy arrays for what people plot (flowpipe segment boxes, dense traces, sweep points);
// the Python side (mmca/__init__.py) shapes the structured arrays.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "convert.hpp"
#include "mmca/analysis/reach/reach.hpp"
#include "mmca/analysis/reach/report.hpp"
#include "mmca/simulation/report.hpp"
#include "mmca/simulation/setup.hpp"
#include "mmca/simulation/simulator.hpp"
#include "mmca/simulation/sweep.hpp"

namespace mmca::python {
namespace {

namespace reach = analysis::reach;

std::vector<std::string> variable_names(const ir::Program& p) {
  std::vector<std::string> names;
  for (const auto& v : p.variables) names.push_back(v.name);
  return names;
}

void check_positive(const std::optional<double>& v, const char* what) {
  if (v && !(*v > 0.0 && std::isfinite(*v)))
    throw py::value_error(std::string(what) + " must be a finite number > 0");
}

// ---- reach ------------------------------------------------------------------------------------

struct ReachArgs {
  std::optional<double> horizon, step, rate;
  long max_segments = 2'000'000;
  int max_splits = 64;
  int max_jumps = 50;
};

py::dict reach_program(const Program& p, const ReachArgs& a) {
  check_positive(a.horizon, "reach: horizon");
  check_positive(a.step, "reach: step");
  if (a.rate && !(*a.rate >= 0.0 && std::isfinite(*a.rate)))
    throw py::value_error("reach: rate must be >= 0 Hz (0: continuous time)");
  if (a.max_segments < 1 || a.max_splits < 0 || a.max_jumps < 0)
    throw py::value_error("reach: max_segments >= 1, max_splits and max_jumps >= 0");
  reach::ReachSettings s;
  s.horizon_s = a.horizon;
  s.step_s = a.step;
  s.rate_hz = a.rate;
  s.max_segments = a.max_segments;
  s.max_splits = a.max_splits;
  s.max_jumps = a.max_jumps;
  reach::ReachResult r;
  nlohmann::json doc;
  {
    py::gil_scoped_release release;
    try {
      r = reach::analyze(*p.ir, s, /*keep_segments=*/true);
    } catch (const std::invalid_argument& e) {
      py::gil_scoped_acquire acquire;
      throw py::value_error(std::string("reach: ") + e.what());
    }
    doc = reach::to_json(r, *p.ir, s);
  }
  // Segment boxes: one row per flowpipe segment, the program's variables then the time t.
  const std::size_t n = r.segments.size(), k = p.ir->variables.size() + 1;
  py::array_t<double> lo({n, k}), hi({n, k});
  py::array_t<int> node(n);
  for (std::size_t i = 0; i < n; ++i) {
    const reach::Segment& seg = r.segments[i];
    node.mutable_data()[i] = seg.node;
    for (std::size_t c = 0; c < k; ++c) {
      lo.mutable_data()[i * k + c] = seg.box.lo()[static_cast<Eigen::Index>(c)];
      hi.mutable_data()[i * k + c] = seg.box.hi()[static_cast<Eigen::Index>(c)];
    }
  }
  py::dict out = to_python(doc);
  std::vector<std::string> columns = variable_names(*p.ir);
  columns.emplace_back("t");
  py::dict segments;
  segments["columns"] = columns;
  segments["node"] = node;
  segments["lo"] = lo;
  segments["hi"] = hi;
  std::vector<std::string> node_names;
  for (const auto& nd : p.ir->nodes) node_names.push_back(nd.name);
  segments["node_names"] = node_names;
  out["segments"] = segments;
  return out;
}

// ---- simulate ---------------------------------------------------------------------------------

// The simulator's cycle for `rate` as `mmca simulate --rate` (simulation::cycle_for_rate).
double cycle(const ir::Program& p, double rate, const char* what) {
  if (std::isnan(rate)) throw py::value_error(std::string(what) + ": rate must be a number");
  try {
    return simulation::cycle_for_rate(p, rate);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string(what) + ": " + e.what());
  }
}

struct SimulateArgs {
  std::map<std::string, double> init;
  std::map<std::string, double> params;  // "Node.Param" -> SI value
  std::vector<std::pair<std::string, double>> events;
  std::optional<double> horizon;
  std::string method = "auto";
  double rtol = 1e-8, atol = 1e-10;
  double trace_dt = 0.0;
  double rate = -1.0;  // Hz; < 0: the interface's (the runtime's cycle), 0: continuous time
};

// The program to simulate: `p` itself, or (with params) its spec compiled again with them.
std::shared_ptr<const ir::Program> with_params(const Program& p,
                                               const std::map<std::string, double>& params) {
  if (params.empty()) return p.ir;
  if (!p.spec_options)
    throw py::value_error("params need a program compiled from a spec file (not text or IR)");
  const std::vector<std::pair<std::string, double>> list(params.begin(), params.end());
  compiler::CompileResult c;
  try {
    c = simulation::compile_with_params(p.name, *p.spec_options, list);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("params: ") + e.what());
  }
  if (!c.program) throw py::value_error("params: the spec no longer compiles");
  return std::make_shared<const ir::Program>(std::move(*c.program));
}

py::dict simulate_program(const Program& p, const SimulateArgs& a) {
  if (!simulation::parse_method(a.method))
    throw py::value_error(
        "simulate: method must be 'bdf', 'adams', 'dopri5', 'rodas', 'ros4' or 'auto'");
  check_positive(a.horizon, "simulate: horizon");
  if (!(a.rtol > 0) || !(a.atol > 0) || !(a.trace_dt >= 0) || !std::isfinite(a.trace_dt))
    throw py::value_error("simulate: rtol and atol must be > 0, trace_dt >= 0");
  const std::shared_ptr<const ir::Program> prog = with_params(p, a.params);
  std::vector<double> x0 = simulation::initial_state(*prog);
  simulation::Options so;
  try {
    simulation::apply_inits(*prog, x0, {a.init.begin(), a.init.end()});
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("init: ") + e.what());
  }
  for (const auto& [event, t] : a.events) {
    if (!(t >= 0.0) || !std::isfinite(t))
      throw py::value_error("simulate: event '" + event + "' needs a time >= 0 s");
    so.schedule.push_back({t, event});
  }
  so.method = *simulation::parse_method(a.method);
  so.rtol = a.rtol;
  so.atol = a.atol;
  so.horizon_s = a.horizon;
  so.trace = true;
  so.trace_dt_s = a.trace_dt;
  so.cycle_s = cycle(*prog, a.rate, "simulate");
  auto [monitors, labels] = simulation::safe_monitors(*prog);
  so.monitors = std::move(monitors);
  simulation::Result r;
  {
    py::gil_scoped_release release;
    try {
      simulation::Simulator sim(*prog, so);
      r = sim.run(x0);
    } catch (const std::invalid_argument& e) {
      py::gil_scoped_acquire acquire;
      throw py::value_error(std::string("simulate: ") + e.what());
    }
  }
  py::dict out = to_python(simulation::to_json(*prog, r, labels));
  const std::size_t n = r.trace.time.size(), k = prog->variables.size();
  py::array_t<double> t(n), x({n, k});
  std::vector<std::string> node;
  node.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    t.mutable_data()[i] = r.trace.time[i];
    node.push_back(prog->node_name(r.trace.node[i]));
    for (std::size_t c = 0; c < k; ++c) x.mutable_data()[i * k + c] = r.trace.x[i * k + c];
  }
  py::dict trace;
  trace["t"] = t;
  trace["node"] = node;
  trace["names"] = variable_names(*prog);
  trace["values"] = x;
  out["trace"] = trace;
  return out;
}

// ---- sweep ------------------------------------------------------------------------------------

struct SweepArgs {
  std::vector<std::string> axes;  // "VAR=lo:hi:n" / "Node.Param=lo:hi:n"; empty: the spec's
  std::string sampling = "grid";
  int samples = 64;
  std::uint64_t seed = 1;
  int init_steps = 5;
  int jobs = 1;
  std::optional<double> horizon;
  std::string method = "auto";
  double rtol = 1e-8, atol = 1e-10;
  std::vector<std::string> metrics;
  double rate = -1.0;  // as SimulateArgs::rate
};

simulation::Sampling sampling_of(const std::string& s) {
  if (s == "grid") return simulation::Sampling::Grid;
  if (s == "lhs") return simulation::Sampling::Lhs;
  if (s == "sobol") return simulation::Sampling::Sobol;
  throw py::value_error("sweep: sampling must be 'grid', 'lhs' or 'sobol'");
}

py::dict sweep_program(const Program& p, const SweepArgs& a) {
  const simulation::Sampling sampling = sampling_of(a.sampling);
  if (!simulation::parse_method(a.method))
    throw py::value_error(
        "sweep: method must be 'bdf', 'adams', 'dopri5', 'rodas', 'ros4' or 'auto'");
  if (a.samples < 1 || a.init_steps < 1 || a.jobs < 1 || a.jobs > 1024)
    throw py::value_error("sweep: samples, init_steps >= 1 and jobs in [1, 1024]");
  check_positive(a.horizon, "sweep: horizon");
  std::vector<simulation::Axis> axes;
  std::vector<std::vector<double>> points;
  simulation::SweepOptions so;
  try {
    for (const auto& text : a.axes) axes.push_back(simulation::parse_axis(*p.ir, text));
    if (a.axes.empty()) axes = simulation::spec_axes(*p.ir, a.init_steps);
    if (axes.empty())
      throw std::invalid_argument("nothing to sweep: give axes, or SWEEP lines / INIT ranges");
    points = simulation::sample(axes, sampling, a.samples, a.seed);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("sweep: ") + e.what());
  }
  const bool param_axes =
      std::any_of(axes.begin(), axes.end(), [](const auto& ax) { return ax.var < 0; });
  if (param_axes && !p.spec_options)
    throw py::value_error("sweep: parameter axes need a program compiled from a spec file");
  so.sim.method = *simulation::parse_method(a.method);
  so.sim.rtol = a.rtol;
  so.sim.atol = a.atol;
  so.sim.horizon_s = a.horizon;
  so.sim.cycle_s = cycle(*p.ir, a.rate, "sweep");
  so.metrics = a.metrics;
  so.jobs = a.jobs;
  nlohmann::json doc;
  {
    py::gil_scoped_release release;
    try {
      simulation::SweepRunner runner(p.name, p.spec_options.value_or(compiler::Options{}), *p.ir,
                                     axes, so);
      doc = simulation::sweep_document(*p.ir, p.name, axes, sampling, points.size(), a.seed, so,
                                       runner.run(points));
    } catch (const std::invalid_argument& e) {
      py::gil_scoped_acquire acquire;
      throw py::value_error(std::string("sweep: ") + e.what());
    }
  }
  const std::size_t n = points.size(), k = axes.size();
  py::array_t<double> pts({n, k});
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < k; ++c) pts.mutable_data()[i * k + c] = points[i][c];
  std::vector<std::string> classes;
  for (const auto& run : doc["runs"]) classes.push_back(run.value("class", std::string()));
  py::dict out = to_python(doc);
  out["points"] = pts;
  out["classes"] = classes;
  return out;
}

}  // namespace

void bind_analyses(py::module_& m) {
  py::class_<ReachArgs>(m, "_ReachArgs")
      .def(py::init<>())
      .def_readwrite("horizon", &ReachArgs::horizon)
      .def_readwrite("step", &ReachArgs::step)
      .def_readwrite("rate", &ReachArgs::rate)
      .def_readwrite("max_segments", &ReachArgs::max_segments)
      .def_readwrite("max_splits", &ReachArgs::max_splits)
      .def_readwrite("max_jumps", &ReachArgs::max_jumps);
  py::class_<SimulateArgs>(m, "_SimulateArgs")
      .def(py::init<>())
      .def_readwrite("init", &SimulateArgs::init)
      .def_readwrite("params", &SimulateArgs::params)
      .def_readwrite("events", &SimulateArgs::events)
      .def_readwrite("horizon", &SimulateArgs::horizon)
      .def_readwrite("method", &SimulateArgs::method)
      .def_readwrite("rtol", &SimulateArgs::rtol)
      .def_readwrite("atol", &SimulateArgs::atol)
      .def_readwrite("trace_dt", &SimulateArgs::trace_dt)
      .def_readwrite("rate", &SimulateArgs::rate);
  py::class_<SweepArgs>(m, "_SweepArgs")
      .def(py::init<>())
      .def_readwrite("axes", &SweepArgs::axes)
      .def_readwrite("sampling", &SweepArgs::sampling)
      .def_readwrite("samples", &SweepArgs::samples)
      .def_readwrite("seed", &SweepArgs::seed)
      .def_readwrite("init_steps", &SweepArgs::init_steps)
      .def_readwrite("jobs", &SweepArgs::jobs)
      .def_readwrite("horizon", &SweepArgs::horizon)
      .def_readwrite("method", &SweepArgs::method)
      .def_readwrite("rtol", &SweepArgs::rtol)
      .def_readwrite("atol", &SweepArgs::atol)
      .def_readwrite("metrics", &SweepArgs::metrics)
      .def_readwrite("rate", &SweepArgs::rate);
  m.def("_reach", &reach_program, py::arg("program"), py::arg("args"));
  m.def("_simulate", &simulate_program, py::arg("program"), py::arg("args"));
  m.def("_sweep", &sweep_program, py::arg("program"), py::arg("args"));
}

}  // namespace mmca::python
