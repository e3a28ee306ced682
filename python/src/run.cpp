// mmca._run: a program on an interface backend (the simulator by default) through
// runtime::Session, the library side of `mmca run`. Returns the trace as columns (the Python
// side makes the numpy structured array) and the run's summary as `mmca run --format json`.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "convert.hpp"
#include "mmca/runtime/session.hpp"
#include "mmca/sim/register.hpp"
#include "mmca/sim/run_setup.hpp"

namespace mmca::python {
namespace {

struct RunArgs {
  double duration = 0.0;  // s; 0: the scenario's default
  std::string backend = "sim";
  sim::RunScenario scenario;
  std::map<std::string, double> init;
  std::vector<std::pair<std::string, double>> events;
  std::map<std::string, std::string> sim;
  double rate = 0.0;
  int substeps = 4;
};

void check_finite(double v, const char* what) {
  if (!std::isfinite(v)) throw py::value_error(std::string("run: ") + what + " must be finite");
}

runtime::SessionOptions session_options(const RunArgs& a, const Program& p) {
  if (a.duration < 0.0 || !std::isfinite(a.duration))
    throw py::value_error("run: duration must be a finite number of seconds >= 0");
  if (a.rate < 0.0 || !std::isfinite(a.rate)) throw py::value_error("run: rate must be > 0 (Hz)");
  if (a.substeps < 1 || a.substeps > 1000)
    throw py::value_error("run: substeps must be in [1, 1000]");
  for (const auto& [name, v] : a.init) check_finite(v, ("init " + name).c_str());
  runtime::SessionOptions so;
  so.backend = a.backend;
  runtime::InterfaceOptions extra(a.sim.begin(), a.sim.end());
  so.interface_options = a.backend == "sim" ? sim::interface_options(a.scenario, extra) : extra;
  so.automaton.name = p.name;
  so.automaton.rate_hz = a.rate;
  so.automaton.model_substeps = a.substeps;
  sim::add_estimator_options(so.automaton, a.scenario, so.interface_options);
  so.automaton.initial_values = a.init;
  for (const auto& [event, t] : a.events) {
    if (!(t >= 0.0) || !std::isfinite(t))
      throw py::value_error("run: event '" + event + "' needs a time >= 0 s");
    so.injections.push_back({t, event});
  }
  return so;
}

// The cycle records as a (cycles x columns) float64 array plus the node of every record.
py::dict trace_columns(const runtime::Session& session, const sim::Deviation& dev) {
  const runtime::TraceTable& trace = session.trace();
  std::vector<std::string> names = trace.columns();
  const std::size_t own = names.size();
  names.insert(names.end(), {"latency_us", "exec_us"});
  if (dev.available) names.insert(names.end(), {"dev_x_mm", "dev_y_mm", "dev_z_mm"});
  const std::size_t n = trace.size(), k = names.size();
  py::array_t<double> values({n, k});
  py::array_t<double> t(n);
  double* v = values.mutable_data();
  std::vector<std::string> nodes;
  nodes.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const runtime::TraceRecord& r = trace.record(i);
    t.mutable_data()[i] = trace.time_s(i);
    nodes.push_back(session.node_name(r));
    double* row = v + i * k;
    for (std::size_t c = 0; c < own; ++c) row[c] = trace.value(i, static_cast<int>(c));
    row[own] = r.latency_ns * 1e-3;
    row[own + 1] = r.exec_ns * 1e-3;
    if (dev.available)
      for (std::size_t a = 0; a < 3; ++a) row[own + 2 + a] = dev.per_cycle_mm[i][a];
  }
  py::dict d;
  d["names"] = names;
  d["values"] = values;
  d["t"] = t;
  d["node"] = nodes;
  return d;
}

py::dict summary(runtime::Session& session, const runtime::RunResult& result,
                 const sim::Deviation& dev, double duration) {
  runtime::Engine& engine = session.engine();
  const runtime::CycleStats st = engine.stats(0);
  py::dict d;
  d["interface"] = session.interface_name();
  d["duration_s"] = duration;
  d["end_time_s"] = result.t_end_s;
  d["stop_reason"] = runtime::stop_reason_name(result.reason);
  d["final_node"] = engine.status(0).node_name;
  d["cycles"] = st.cycles;
  d["rate_hz"] = 1e6 / st.period_us;
  d["overruns"] = st.overruns;
  py::list transitions;
  for (const auto& row : session.transitions()) {
    py::dict tr;
    tr["t"] = row.t_s;
    tr["from"] = row.from;
    tr["event"] = row.event;
    tr["to"] = row.to;
    tr["kind"] = row.kind;
    transitions.append(tr);
  }
  d["transitions"] = transitions;
  d["deviation"] = py::none();
  if (dev.available) {
    py::dict dv;
    dv["peak_mm"] = dev.peak_mm;
    dv["peak_t_s"] = dev.peak_t_s;
    dv["rms_mm"] = dev.rms_mm;
    dv["peak_axis_mm"] = std::vector<double>(dev.peak_axis_mm.begin(), dev.peak_axis_mm.end());
    d["deviation"] = dv;
  }
  d["fault"] = py::none();
  if (const auto& f = result.fault) {
    py::dict fd;
    fd["kind"] = runtime::fault_kind_name(f->kind);
    fd["t"] = f->t_s;
    fd["message"] = f->message;
    d["fault"] = fd;
  }
  d["trace_dropped"] = engine.trace_dropped() + session.trace().dropped();
  return d;
}

py::dict run(const Program& p, const RunArgs& args) {
  runtime::SessionOptions so = session_options(args, p);
  sim::register_sim(runtime::global_primitives(), runtime::global_interfaces());
  std::unique_ptr<runtime::Session> session;
  runtime::RunResult result;
  double duration = args.duration;
  sim::Deviation dev;
  {
    py::gil_scoped_release release;
    session = std::make_unique<runtime::Session>(p.ir, so);  // BindError, invalid_argument
    if (duration <= 0.0) duration = sim::default_duration_s(session->interface(), args.scenario);
    result = session->run(duration);
    dev = sim::end_effector_deviation(session->trace());
  }
  py::dict d = summary(*session, result, dev, duration);
  d["trace"] = trace_columns(*session, dev);
  return d;
}

}  // namespace

