// Robot sweeps (robot_sweep.hpp): one `mmca run` of the simulated robot per grid point.
#include "mmca/tools/robot_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "mmca/plot/plot.hpp"
#include "mmca/runtime/session.hpp"
#include "mmca/sim/run_setup.hpp"
#include "mmca/simulation/setup.hpp"
#include "mmca/simulation/sweep.hpp"

namespace mmca::tools {

namespace {

struct AxisInfo {
  const char* name;
  const char* label;
  const char* unit;
  std::vector<std::string> levels;  // categorical: the allowed levels
};

const std::vector<AxisInfo>& known_axes() {
  static const std::vector<AxisInfo> axes = {
      {"run.speed", "base speed", "m/s", {}},
      {"run.odometry_delay", "odometry delay", "s", {}},
      {"run.odometry_rate", "odometry rate", "Hz", {}},
      {"run.estimator", "estimator", "", {"none", "predict", "kalman"}},
      {"run.scenario", "scenario", "", {"translate", "rotate"}},
  };
  return axes;
}

const AxisInfo& info(const std::string& name) {
  for (const auto& a : known_axes())
    if (name == a.name) return a;
  std::string known;
  for (const auto& a : known_axes()) known += std::string(known.empty() ? "" : ", ") + a.name;
  throw std::invalid_argument("no robot axis '" + name + "' (the robot axes are: " + known + ")");
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t p; (p = s.find(sep, start)) != std::string::npos; start = p + 1)
    out.push_back(s.substr(start, p - start));
  out.push_back(s.substr(start));
  return out;
}

// The coordinates of grid point `index` (the last axis fastest).
std::vector<std::size_t> coords(const std::vector<RobotAxis>& axes, std::size_t index) {
  std::vector<std::size_t> c(axes.size(), 0);
  for (std::size_t a = axes.size(); a-- > 0;) {
    c[a] = index % axes[a].size();
    index /= axes[a].size();
  }
  return c;
}

nlohmann::json run_point(const std::shared_ptr<const ir::Program>& program,
                         const std::vector<RobotAxis>& axes, const RobotSweepOptions& o,
                         std::size_t index) {
  const auto c = coords(axes, index);
  sim::RunScenario sc;
  sc.scenario = o.scenario;
  nlohmann::json point = nlohmann::json::object();
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const RobotAxis& ax = axes[a];
    if (ax.categorical()) {
      const std::string& level = ax.levels[c[a]];
      point[ax.name] = level;
      (ax.name == "run.estimator" ? sc.estimator : sc.scenario) = level;
      continue;
    }
    const double v = ax.values[c[a]];
    point[ax.name] = v;
    if (ax.name == "run.speed") sc.speed = v;
    if (ax.name == "run.odometry_delay") sc.odometry_delay_s = v;
    if (ax.name == "run.odometry_rate") sc.odometry_rate_hz = v;
  }
  runtime::SessionOptions so;
  so.backend = "sim";
  so.engine.mode = runtime::ClockMode::Simulated;
  so.interface_options = sim::interface_options(sc, {});
  so.automaton.name = std::filesystem::path(o.spec).filename().string();
  sim::add_estimator_options(so.automaton, sc, so.interface_options);
  std::unique_ptr<runtime::Session> session;
  try {
    session = std::make_unique<runtime::Session>(program, so);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("the spec does not run on the simulated robot: ") +
                                e.what());
  }
  const double duration =
      o.duration_s > 0.0 ? o.duration_s : sim::default_duration_s(session->interface(), sc);
  const runtime::RunResult r = session->run(duration);
  const sim::Deviation dev = sim::end_effector_deviation(session->trace());
  if (!dev.available)
    throw std::invalid_argument("the interface reports no end-effector (ee_x): no deviation");
  const auto& trace = session->trace();
  return {{"index", index},
          {"point", point},
          {"stop_reason", runtime::stop_reason_name(r.reason)},
          {"end_time_s", r.t_end_s},
          {"final_node", trace.empty() ? "" : session->node_name(trace.record(trace.size() - 1))},
          {"peak_deviation_mm", dev.peak_mm},
          {"peak_deviation_t_s", dev.peak_t_s},
          {"rms_deviation_mm", dev.rms_mm}};
}

std::string joined(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (const auto& k : items) {
    if (!out.empty()) out += sep;
    out += k;
  }
  return out;
}

// "--axis TEXT: 'LEVEL' WHAT": a level of a categorical axis that cannot be taken.
std::invalid_argument bad_level(const std::string& text, const std::string& level,
                                const std::string& what) {
  return std::invalid_argument("--axis " + text + ": '" + level + "' " + what);
}

}  // namespace

