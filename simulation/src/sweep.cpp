// The sweep runner: one simulation per point, classified; a pool of threads over the points.
#include "mmca/simulation/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "mmca/simulation/report.hpp"
#include "mmca/simulation/setup.hpp"

namespace mmca::simulation {

namespace {
nlohmann::json num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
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

SweepRunner::SweepRunner(std::string spec, compiler::Options compile_options,
                         const ir::Program& program, std::vector<Axis> axes, SweepOptions options)
    : spec_(std::move(spec)),
      compile_options_(std::move(compile_options)),
      program_(program),
      axes_(std::move(axes)),
      options_(std::move(options)) {
  auto [monitors, labels] = safe_monitors(program_);
  options_.sim.monitors = std::move(monitors);
  safe_labels_ = std::move(labels);
  options_.sim.trace = true;
  if (!options_.sim.horizon_s)
    options_.sim.horizon_s =
        program_.verify && program_.verify->horizon_s ? *program_.verify->horizon_s : 10.0;
  options_.sim.trace_dt_s = *options_.sim.horizon_s * options_.window_fraction / 50.0;
  for (const auto& a : axes_) has_param_axis_ = has_param_axis_ || a.var < 0;
  for (const auto& m : options_.metrics) {
    const auto c = m.find(':');
    const std::string kind = c == std::string::npos ? "" : m.substr(0, c);
    if ((kind != "max" && kind != "min" && kind != "final") ||
        !program_.find_variable(m.substr(c + 1)))
      throw std::invalid_argument("--metric '" + m + "': expected max:VAR, min:VAR or final:VAR");
  }
  if (options_.jobs < 1) throw std::invalid_argument("--jobs must be >= 1");
}

nlohmann::json SweepRunner::run_one(std::size_t index, const std::vector<double>& point,
                                    Simulator* cached) const {
  nlohmann::json rec;
  rec["index"] = index;
  nlohmann::json pt = nlohmann::json::object();
  for (std::size_t a = 0; a < axes_.size(); ++a) pt[axes_[a].name] = point[a];
  rec["point"] = pt;
  std::vector<std::pair<std::string, double>> params;
  for (std::size_t a = 0; a < axes_.size(); ++a)
    if (axes_[a].var < 0) params.emplace_back(axes_[a].name, point[a]);
  compiler::CompileResult compiled;
  const ir::Program* p = &program_;
  std::unique_ptr<Simulator> own;
  Simulator* sim = cached;
  if (has_param_axis_) {
    compiled = compile_with_params(spec_, compile_options_, params);
    if (!compiled.program) throw std::runtime_error("the spec no longer compiles: " + spec_);
    p = &*compiled.program;
    own = std::make_unique<Simulator>(*p, options_.sim);
    sim = own.get();
  }
  std::vector<double> x0 = initial_state(*p);
  for (std::size_t a = 0; a < axes_.size(); ++a)
    if (axes_[a].var >= 0) x0[static_cast<std::size_t>(axes_[a].var)] = point[a];
  const Result r = sim->run(x0);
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

nlohmann::json SweepRunner::run(const std::vector<std::vector<double>>& points, int rank,
                                int ranks) const {
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(ranks)) == rank) mine.push_back(i);
  std::vector<nlohmann::json> records(mine.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  std::vector<std::string> errors(mine.size());
  auto worker = [&] {
    std::unique_ptr<Simulator> cached;
    if (!has_param_axis_) cached = std::make_unique<Simulator>(program_, options_.sim);
    for (std::size_t k; (k = next.fetch_add(1)) < mine.size();) {
      try {
        records[k] = run_one(mine[k], points[mine[k]], cached.get());
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (options_.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        options_.progress(d, mine.size());
      }
    }
  };
  const auto jobs = std::min<std::size_t>(static_cast<std::size_t>(options_.jobs),
                                          std::max<std::size_t>(1, mine.size()));
  std::vector<std::thread> pool;
  for (std::size_t j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (!e.empty()) throw std::runtime_error(e);
  nlohmann::json out = nlohmann::json::array();
  for (auto& r : records) out.push_back(std::move(r));
  return out;
}

}  // namespace mmca::simulation