void bind_run(py::module_& m) {
  py::register_exception<runtime::BindError>(m, "BindError", PyExc_RuntimeError);
  py::class_<RunArgs>(m, "_RunArgs")
      .def(py::init<>())
      .def_readwrite("duration", &RunArgs::duration)
      .def_readwrite("backend", &RunArgs::backend)
      .def_property(
          "scenario", [](const RunArgs& a) { return a.scenario.scenario; },
          [](RunArgs& a, const std::string& s) { a.scenario.scenario = s; })
      .def_property(
          "speed", [](const RunArgs& a) { return a.scenario.speed; },
          [](RunArgs& a, double v) { a.scenario.speed = v; })
      .def_property(
          "odometry_delay", [](const RunArgs& a) { return a.scenario.odometry_delay_s; },
          [](RunArgs& a, double v) { a.scenario.odometry_delay_s = v; })
      .def_property(
          "odometry_rate", [](const RunArgs& a) { return a.scenario.odometry_rate_hz; },
          [](RunArgs& a, double v) { a.scenario.odometry_rate_hz = v; })
      .def_property(
          "estimator", [](const RunArgs& a) { return a.scenario.estimator; },
          [](RunArgs& a, const std::string& s) { a.scenario.estimator = s; })
      .def_readwrite("init", &RunArgs::init)
      .def_readwrite("events", &RunArgs::events)
      .def_readwrite("sim", &RunArgs::sim)
      .def_readwrite("rate", &RunArgs::rate)
      .def_readwrite("substeps", &RunArgs::substeps);
  m.def("_run", &run, py::arg("program"), py::arg("args"));
}

}  // namespace mmca::python