bool is_robot_axis(const std::string& text) {
  return text.rfind("run.", 0) == 0;
}

RobotAxis parse_robot_axis(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw std::invalid_argument("--axis " + text + ": expected run.NAME=lo:hi:n or run.NAME=a,b");
  RobotAxis ax;
  ax.name = text.substr(0, eq);
  const AxisInfo& in = info(ax.name);
  ax.unit = in.unit;
  const std::string spec = text.substr(eq + 1);
  if (!in.levels.empty()) {
    for (const auto& l : split(spec, ',')) {
      if (std::find(in.levels.begin(), in.levels.end(), l) == in.levels.end())
        throw bad_level(text, l, "is not one of " + joined(in.levels, ", "));
      if (std::find(ax.levels.begin(), ax.levels.end(), l) != ax.levels.end())
        throw bad_level(text, l, "twice");
      ax.levels.push_back(l);
    }
    return ax;
  }
  const auto parts = split(spec, ':');
  if (parts.size() != 3) throw std::invalid_argument("--axis " + text + ": expected lo:hi:n");
  const double lo = simulation::parse_number(parts[0], "--axis " + text),
               hi = simulation::parse_number(parts[1], "--axis " + text);
  const double n = simulation::parse_number(parts[2], "--axis " + text);
  if (n < 1 || n > 10000 || std::nearbyint(n) != n)
    throw std::invalid_argument("--axis " + text + ": n must be an integer from 1 to 10000");
  if (hi < lo) throw std::invalid_argument("--axis " + text + ": hi < lo");
  const bool delay = ax.name == "run.odometry_delay";
  if (delay ? lo < 0.0 : lo <= 0.0)
    throw std::invalid_argument("--axis " + text + ": " + ax.name + " must be " +
                                (delay ? "non-negative" : "positive"));
  const auto steps = static_cast<int>(n);
  for (int k = 0; k < steps; ++k)
    ax.values.push_back(simulation::grid_point(lo, hi, static_cast<std::size_t>(k),
                                               static_cast<std::size_t>(steps)));
  return ax;
}

nlohmann::json run_robot_sweep(std::shared_ptr<const ir::Program> program,
                               const std::vector<RobotAxis>& axes, const RobotSweepOptions& options,
                               int rank, int ranks) {
  std::size_t total = 1;
  for (const auto& a : axes) total *= a.size();
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < total; ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(ranks)) == rank) mine.push_back(i);
  std::vector<nlohmann::json> records(mine.size());
  simulation::parallel_for<int>(
      mine.size(), options.jobs, [] { return 0; },
      [&](int&, std::size_t k) { records[k] = run_point(program, axes, options, mine[k]); },
      options.progress, options.stop);
  nlohmann::json out = nlohmann::json::array();
  for (auto& r : records) out.push_back(std::move(r));
  return out;
}

nlohmann::json robot_summary(const std::vector<RobotAxis>& axes, const nlohmann::json& runs) {
  nlohmann::json s = {{"runs", runs.size()}};
  const nlohmann::json* worst = nullptr;
  for (const auto& r : runs)
    if (!worst ||
        r["peak_deviation_mm"].get<double>() > (*worst)["peak_deviation_mm"].get<double>())
      worst = &r;
  s["worst"] = worst ? nlohmann::json{{"index", (*worst)["index"]},
                                      {"point", (*worst)["point"]},
                                      {"peak_deviation_mm", (*worst)["peak_deviation_mm"]}}
                     : nlohmann::json(nullptr);
  nlohmann::json levels = nlohmann::json::object();
  for (const auto& a : axes) {
    if (!a.categorical()) continue;
    for (const auto& l : a.levels) {
      double peak = 0.0, sum = 0.0;
      std::size_t count = 0;
      for (const auto& r : runs) {
        if (r["point"][a.name] != l) continue;
        peak = std::max(peak, r["peak_deviation_mm"].get<double>());
        sum += r["peak_deviation_mm"].get<double>();
        ++count;
      }
      levels[a.name][l] = {{"worst_peak_mm", peak},
                           {"mean_peak_mm", count ? sum / static_cast<double>(count) : 0.0}};
    }
  }
  s["levels"] = levels;
  return s;
}

