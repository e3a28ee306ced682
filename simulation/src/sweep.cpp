// The sweep runner: one simulation per point, classified; a pool of threads over the points.
#include "mmca/simulation/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mmca/ir/ir_json.hpp"
#include "mmca/ir/structure.hpp"
#include "mmca/simulation/report.hpp"
#include "mmca/simulation/setup.hpp"

namespace mmca::simulation {

namespace {
nlohmann::json num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// The run's path through the automaton, "Approach -[End_Position]-> Grasp -[Got_Grip]-> Pull",
// ending "-[Stalled]-> fault stop" on an unmapped fault event; ignored events are left out and
// a long one (a Zeno cycle) is cut after kMaxPathSteps transitions (" ...").
std::string run_path(const ir::Program& p, const Result& r) {
  constexpr std::size_t kMaxPathSteps = 12;
  std::vector<ir::Step> steps;
  std::size_t taken = 0;
  std::string tail;
  for (const auto& e : r.events) {
    if (e.ignored) continue;
    ++taken;
    if (e.fault)
      tail = " -[" + ir::event_name(p, e.from, e.event) + "]-> fault stop";
    else if (steps.size() < kMaxPathSteps)
      steps.push_back({e.from, e.event, e.to});
  }
  std::string s = steps.empty() ? p.node_name(p.initial_node) : ir::format_path(p, steps);
  if (taken > steps.size() + (tail.empty() ? 0 : 1)) return s + " ..." + tail;
  return s + tail;
}

// Classification of a run that reached the horizon, from the dense trace of the last window.
std::string classify_horizon(const Result& r, const SweepOptions& o, double horizon) {
  const auto n = static_cast<std::size_t>(r.trace.nvars);
  for (double v : r.x)
    if (!std::isfinite(v) || std::abs(v) > o.diverge_bound) return "diverged";
  const double t0 = horizon * (1.0 - o.window_fraction);
  for (const auto& e : r.events)
    if (e.time_s >= t0 && !e.ignored) return "oscillating";  // switching in the window
  bool settled = true, monotone = true;
  std::vector<int> sign(n, 0);
  for (std::size_t k = 0; k < r.trace.time.size(); ++k) {
    if (r.trace.time[k] < t0) continue;
    for (std::size_t v = 0; v < n; ++v) {
      const double x = r.trace.x[k * n + v];
      if (!std::isfinite(x) || std::abs(x) > o.diverge_bound) return "diverged";
      if (std::abs(x - r.x[v]) > o.settle_tol * (1.0 + std::abs(r.x[v]))) settled = false;
      if (k > 0 && r.trace.time[k - 1] >= t0) {
        const double d = x - r.trace.x[(k - 1) * n + v];
        const double tiny = o.settle_tol * (1.0 + std::abs(x)) * 1e-3;
        const int s = d > tiny ? 1 : d < -tiny ? -1 : 0;
        if (s != 0 && sign[v] != 0 && s != sign[v]) monotone = false;
        if (s != 0) sign[v] = s;
      }
    }
  }
  if (settled) return "settled";
  return monotone ? "drifting" : "oscillating";
}

double metric(const Result& r, const std::string& kind, int var) {
  const auto n = static_cast<std::size_t>(r.trace.nvars);
  const auto v = static_cast<std::size_t>(var);
  if (kind == "final") return r.x[v];
  double best = kind == "max" ? -std::numeric_limits<double>::infinity()
                              : std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < r.trace.time.size(); ++k)
    best =
        kind == "max" ? std::max(best, r.trace.x[k * n + v]) : std::min(best, r.trace.x[k * n + v]);
  return best;
}
}  // namespace

// A thread's own copy of the program (its parameter slots rebound per run) and its Simulator,
// created once: a run costs a rebind and a reload of the compiled expressions, no new CVODE
// memory.
struct SweepRunner::Worker {
  std::unique_ptr<ir::Program> program;  // the Simulator refers to it: a stable address
  std::unique_ptr<Simulator> sim;
  std::vector<double> x0;
};

