// The simulation pass of `mmca verify` (verify_pass.hpp): the spec's sweep, and counterexamples
// re-simulated and checked by evaluating the property on the states of the run.
#include "mmca/simulation/verify_pass.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "mmca/ir/expr.hpp"
#include "mmca/simulation/sweep.hpp"

namespace mmca::simulation {

namespace {

using analysis::PropertyKind;
using analysis::PropertyStatus;
using analysis::PropertyVerdict;

std::string point_text(const std::vector<Axis>& axes, const std::vector<double>& point) {
  std::string s = "{";
  for (std::size_t a = 0; a < axes.size(); ++a)
    s += (a ? ", " : "") + axes[a].name + " = " + analysis::format_number(point[a]);
  return s + "}";
}

// One run again, every solver step and event kept: the trajectory a counterexample is read from.
struct Replay {
  ir::Program program;
  Result result;
};

// `horizon`: stop there (a REACH deadline: the last state is the one at the deadline).
Replay replay(const SweepRunner& runner, const std::vector<double>& point,
              std::optional<double> horizon = {}) {
  Replay rp{runner.base_program(), {}};
  std::vector<double> x0;
  runner.instantiate(point, rp.program, x0);
  Options o = runner.sim_options();
  o.trace = true;
  o.trace_dt_s = 0.0;
  if (horizon) o.horizon_s = horizon;
  Simulator sim(rp.program, o);
  rp.result = sim.run(x0);
  return rp;
}

std::vector<analysis::WitnessValue> state_at(const ir::Program& p, const Trace& tr,
                                             std::size_t row) {
  std::vector<analysis::WitnessValue> w;
  const auto n = static_cast<std::size_t>(tr.nvars);
  for (std::size_t v = 0; v < n; ++v) w.push_back({p.variables[v].name, tr.x[row * n + v], ""});
  return w;
}

// The trajectory up to `last` (inclusive), thinned to about `max_rows` rows (the last kept).
nlohmann::json trajectory(const ir::Program& p, const Trace& tr, std::size_t last,
                          std::size_t max_rows) {
  const std::size_t stride =
      std::max<std::size_t>(1, (last + max_rows) / std::max<std::size_t>(1, max_rows));
  std::vector<std::size_t> keep;
  for (std::size_t k = 0; k < last; k += stride) keep.push_back(k);
  keep.push_back(last);
  nlohmann::json rows = nlohmann::json::array();
  const auto n = static_cast<std::size_t>(tr.nvars);
  for (std::size_t k : keep) {
    nlohmann::json state = nlohmann::json::object();
    for (std::size_t v = 0; v < n; ++v) state[p.variables[v].name] = tr.x[k * n + v];
    rows.push_back({{"t", tr.time[k]}, {"node", p.node_name(tr.node[k])}, {"state", state}});
  }
  return rows;
}

// "simulation: 1125 of 1125 runs take Approach -[End_Position]-> ... -> End": the most frequent
// path through the automaton, so that a sweep whose runs never reach a swept node shows it.
std::string path_line(const nlohmann::json& paths, std::size_t runs) {
  std::string best;
  int most = 0;
  for (const auto& [path, n] : paths.items())
    if (n.get<int>() > most) {
      most = n.get<int>();
      best = path;
    }
  if (most == 0) return "simulation: no run took a path";
  std::string s =
      "simulation: " + std::to_string(most) + " of " + std::to_string(runs) + " runs take " + best;
  if (paths.size() > 1) s += " (" + std::to_string(paths.size() - 1) + " other paths)";
  return s;
}

class SweepPass final : public analysis::Pass {
 public:
  explicit SweepPass(SweepPassSettings s) : s_(std::move(s)) {}
  std::string_view name() const override { return "simulation"; }
  std::string_view description() const override {
    return "the spec's SWEEP simulated (CVODE, events by root finding): counterexamples to "
           "SAFE and REACH at the sweep points, and the SWEEP lines decided by the run classes";
  }
  analysis::PassResult run(const analysis::AnalysisContext& ctx) const override;

 private:
  struct Sweep {
    const SweepRunner& runner;
    const std::vector<std::vector<double>>& points;
    const nlohmann::json& runs;
  };
  PropertyVerdict safe(const Sweep& sw, std::size_t k, nlohmann::json& details) const;
  PropertyVerdict reach(const Sweep& sw, std::size_t k, nlohmann::json& details) const;
  PropertyVerdict sweep_lines(const Sweep& sw) const;