namespace {

// Fixed axis ranges: the cells' outer edges (the worst-case marker must not widen them).
void cell_edges(plot::Axis& a, const std::vector<double>& v) {
  const double half = v.size() > 1 ? 0.5 * (v[1] - v[0]) : 0.5;
  a.min = v.front() - half;
  a.max = v.back() + half;
}

// An empty heat map of the peak deviation over ax (and ay), titled by its panel key.
plot::Chart map_panel(const std::string& key, const RobotAxis& ax, const RobotAxis* ay) {
  plot::Chart c;
  c.title = key.empty() ? "peak end-effector deviation" : key;
  const AxisInfo& ix = info(ax.name);
  c.x = plot::axis(ix.label, ax.unit);
  c.y = ay ? plot::axis(info(ay->name).label, ay->unit) : plot::axis("", "");
  plot::HeatMap h;
  h.x = ax.values;
  h.y = ay ? ay->values : std::vector<double>{0.0};
  h.values.assign(h.x.size() * h.y.size(), NAN);
  h.label = "peak deviation (mm)";
  cell_edges(c.x, h.x);
  cell_edges(c.y, h.y);
  c.heatmap = h;
  c.width = 640;
  c.legend = false;
  c.height = 300;
  return c;
}

// One run's cell of the map; the worst run is also a red dot, named in the title (the panels
// need no legend).
void put_run(plot::Chart& c, const nlohmann::json& r, const RobotAxis& ax, const RobotAxis* ay,
             bool is_worst) {
  const double x = r["point"][ax.name].get<double>();
  const double y = ay ? r["point"][ay->name].get<double>() : 0.0;
  const auto i = static_cast<std::size_t>(std::find(c.heatmap->x.begin(), c.heatmap->x.end(), x) -
                                          c.heatmap->x.begin());
  const auto j = static_cast<std::size_t>(std::find(c.heatmap->y.begin(), c.heatmap->y.end(), y) -
                                          c.heatmap->y.begin());
  if (i < c.heatmap->x.size() && j < c.heatmap->y.size())
    c.heatmap->values[j * c.heatmap->x.size() + i] = r["peak_deviation_mm"].get<double>();
  if (is_worst) {
    c.series.push_back(plot::scatter("worst case", {x}, {y}, "#d62728", 7.0));
    char label[96];
    std::snprintf(label, sizeof label, "; red dot: the worst case, %.1f mm",
                  r["peak_deviation_mm"].get<double>());
    c.title += label;
  }
}

// The panel's range of peaks, in its title before the red dot's note.
void title_peak_range(plot::Chart& c) {
  double lo = INFINITY, hi = -INFINITY;
  for (double v : c.heatmap->values)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  char range[64];
  std::snprintf(range, sizeof range, " (peak %.1f to %.1f mm", lo, hi);
  const auto note = c.title.find("; red dot");
  c.title.insert(note == std::string::npos ? c.title.size() : note, range);
  c.title += ")";
}

}  // namespace

std::string robot_map_svg(const std::string& title, const std::vector<RobotAxis>& axes,
                          const nlohmann::json& runs) {
  std::vector<std::size_t> numeric, other;
  for (std::size_t a = 0; a < axes.size(); ++a)
    (axes[a].categorical() || numeric.size() == 2 ? other : numeric).push_back(a);
  if (numeric.empty() || runs.empty()) return "";
  const RobotAxis& ax = axes[numeric[0]];
  const RobotAxis* ay = numeric.size() > 1 ? &axes[numeric[1]] : nullptr;
  const nlohmann::json* worst = nullptr;
  for (const auto& r : runs)
    if (!worst ||
        r["peak_deviation_mm"].get<double>() > (*worst)["peak_deviation_mm"].get<double>())
      worst = &r;
  // One panel per combination of the other axes' values, in grid order.
  std::map<std::string, plot::Chart> panels;
  std::vector<std::string> order;
  auto key_of = [&](const nlohmann::json& r) {
    std::string k;
    for (std::size_t a : other)
      k += (k.empty() ? "" : ", ") + axes[a].name.substr(4) + " = " +
           (axes[a].categorical() ? r["point"][axes[a].name].get<std::string>()
                                  : r["point"][axes[a].name].dump());
    return k;
  };
  for (const auto& r : runs) {
    const std::string k = key_of(r);
    auto [it, fresh] = panels.try_emplace(k);
    if (fresh) {
      order.push_back(k);
      it->second = map_panel(k, ax, ay);
    }
    put_run(it->second, r, ax, ay, &r == worst);
  }
  plot::Figure f;
  f.title = title;
  for (const auto& k : order) {
    plot::Chart& c = panels[k];
    title_peak_range(c);
    f.panels.push_back(std::move(c));
  }
  return plot::to_svg(f);
}

}  // namespace mmca::tools
