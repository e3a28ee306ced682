#include "mmca/simulation/report.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "mmca/ir/program_names.hpp"
#include "mmca/simulation/setup.hpp"

namespace mmca::simulation {

namespace {
nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json to_json(const ir::Program& p, const Result& r,
                       const std::vector<std::string>& safe_labels) {
  nlohmann::json j;
  j["result"] = outcome_name(r.outcome);
  j["message"] = r.message;
  j["t_end"] = r.t_end ? nlohmann::json(*r.t_end) : nlohmann::json(nullptr);
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : r.events) {
    const auto& from = p.nodes[static_cast<std::size_t>(e.from)];
    events.push_back(
        {{"time", e.time_s},
         {"from", from.name},
         {"to", e.ignored || e.fault ? nlohmann::json(nullptr) : nlohmann::json(p.node_name(e.to))},
         {"event", e.event >= 0
                       ? nlohmann::json(from.events[static_cast<std::size_t>(e.event)].name)
                       : nlohmann::json(nullptr)},
         {"scheduled", e.scheduled},
         {"ignored", e.ignored},
         {"fault", e.fault}});
  }
  j["events"] = events;
  nlohmann::json state = nlohmann::json::object();
  for (std::size_t v = 0; v < p.variables.size() && v < r.x.size(); ++v)
    state[p.variables[v].name] = number_or_null(r.x[v]);
  j["final"] = {{"node", p.node_name(r.node)}, {"time", r.time_s}, {"state", state}};
  j["stats"] = {{"steps", r.stats.steps},
                {"rhs_evals", r.stats.rhs_evals},
                {"root_evals", r.stats.root_evals},
                {"jac_evals", r.stats.jac_evals},
                {"jumps", r.stats.jumps},
                {"stiff_switch", r.stiff_switch_s ? nlohmann::json(*r.stiff_switch_s) : nullptr}};
  nlohmann::json cycle = nlohmann::json::array();
  for (int n : r.zeno_cycle) cycle.push_back(p.node_name(n));
  j["zeno_cycle"] = cycle;
  if (r.outcome == Outcome::InvariantViolation) {
    nlohmann::json vars = nlohmann::json::array();
    for (int v : r.violated_vars) vars.push_back(p.variables[static_cast<std::size_t>(v)].name);
    j["violation"] = {{"invariant", r.violated}, {"variables", vars}};
  } else {
    j["violation"] = nullptr;
  }
  nlohmann::json safe = nlohmann::json::array();
  for (std::size_t m = 0; m < r.monitors.size(); ++m) {
    const auto& mr = r.monitors[m];
    const std::string label = m < safe_labels.size() && !safe_labels[m].empty()
                                  ? safe_labels[m]
                                  : "SAFE #" + std::to_string(m + 1);
    safe.push_back({{"label", label},
                    {"worst_margin", number_or_null(mr.worst_margin)},
                    {"worst_time", mr.worst_time_s},
                    {"first_violation", mr.first_violation_s ? nlohmann::json(*mr.first_violation_s)
                                                             : nlohmann::json(nullptr)}});
  }
  j["safe"] = safe;
  return j;
}

std::string trace_csv(const ir::Program& p, const Result& r) {
  std::ostringstream o;
  o << std::setprecision(12) << "t,node";
  for (const auto& v : p.variables) o << "," << v.name;
  o << "\n";
  const auto n = static_cast<std::size_t>(r.trace.nvars);
  for (std::size_t k = 0; k < r.trace.time.size(); ++k) {
    o << r.trace.time[k] << "," << p.node_name(r.trace.node[k]);
    for (std::size_t v = 0; v < n; ++v) o << "," << r.trace.x[k * n + v];
    o << "\n";
  }
  return o.str();
}

std::pair<std::vector<ir::Expr>, std::vector<std::string>> safe_monitors(const ir::Program& p) {
  std::pair<std::vector<ir::Expr>, std::vector<std::string>> out;
  if (!p.verify) return out;
  const ir::ProgramNames names(p);
  for (const auto& s : p.verify->safe) {
    out.first.push_back(s.predicate);
    out.second.push_back(s.label.empty() ? ir::to_string(s.predicate, names.all()) : s.label);
  }
  return out;
}

compiler::CompileResult compile_with_params(
    const std::string& path, compiler::Options options,
    const std::vector<std::pair<std::string, double>>& params) {
  options.param_overrides.clear();
  compiler::CompileResult first = compiler::compile_file(path, options);
  if (!first.program || params.empty()) return first;
  for (const auto& [name, value] : params)
    options.param_overrides.push_back(check_param(*first.program, name, value));
  return compiler::compile_file(path, options);
}

}  // namespace mmca::simulation