  SweepPassSettings s_;
};

PropertyVerdict SweepPass::safe(const Sweep& sw, std::size_t k, nlohmann::json& details) const {
  PropertyVerdict v{
      PropertyKind::Safe, static_cast<int>(k), PropertyStatus::NotChecked, "", {}, ""};
  // The run with the lowest margin below zero (null: not finite).
  std::size_t worst = sw.runs.size(), violating = 0;
  double lowest = 0.0;
  for (std::size_t r = 0; r < sw.runs.size(); ++r) {
    const auto& m = sw.runs[r]["safe"][k]["worst_margin"];
    const double margin = m.is_null() ? -std::numeric_limits<double>::infinity() : m.get<double>();
    if (margin >= 0.0) continue;
    ++violating;
    if (worst == sw.runs.size() || margin < lowest) worst = r, lowest = margin;
  }
  const std::string n = std::to_string(sw.runs.size());
  if (worst == sw.runs.size()) {
    v.reason = "none of the " + n + " sweep runs leaves it (a sweep samples: it proves nothing)";
    return v;
  }
  const auto& point = sw.points[sw.runs[worst]["index"].get<std::size_t>()];
  const Replay rp = replay(sw.runner, point);
  const ir::Program& p = rp.program;
  const Trace& tr = rp.result.trace;
  const ir::CompiledExpr pred(p.verify->safe[k].predicate);
  for (std::size_t row = 0; row < tr.time.size(); ++row) {
    const auto nv = static_cast<std::size_t>(tr.nvars);
    const ir::EvalPoint at{std::span<const double>(tr.x.data() + row * nv, nv), {}, tr.node[row]};
    if (pred.eval(at) != 0.0) continue;
    v.status = PropertyStatus::Failed;
    v.node = p.node_name(tr.node[row]);
    v.witness = state_at(p, tr, row);
    v.reason = std::to_string(violating) + " of " + n + " sweep runs leave it; the run at " +
               point_text(sw.runner.axes(), point) +
               " is at t = " + analysis::format_number(tr.time[row]) + " s in node " + v.node +
               " in a state where it evaluates false (simulated)";
    details["counterexamples"].push_back(
        {{"property", "SAFE"},
         {"index", k},
         {"point", sw.runs[worst]["point"]},
         {"time", tr.time[row]},
         {"node", v.node},
         {"trajectory", trajectory(p, tr, row, s_.max_trajectory)}});
    return v;
  }
  v.reason = "a sweep run's margin went below zero (" + analysis::format_number(lowest) +
             ") but no simulated state of it evaluates the predicate false";
  return v;
}

PropertyVerdict SweepPass::reach(const Sweep& sw, std::size_t k, nlohmann::json& details) const {
  PropertyVerdict v{
      PropertyKind::Reach, static_cast<int>(k), PropertyStatus::NotChecked, "", {}, ""};
  const double horizon = *sw.runner.sim_options().horizon_s;
  std::size_t missed = 0, unfinished = 0;
  const nlohmann::json* first = nullptr;
  for (const auto& r : sw.runs) {
    if (r["reach"][k]["ok"].get<bool>()) continue;
    const double within = r["reach"][k]["within"].get<double>();
    // A counterexample only from a run that got to the deadline or stopped at End.
    const bool complete = r["result"] == "end" || (r["result"] == "horizon" && horizon >= within);
    if (!complete) {
      ++unfinished;
      continue;
    }
    ++missed;
    if (!first) first = &r;
  }
  const std::string n = std::to_string(sw.runs.size());
  if (!first) {
    v.reason = unfinished ? std::to_string(unfinished) + " of " + n +
                                " sweep runs stopped (Zeno, invariant, error or horizon) before "
                                "the deadline without reaching it"
                          : "every one of the " + n +
                                " sweep runs reaches it in time (a sweep samples: it proves "
                                "nothing)";
    return v;
  }
  const auto& point = sw.points[(*first)["index"].get<std::size_t>()];
  const ir::ReachProperty& goal = sw.runner.base_program().verify->reach[k];
  const Replay rp = replay(sw.runner, point, std::min(horizon, goal.within_s));
  const ir::Program& p = rp.program;
  const Result& r = rp.result;
  const double at = goal.node == ir::kEndNode
                        ? (r.t_end ? *r.t_end : std::numeric_limits<double>::quiet_NaN())
                        : r.first_entry_s[static_cast<std::size_t>(goal.node)];
  if (std::isfinite(at) && at <= goal.within_s) {
    v.reason = "a sweep run missed it, but its re-simulation reaches it in time";
    return v;
  }
  // The state at the deadline (or the last one, when the run stopped at End before it).
  const Trace& tr = r.trace;
  const std::size_t row = tr.time.size() - 1;
  v.status = PropertyStatus::Failed;
  v.node = p.node_name(tr.node[row]);
  v.witness = state_at(p, tr, row);
  v.reason = std::to_string(missed) + " of " + n + " sweep runs miss it; the run at " +
             point_text(sw.runner.axes(), point) + " " +
             (std::isfinite(at) ? "enters " + p.node_name(goal.node) +
                                      " only at t = " + analysis::format_number(at) + " s"
                                : "never enters " + p.node_name(goal.node)) +
             "; at t = " + analysis::format_number(tr.time[row]) + " s it is in node " + v.node +
             " (simulated)";
  details["counterexamples"].push_back({{"property", "REACH"},
                                        {"index", k},
                                        {"point", (*first)["point"]},
                                        {"time", tr.time[row]},
                                        {"node", v.node},
                                        {"trajectory", trajectory(p, tr, row, s_.max_trajectory)}});
  return v;
}

PropertyVerdict SweepPass::sweep_lines(const Sweep& sw) const {
  PropertyVerdict v{PropertyKind::Sweep, 0, PropertyStatus::NotChecked, "", {}, ""};
  std::size_t good = 0;
  std::ostringstream open;
  for (const auto& r : sw.runs) {
    const std::string cls = r["class"].get<std::string>();
    if (cls == "converged" || cls == "settled") {
      ++good;
      continue;
    }
    if (cls == "diverged" || cls == "zeno" || cls == "invariant_violation" || cls == "fault") {
      const auto& point = sw.points[r["index"].get<std::size_t>()];
      v.status = PropertyStatus::Failed;
      v.reason =
          "the run at " + point_text(sw.runner.axes(), point) + " is " + cls +
          (r["message"].get<std::string>().empty() ? "" : ": " + r["message"].get<std::string>());
      return v;
    }
    if (open.tellp() == 0)
      open << cls << " at "
           << point_text(sw.runner.axes(), sw.points[r["index"].get<std::size_t>()]);
  }
  const std::string n = std::to_string(sw.runs.size());
  if (good == sw.runs.size()) {
    v.status = PropertyStatus::Passed;
    v.reason = "every one of the " + n +
               " sweep runs converges to End or settles within the horizon (simulated at the "
               "sweep points only)";
  } else {
    v.reason = std::to_string(sw.runs.size() - good) + " of " + n +
               " sweep runs neither converge nor settle (e.g. " + open.str() + ")";
  }
  return v;
}

analysis::PassResult SweepPass::run(const analysis::AnalysisContext& ctx) const {
  analysis::PassResult out;
  out.pass = "simulation";
  const ir::Program& p = ctx.program;
  if (!p.verify || p.verify->sweeps.empty()) {
    out.summary.emplace_back("simulation: no SWEEP lines, nothing simulated");
    return out;
  }
  SweepOptions so;
  so.jobs = s_.jobs;
  so.sim.cycle_s = runtime_period_s(p);  // the runtime's cycle: a failure is a run of it
  // The INIT ranges get fewer grid points when the grid would pass max_points (the SWEEP
  // lines keep their STEPS: they are what the spec asks for).
  int init_steps = s_.init_steps;
  std::vector<Axis> axes = spec_axes(p, init_steps);
  auto grid_size = [](const std::vector<Axis>& ax) {
    double n = 1;
    for (const auto& a : ax) n *= a.steps;
    return n;
  };
  while (init_steps > 2 && grid_size(axes) > static_cast<double>(s_.max_points))
    axes = spec_axes(p, --init_steps);
  const auto points = sample(axes, Sampling::Grid, 0);
  std::unique_ptr<SweepRunner> runner;
  nlohmann::json runs;
  try {
    runner = std::make_unique<SweepRunner>(s_.spec, s_.compile, p, axes, so);
    runs = runner->run(points);
  } catch (const std::exception& e) {
    out.summary.push_back(std::string("simulation: the sweep did not run: ") + e.what());
    return out;
  }
  const Sweep sw{*runner, points, runs};
  nlohmann::json details = {{"runs", runs.size()},
                            {"cycle", so.sim.cycle_s},
                            {"summary", summarize(axes, Sampling::Grid, runs)},
                            {"counterexamples", nlohmann::json::array()}};
  for (std::size_t k = 0; k < p.verify->safe.size(); ++k)
    out.properties.push_back(safe(sw, k, details));
  for (std::size_t k = 0; k < p.verify->reach.size(); ++k)
    out.properties.push_back(reach(sw, k, details));
  const PropertyVerdict lines = sweep_lines(sw);
  for (std::size_t k = 0; k < p.verify->sweeps.size(); ++k) {
    out.properties.push_back(lines);
    out.properties.back().index = static_cast<int>(k);
  }
  std::ostringstream line;
  line << "simulation: " << runs.size() << " sweep runs over";
  for (const auto& a : axes) line << " " << a.name;
  if (init_steps != s_.init_steps) line << " (" << init_steps << " points per INIT range)";
  if (so.sim.cycle_s > 0.0)
    line << ", sampled at " << 1.0 / so.sim.cycle_s << " Hz";
  else
    line << ", continuous time";
  line << ":";
  for (const auto& [cls, count] : details["summary"]["classes"].items())
    if (count.get<int>() > 0) line << " " << cls << "=" << count.get<int>();
  out.summary.push_back(line.str());
  out.summary.push_back(path_line(details["summary"]["paths"], runs.size()));
  out.details = std::move(details);
  return out;
}

}  // namespace

std::unique_ptr<analysis::Pass> make_sweep_pass(SweepPassSettings settings) {
  return std::make_unique<SweepPass>(std::move(settings));
}

}  // namespace mmca::simulation
