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
    p.tooltip = name + ": " + vx + " in [" + std::to_string(x0) + ", " + std::to_string(x1) +
                "], " + vy + " in [" + std::to_string(y0) + ", " + std::to_string(y1) + "]";
    p.opacity = 0.25;
    c.polygons.push_back(std::move(p));
  }
  return c.polygons.empty() ? "" : figure(plot::to_svg(c));
}

// Projections the reach JSON may carry: [{"x", "y", "polygons": [{"node", "points": [[x,y]..]}]}].
std::string reach_projection(const nlohmann::json& pr) {
  plot::Chart c;
  c.title = "Flowpipe projection: " + str(pr, "x", "x") + " vs " + str(pr, "y", "y");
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
  const auto& nodes = object_of(r, "nodes");
  std::vector<std::string> vars;
  for (const auto& [name, n] : nodes.items()) {
    for (const auto& [v, range] : object_of(n, "bounds").items())
      if (v != "t" && std::find(vars.begin(), vars.end(), v) == vars.end()) vars.push_back(v);
  }
  for (std::size_t k = 0; k + 1 < vars.size() && k < 6; k += 2)
    o << reach_boxes(nodes, vars[k], vars[k + 1]);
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

std::string section_sweep(const PageInput& in) {
  std::ostringstream o;
  o << "<section id=\"sweep\"><h2>Stability map</h2>\n";
  const auto* doc = in.sweep ? &*in.sweep : nullptr;
  if (!doc || !doc->contains("map")) {
    o << missing("the sweep's stability map.",
                 "Run " + code("mmca sweep " + in.spec + " --format json > sweep.json") +
                     " and pass " + code("--from sweep.json") + ", or " +
                     code("mmca report " + in.spec + " --sweep") + ".");
    o << "</section>\n";
    return o.str();
  }
  // "map": {"x": {"name", "unit", "values"}, "y": {...} (optional), "values": [ny*nx],
  //         "label", "categories": [...] (optional), "colors": [...] (optional)}
  const auto& m = (*doc)["map"];
  plot::HeatMap h;
  auto axis_of = [&](const char* k, plot::Axis& a, std::vector<double>& centres) {
    const auto& ax = m.value(k, nlohmann::json::object());
    a = plot::axis(str(ax, "name", ""), str(ax, "unit", ""));
    for (const auto& v : array_of(ax, "values"))
      if (v.is_number()) centres.push_back(v.get<double>());
  };
  plot::Chart c;
  c.title = "Stability map";
  axis_of("x", c.x, h.x);
  axis_of("y", c.y, h.y);
  if (h.y.empty()) h.y = {0.0};
  for (const auto& v : array_of(m, "values"))
    h.values.push_back(v.is_number() ? v.get<double>() : NAN);
  h.label = str(m, "label", "");
  for (const auto& s : array_of(m, "categories")) h.categories.push_back(s);
  for (const auto& s : array_of(m, "colors")) h.colors.push_back(s);
  c.heatmap = h;
  o << figure(plot::to_svg(c)) << "</section>\n";
  return o.str();
}

}  // namespace mmca::report