SweepRunner::SweepRunner(const std::string& spec, compiler::Options compile_options,
                         const ir::Program& program, std::vector<Axis> axes, SweepOptions options)
    : program_(program), axes_(std::move(axes)), options_(std::move(options)) {
  auto [monitors, labels] = safe_monitors(program_);
  options_.sim.monitors = std::move(monitors);
  safe_labels_ = std::move(labels);
  options_.sim.trace = true;
  if (!options_.sim.horizon_s)
    options_.sim.horizon_s =
        program_.verify && program_.verify->horizon_s ? *program_.verify->horizon_s : 10.0;
  options_.sim.trace_dt_s = *options_.sim.horizon_s * options_.window_fraction / 50.0;
  for (const auto& m : options_.metrics) {
    const auto c = m.find(':');
    const std::string kind = c == std::string::npos ? "" : m.substr(0, c);
    if ((kind != "max" && kind != "min" && kind != "final") ||
        !program_.find_variable(m.substr(c + 1)))
      throw std::invalid_argument("--metric '" + m + "': expected max:VAR, min:VAR or final:VAR");
  }
  if (options_.jobs < 1) throw std::invalid_argument("--jobs must be >= 1");
  // Parameter axes: one more compile, with each swept parameter a slot at its low value.
  std::string param_axis;  // the first parameter axis, for the message below
  for (const auto& a : axes_) {
    if (a.var >= 0) continue;
    if (param_axis.empty()) param_axis = a.name;
    compiler::ParamOverride o = check_param(program_, a.name, a.lo);
    o.slot = true;
    compile_options.param_overrides.push_back(std::move(o));
  }
  if (param_axis.empty()) return;
  // A parameter is folded into the IR when it is compiled: sweeping one recompiles the source
  // with the parameter as a slot, which a compiled .ir.json does not carry.
  if (ir::is_ir_path(spec))
    throw std::invalid_argument(
        "a parameter axis (" + param_axis + ") recompiles the spec's source, and " + spec +
        " is a compiled IR: sweep the .mmca spec, or initial values (--axis VAR=lo:hi:n)");
  slotted_ =
      std::make_unique<compiler::CompileResult>(compiler::compile_file(spec, compile_options));
  if (!slotted_->program) throw std::runtime_error("the spec no longer compiles: " + spec);
  const ir::Program& sp = *slotted_->program;
  for (std::size_t a = 0; a < axes_.size(); ++a) {
    if (axes_[a].var >= 0) continue;
    const auto n = static_cast<std::size_t>(*sp.find_node(axes_[a].node));
    const auto& params = sp.nodes[n].params;
    const auto it = std::find_if(params.begin(), params.end(),
                                 [&](const ir::ParamValue& v) { return v.name == axes_[a].param; });
    if (it == params.end())
      throw std::runtime_error("no parameter " + axes_[a].name + " in the compiled spec");
    bindings_.push_back({a, n, static_cast<std::size_t>(it - params.begin())});
  }
}

SweepRunner::~SweepRunner() = default;

const ir::Program& SweepRunner::base_program() const {
  return slotted_ ? *slotted_->program : program_;
}

void SweepRunner::instantiate(const std::vector<double>& point, ir::Program& program,
                              std::vector<double>& x0) const {
  for (const auto& b : bindings_) {
    check_param(program, axes_[b.axis].name, point[b.axis]);  // INT and BOOL values
    compiler::rebind_param(program.nodes[b.node], b.param, point[b.axis]);
  }
  x0 = initial_state(program);
  for (std::size_t a = 0; a < axes_.size(); ++a)
    if (axes_[a].var >= 0) x0[static_cast<std::size_t>(axes_[a].var)] = point[a];
}

