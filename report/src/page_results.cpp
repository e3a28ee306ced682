// The sections fed by the other commands: properties (verify, reach, simulate, sweep),
// reach-set projections, the sweep's stability map and the time line of a run or simulation.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "mmca/plot/plot.hpp"
#include "page_parts.hpp"

namespace mmca::report {
namespace {

std::string badge(const std::string& verdict) {
  return "<span class=\"verdict " + esc(verdict) + "\">" + esc(verdict) + "</span>";
}

std::string how_reach(const std::string& spec) {
  return "Run " + code("mmca reach " + spec + " --format json > reach.json") + " and pass " +
         code("--from reach.json") + ", or " + code("mmca report " + spec + " --reach") + ".";
}

}  // namespace

std::string section_properties(const PageInput& in) {
  std::ostringstream o;
  o << "<section id=\"properties\"><h2>Properties</h2>\n";
  if (!in.verify && !in.reach) {
    o << missing("the properties' verdicts.",
                 "Run " + code("mmca verify " + in.spec + " --format json > verify.json") +
                     " and pass " + code("--from verify.json") + ".");
    o << "</section>\n";
    return o.str();
  }
  // One row per property: (kind, index) as verify and reach number them.
  struct Row {
    std::string text, verify, verify_reason, reach, reach_reason;
  };
  std::map<std::pair<std::string, int>, Row> rows;
  if (in.verify) {
    for (const auto& p : array_of(*in.verify, "properties")) {
      Row& r = rows[{str(p, "property", "?"), p.value("index", 0)}];
      r.text = str(p, "text", "");
      r.verify = str(p, "status", "not_checked");
      r.verify_reason = str(p, "reason", "");
    }
  }
  if (in.reach) {
    for (const auto& p : array_of(*in.reach, "properties")) {
      Row& r = rows[{str(p, "kind", "?"), p.value("index", 0)}];
      if (r.text.empty()) r.text = str(p, "kind", "") + " " + str(p, "label", "");
      r.reach = str(p, "verdict", "unknown");
      r.reach_reason = str(p, "reason", "");
      if (p.contains("time") && !p["time"].is_null())
        r.reach_reason += " (t = " + p["time"].dump() + " s)";
    }
  }
  o << "<table class=\"properties\"><tr><th>property</th><th>verify</th><th>reach</th></tr>\n";
  for (const auto& [key, r] : rows) {
    o << "<tr data-kind=\"" << esc(key.first) << "\"><td>" << esc(r.text) << "</td><td>"
      << (r.verify.empty() ? "—" : badge(r.verify) + " " + esc(r.verify_reason)) << "</td><td>"
      << (r.reach.empty() ? (in.reach ? "—" : "not run")
                          : badge(r.reach) + " " + esc(r.reach_reason))
      << "</td></tr>\n";
  }
  o << "</table>\n";
  if (!in.reach) o << missing("the reachability verdicts.", how_reach(in.spec));
  if (in.simulate) {
    o << "<h3>Simulated SAFE margins (one run: evidence, not a proof)</h3><table><tr>"
         "<th>property</th><th>worst margin</th><th>at t (s)</th><th>first violation</th></tr>";
    for (const auto& s : array_of(*in.simulate, "safe")) {
      o << "<tr><td>" << esc(str(s, "label", "")) << "</td><td>" << esc(str(s, "worst_margin", "—"))
        << "</td><td>" << esc(str(s, "worst_time", "—")) << "</td><td>"
        << esc(str(s, "first_violation", "none")) << "</td></tr>";
    }
    o << "</table>\n";
  }
  o << "</section>\n";
  return o.str();
}

namespace {

// Bounding boxes of each node's reach set, in the plane of variables (vx, vy).
std::string reach_boxes(const nlohmann::json& nodes, const std::string& vx, const std::string& vy) {
  plot::Chart c;
  c.title = "Reach set per node: box hull, " + vx + " vs " + vy;
  c.x = plot::axis(vx);
  c.y = plot::axis(vy);
  c.height = 360;
  for (const auto& [name, n] : nodes.items()) {
    const auto& b = object_of(n, "bounds");
    if (!b.contains(vx) || !b.contains(vy)) continue;
    const double x0 = b[vx][0], x1 = b[vx][1], y0 = b[vy][0], y1 = b[vy][1];
    auto p = plot::polygon(name, {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
    p.tooltip = name + ": ";
    p.tooltip.append(vx).append(" in [" + std::to_string(x0) + ", " + std::to_string(x1) + "], ");
    p.tooltip.append(vy).append(" in [" + std::to_string(y0) + ", " + std::to_string(y1) + "]");
    p.opacity = 0.25;
    c.polygons.push_back(std::move(p));
  }
  return c.polygons.empty() ? "" : figure(plot::to_svg(c));
}

// Projections the reach JSON may carry: [{"x", "y", "polygons": [{"node", "points": [[x,y]..]}]}].
std::string reach_projection(const nlohmann::json& pr) {
  plot::Chart c;
  c.title = "Flowpipe projection: " + str(pr, "y", "y") + " over " + str(pr, "x", "x");
  c.x = plot::axis(str(pr, "x", "x"), str(pr, "x_unit", ""));
  c.y = plot::axis(str(pr, "y", "y"), str(pr, "y_unit", ""));
  std::map<std::string, std::string> colors;
  for (const auto& poly : array_of(pr, "polygons")) {
    std::vector<plot::Point> pts;
    for (const auto& q : array_of(poly, "points"))
      if (q.is_array() && q.size() >= 2 && q[0].is_number() && q[1].is_number())
        pts.push_back({q[0].get<double>(), q[1].get<double>()});
    const std::string node = str(poly, "node", "");
    if (!colors.count(node)) colors[node] = plot::palette(colors.size());
    c.polygons.push_back(plot::polygon(node, std::move(pts), colors[node]));
  }
  return figure(plot::to_svg(c));
}

}  // namespace

std::string section_reach(const PageInput& in) {
  std::ostringstream o;
  o << "<section id=\"reach\"><h2>Reach sets</h2>\n";
  if (!in.reach) {
    o << missing("the reach-set projections.", how_reach(in.spec)) << "</section>\n";
    return o.str();
  }
  const auto& r = *in.reach;
  if (r.contains("stats")) {
    const auto& s = r["stats"];
    o << "<p>" << esc(str(s, "segments", "?")) << " segments, " << esc(str(s, "jumps", "?"))
      << " jumps, " << esc(str(s, "seconds", "?"))
      << " s; complete: " << esc(str(s, "complete", "?")) << ".</p>\n";
  }
  for (const auto& pr : array_of(r, "projections")) o << reach_projection(pr);
  if (!array_of(r, "projections").empty())
    o << "<p class=\"caption\">Each polygon is the convex hull of the projections of a run of "
         "consecutive flowpipe segments of one node: together they contain every state the "
         "automaton can reach (an over-approximation; a point inside is not necessarily "
         "reachable). Where the analysis stopped at a set it had already explored (a fixpoint), "
         "a time axis shows only the explored stretch of time.</p>\n";
  const auto& nodes = object_of(r, "nodes");
  std::vector<std::string> vars;
  for (const auto& [name, n] : nodes.items()) {
    for (const auto& [v, range] : object_of(n, "bounds").items())
      if (v != "t" && std::find(vars.begin(), vars.end(), v) == vars.end()) vars.push_back(v);
  }
  if (array_of(r, "projections").empty()) {  // a reach document without segments: boxes
    for (std::size_t k = 0; k + 1 < vars.size() && k < 6; k += 2)
      o << reach_boxes(nodes, vars[k], vars[k + 1]);
  }
  if (!nodes.empty()) {
    o << "<table><tr><th>node</th><th>segments</th><th>bounds</th></tr>";
    for (const auto& [name, n] : nodes.items()) {
      o << "<tr><td>" << esc(name) << "</td><td>" << esc(str(n, "segments", "")) << "</td><td>"
        << esc(object_of(n, "bounds").dump()) << "</td></tr>";
    }
    o << "</table>\n";
  }
  o << "</section>\n";
  return o.str();
}

namespace {

// The run classes of a simulation sweep (docs/simulation.md) in the order and colours of
// `mmca sweep --plot`'s stability map.
const std::vector<std::string> kClasses = {
    "converged",           "settled", "oscillating", "drifting", "diverged", "zeno",
    "invariant_violation", "error",   "fault"};
const std::vector<std::string> kClassColors = {"#2ca02c", "#98df8a", "#ff7f0e",
                                               "#ffbb78", "#d62728", "#9467bd",
                                               "#8c564b", "#7f7f7f", "#e377c2"};

// One plotted sweep axis: numbers as they are, levels (strings) as their index with named ticks.
struct SweepAxis {
  std::string name;
  std::vector<double> at;     // per run
  std::vector<double> cells;  // distinct values, ascending
  std::vector<std::string> levels;
};

SweepAxis sweep_axis(const nlohmann::json& runs, const std::string& name) {
  SweepAxis a;
  a.name = name;
  for (const auto& r : runs) {
    const auto& v = object_of(r, "point").value(name, nlohmann::json());
    double x = NAN;
    if (v.is_number()) {
      x = v.get<double>();
    } else if (v.is_string()) {
      auto it = std::find(a.levels.begin(), a.levels.end(), v.get<std::string>());
      if (it == a.levels.end()) it = a.levels.insert(a.levels.end(), v.get<std::string>());
      x = static_cast<double>(it - a.levels.begin());
    }
    a.at.push_back(x);
    if (std::isfinite(x) && std::find(a.cells.begin(), a.cells.end(), x) == a.cells.end())
      a.cells.push_back(x);
  }
  std::sort(a.cells.begin(), a.cells.end());
  return a;
}

plot::Axis chart_axis(const SweepAxis& a) {
  plot::Axis ax = plot::axis(a.name);
  for (std::size_t k = 0; k < a.levels.size(); ++k)
    ax.ticks.push_back({static_cast<double>(k), a.levels[k]});
  return ax;
}

}  // namespace

namespace {

// Per run: its class index (a simulation sweep) or its peak deviation in mm (a robot sweep).
std::vector<double> run_values(const nlohmann::json& runs, bool robot) {
  std::vector<double> value;
  for (const auto& r : runs) {
    if (robot) {
      value.push_back(r.value("peak_deviation_mm", NAN));
    } else {
      const auto it = std::find(kClasses.begin(), kClasses.end(), str(r, "class", ""));
      value.push_back(it == kClasses.end() ? NAN : static_cast<double>(it - kClasses.begin()));
    }
  }
  return value;
}

// A full grid as cells: the class a cell's runs share, else "mixed" (a robot sweep: the worst
// peak over the cell's runs).
plot::HeatMap sweep_heatmap(const std::vector<std::vector<double>>& cell, const SweepAxis& ax,
                            const SweepAxis& ay, bool robot) {
  plot::HeatMap h;
  h.x = ax.cells;
  h.y = ay.cells;
  for (const auto& v : cell) {
    const bool same = std::all_of(v.begin(), v.end(), [&](double w) { return w == v[0]; });
    h.values.push_back(robot  ? *std::max_element(v.begin(), v.end())
                       : same ? v[0]
                              : static_cast<double>(kClasses.size()));
  }
  h.label = robot ? "peak deviation (mm)" : "";
  if (!robot) {
    h.categories = kClasses, h.colors = kClassColors;
    h.categories.emplace_back("mixed");
    h.colors.emplace_back("#c7c7c7");
  }
  return h;
}

// Scattered samples: one dot series per class (or one of every run for a robot sweep).
void scatter_runs(plot::Chart& c, std::size_t n_runs, const std::vector<double>& value,
                  const SweepAxis& ax, const SweepAxis& ay, bool two_axes, bool robot) {
  for (std::size_t cls = 0; cls < (robot ? 1 : kClasses.size()); ++cls) {
    std::vector<double> x, y;
    for (std::size_t k = 0; k < n_runs; ++k) {
      if (!robot && value[k] != static_cast<double>(cls)) continue;
      x.push_back(ax.at[k]);
      y.push_back(two_axes ? ay.at[k] : 0.0);
    }
    if (!x.empty())
      c.series.push_back(plot::scatter(robot ? "runs" : kClasses[cls], std::move(x), std::move(y),
                                       robot ? "" : kClassColors[cls]));
  }
}

}  // namespace

// The map of a `mmca sweep --format json` document (schema: docs/simulation.md): every run at
// its point in the first two axes (one axis: a single row), coloured by its class (a
// simulation sweep) or by its peak end-effector deviation (a robot sweep, "kind": "robot").
// A full grid is drawn as cells, any other sampling as dots.
std::string section_sweep(const PageInput& in) {
  std::ostringstream o;
  o << "<section id=\"sweep\"><h2>Stability map</h2>\n";
  const auto* doc = in.sweep ? &*in.sweep : nullptr;
  const auto& runs = doc ? array_of(*doc, "runs") : array_of(nlohmann::json(), "runs");
  const auto& axes = doc ? array_of(*doc, "axes") : runs;
  if (!doc || runs.empty() || axes.empty()) {
    o << missing("the sweep's stability map.",
                 "Run " + code("mmca sweep " + in.spec + " --format json > sweep.json") +
                     " and pass " + code("--from sweep.json") + ", or " +
                     code("mmca report " + in.spec + " --sweep") + ".");
    o << "</section>\n";
    return o.str();
  }
  const bool robot = str(*doc, "kind", "") == "robot";
  const SweepAxis ax = sweep_axis(runs, str(axes[0], "name", ""));
  const SweepAxis ay =
      axes.size() > 1 ? sweep_axis(runs, str(axes[1], "name", "")) : SweepAxis{"", {}, {0.0}, {}};
  const std::vector<double> value = run_values(runs, robot);
  plot::Chart c;
  c.title = (robot ? "Peak end-effector deviation, " : "Run class, ") +
            std::to_string(runs.size()) + " runs (" + str(*doc, "sampling", "grid") + ")";
  c.x = chart_axis(ax);
  c.y = axes.size() > 1 ? chart_axis(ay) : plot::axis("");
  const std::size_t nx = ax.cells.size(), ny = ay.cells.size();
  // A grid over the first two axes: every cell has the same number of runs (the other axes'
  // product). A cell shows the class its runs share, else "mixed" (a robot sweep: the worst
  // peak over the cell's runs).
  std::vector<std::vector<double>> cell(nx * ny);
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto i = std::find(ax.cells.begin(), ax.cells.end(), ax.at[k]) - ax.cells.begin();
    const double yk = axes.size() > 1 ? ay.at[k] : 0.0;
    const auto j = std::find(ay.cells.begin(), ay.cells.end(), yk) - ay.cells.begin();
    if (i < static_cast<long>(nx) && j < static_cast<long>(ny))
      cell[static_cast<std::size_t>(j) * nx + static_cast<std::size_t>(i)].push_back(value[k]);
  }
  const bool grid = nx * ny > 0 && runs.size() % (nx * ny) == 0 &&
                    std::all_of(cell.begin(), cell.end(),
                                [&](const auto& v) { return v.size() == runs.size() / (nx * ny); });
  if (grid)
    c.heatmap = sweep_heatmap(cell, ax, ay, robot);
  else
    scatter_runs(c, runs.size(), value, ax, ay, axes.size() > 1, robot);
  o << figure(plot::to_svg(c));
  if (axes.size() > 2)
    o << "<p class=\"caption\">The sweep has " << axes.size()
      << " axes; the map shows the first two"
      << (!grid   ? "."
          : robot ? "; a cell shows the worst peak over the other axes."
                  : "; a cell shows the class all its runs share over the other "
                    "axes, else \"mixed\".")
      << "</p>\n";
  o << "</section>\n";
  return o.str();
}

}  // namespace mmca::report