nlohmann::json SweepRunner::run_one(std::size_t index, const std::vector<double>& point,
                                    Worker& w) const {
  nlohmann::json rec;
  rec["index"] = index;
  nlohmann::json pt = nlohmann::json::object();
  for (std::size_t a = 0; a < axes_.size(); ++a) pt[axes_[a].name] = point[a];
  rec["point"] = pt;
  instantiate(point, *w.program, w.x0);
  if (!bindings_.empty()) w.sim->reload();
  const ir::Program* p = w.program.get();
  Simulator* sim = w.sim.get();
  const Result r = sim->run(w.x0);
  std::string cls;
  switch (r.outcome) {
    case Outcome::End:
      cls = "converged";
      break;
    case Outcome::Zeno:
      cls = "zeno";
      break;
    case Outcome::InvariantViolation:
      cls = "invariant_violation";
      break;
    case Outcome::Fault:
      cls = "fault";
      break;
    case Outcome::Error: {
      bool finite = true;
      for (double v : r.x)
        finite = finite && std::isfinite(v) && std::abs(v) <= options_.diverge_bound;
      cls = finite ? "error" : "diverged";
      break;
    }
    case Outcome::Horizon:
      cls = classify_horizon(r, options_, *options_.sim.horizon_s);
      break;
  }
  rec["result"] = outcome_name(r.outcome);
  rec["class"] = cls;
  rec["t_end"] = r.t_end ? nlohmann::json(*r.t_end) : nlohmann::json(nullptr);
  rec["switches"] = r.stats.jumps;
  rec["path"] = run_path(*p, r);
  nlohmann::json safe = nlohmann::json::array();
  for (std::size_t m = 0; m < r.monitors.size(); ++m) {
    const auto& mr = r.monitors[m];
    safe.push_back({{"label", safe_labels_[m]},
                    {"worst_margin", num(mr.worst_margin)},
                    {"time", mr.worst_time_s},
                    {"violated_at", mr.first_violation_s ? nlohmann::json(*mr.first_violation_s)
                                                         : nlohmann::json(nullptr)}});
  }
  rec["safe"] = safe;
  nlohmann::json reach = nlohmann::json::array();
  if (p->verify) {
    for (const auto& rp : p->verify->reach) {
      double at = std::numeric_limits<double>::quiet_NaN();
      if (rp.node == ir::kEndNode && r.t_end) at = *r.t_end;
      if (rp.node >= 0) at = r.first_entry_s[static_cast<std::size_t>(rp.node)];
      const bool ok = std::isfinite(at) && at <= rp.within_s;
      reach.push_back({{"node", p->node_name(rp.node)},
                       {"within", rp.within_s},
                       {"reached_at", num(at)},
                       {"ok", ok}});
    }
  }
  rec["reach"] = reach;
  nlohmann::json metrics = nlohmann::json::object();
  for (const auto& m : options_.metrics) {
    const auto c = m.find(':');
    metrics[m] = num(metric(r, m.substr(0, c), *p->find_variable(m.substr(c + 1))));
  }
  rec["metrics"] = metrics;
  rec["message"] = r.message;
  return rec;
}

// The points with index ≡ rank (mod ranks), on options.jobs threads (one Simulator per thread);
// take(k, record) gets the record of the share's k-th point from the thread that ran it.
std::size_t SweepRunner::run_share(
    const std::vector<std::vector<double>>& points, int rank, int ranks,
    const std::function<void(std::size_t)>& reserve,
    const std::function<void(std::size_t, nlohmann::json&&)>& take) const {
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(ranks)) == rank) mine.push_back(i);
  reserve(mine.size());
  parallel_for<Worker>(
      mine.size(), options_.jobs,
      [this] {
        Worker w;
        w.program = std::make_unique<ir::Program>(base_program());
        w.sim = std::make_unique<Simulator>(*w.program, options_.sim);
        return w;
      },
      [&](Worker& w, std::size_t k) { take(k, run_one(mine[k], points[mine[k]], w)); },
      options_.progress, options_.stop);
  return mine.size();
}

nlohmann::json SweepRunner::run(const std::vector<std::vector<double>>& points, int rank,
                                int ranks) const {
  std::vector<nlohmann::json> records;
  run_share(
      points, rank, ranks, [&](std::size_t n) { records.resize(n); },
      [&](std::size_t k, nlohmann::json&& r) { records[k] = std::move(r); });
  nlohmann::json out = nlohmann::json::array();
  for (auto& r : records) out.push_back(std::move(r));
  return out;
}

std::string SweepRunner::run_encoded(const std::vector<std::vector<double>>& points, int rank,
                                     int ranks) const {
  std::vector<std::string> encoded;
  run_share(
      points, rank, ranks, [&](std::size_t n) { encoded.resize(n); },
      [&](std::size_t k, nlohmann::json&& r) { encode_run(axes_, r, encoded[k]); });
  std::size_t size = 0;
  for (const auto& e : encoded) size += e.size();
  std::string out;
  out.reserve(size);
  for (const auto& e : encoded) out += e;
  return out;
}

}  // namespace mmca::simulation
