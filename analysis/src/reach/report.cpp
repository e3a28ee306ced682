// JSON and SVG renderings of a reachability result (report.hpp).
#include "mmca/analysis/reach/report.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <set>
#include <sstream>

#include "mmca/analysis/finding.hpp"
#include "mmca/ir/units.hpp"

namespace mmca::analysis::reach {

namespace {

nlohmann::json bounds_json(const Box& b, const ir::Program& p) {
  nlohmann::json j = nlohmann::json::object();
  if (b.is_empty()) return j;
  for (std::size_t i = 0; i < p.variables.size(); ++i)
    j[p.variables[i].name] = {b.lo()[static_cast<Eigen::Index>(i)],
                              b.hi()[static_cast<Eigen::Index>(i)]};
  const auto t = static_cast<Eigen::Index>(p.variables.size());
  j["t"] = {std::max(0.0, b.lo()[t]), b.hi()[t]};
  return j;
}

nlohmann::json state_json(const std::vector<double>& x, const ir::Program& p) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < p.variables.size() && i < x.size(); ++i)
    j[p.variables[i].name] = x[i];
  return j;
}

nlohmann::json cex_json(const Counterexample& c, const ir::Program& p) {
  nlohmann::json jumps = nlohmann::json::array();
  for (const auto& [t, node] : c.jumps) jumps.push_back({{"time", t}, {"node", node}});
  return {{"time", c.time},
          {"node", c.node},
          {"initial", state_json(c.initial, p)},
          {"state", state_json(c.state, p)},
          {"jumps", jumps},
          {"fault", c.fault.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.fault)}};
}

constexpr std::size_t kMaxShapes = 1200;

// Andrew's monotone chain; the hull counter-clockwise (in screen coordinates), no repeats.
std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (const Eigen::Vector2d& q : p) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], q) <= 0) --k;
    h[k++] = q;
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// Decimated projections on (i, j): runs of consecutive segments of one node, each drawn as
// the convex hull of their zonotopes' projections (a superset of each projection, so the
// union still covers the reach set), at most kMaxShapes shapes. (node, hull) in data units.
std::vector<std::pair<int, std::vector<Eigen::Vector2d>>> projection_hulls(const ReachResult& r,
                                                                           int i, int j) {
  std::vector<std::pair<int, std::vector<Eigen::Vector2d>>> out;
  const std::size_t per =
      std::max<std::size_t>(1, (r.segments.size() + kMaxShapes - 1) / kMaxShapes);
  for (std::size_t a = 0; a < r.segments.size();) {
    std::vector<Eigen::Vector2d> pts;
    std::size_t b = a;
    for (; b < r.segments.size() && b < a + per && r.segments[b].node == r.segments[a].node; ++b)
      for (const auto& v : r.segments[b].zonotope.polygon(i, j)) pts.push_back(v);
    out.emplace_back(r.segments[a].node, convex_hull_2d(std::move(pts)));
    a = b;
  }
  return out;
}

std::string axis_name(const ir::Program& p, int k) {
  return k == static_cast<int>(p.variables.size()) ? std::string("t")
                                                   : p.variables[static_cast<std::size_t>(k)].name;
}

std::string axis_unit(const ir::Program& p, int k) {
  return k == static_cast<int>(p.variables.size())
             ? std::string("s")
             : ir::to_string(p.variables[static_cast<std::size_t>(k)].dim);
}

}  // namespace

nlohmann::json nodes_json(const ReachResult& r, const ir::Program& p) {
  nlohmann::json nodes = nlohmann::json::object();
  for (std::size_t k = 0; k < p.nodes.size() && k < r.nodes.size(); ++k)
    nodes[p.nodes[k].name] = {{"bounds", bounds_json(r.nodes[k].box, p)},
                              {"segments", r.nodes[k].segments},
                              {"jumps", r.nodes[k].jumps}};
  return nodes;
}

nlohmann::json projections_json(const ReachResult& r, const ir::Program& p) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [i, j] : plot_pairs(p)) {
    nlohmann::json polys = nlohmann::json::array();
    for (const auto& [node, hull] : projection_hulls(r, i, j)) {
      nlohmann::json pts = nlohmann::json::array();
      for (const auto& v : hull) pts.push_back({v.x(), v.y()});
      polys.push_back({{"node", p.node_name(node)}, {"points", std::move(pts)}});
    }
    out.push_back({{"x", axis_name(p, i)},
                   {"y", axis_name(p, j)},
                   {"x_unit", axis_unit(p, i)},
                   {"y_unit", axis_unit(p, j)},
                   {"polygons", std::move(polys)}});
  }
  return out;
}

nlohmann::json to_json(const ReachResult& r, const ir::Program& p, const ReachSettings& s) {
  nlohmann::json props = nlohmann::json::array();
  for (const PropertyResult& pr : r.properties) {
    nlohmann::json j{{"label", pr.label},
                     {"kind", pr.kind},
                     {"index", pr.index},
                     {"verdict", verdict_name(pr.verdict)},
                     {"reason", pr.reason}};
    j["time"] = pr.counterexample ? nlohmann::json(pr.counterexample->time)
                : pr.time         ? nlohmann::json(*pr.time)
                                  : nlohmann::json(nullptr);
    j["node"] =
        pr.counterexample ? nlohmann::json(pr.counterexample->node) : nlohmann::json(nullptr);
    j["counterexample"] =
        pr.counterexample ? cex_json(*pr.counterexample, p) : nlohmann::json(nullptr);
    props.push_back(std::move(j));
  }
  nlohmann::json j = {{"properties", props},
                      {"nodes", nodes_json(r, p)},
                      {"bounds", bounds_json(r.bounds, p)},
                      {"settings",
                       {{"horizon", r.horizon_s},
                        {"step", r.step_s},
                        {"order", s.order},
                        {"max_jumps", s.max_jumps},
                        {"rate", r.rate_hz}}},
                      {"stats",
                       {{"segments", r.total_segments},
                        {"jumps", r.total_jumps},
                        {"seconds", r.seconds},
                        {"complete", r.complete},
                        {"notes", r.notes}}}};
  if (!r.segments.empty()) j["projections"] = projections_json(r, p);
  return j;
}

std::vector<std::pair<int, int>> plot_pairs(const ir::Program& p) {
  const int n = static_cast<int>(p.variables.size());
  std::vector<std::pair<int, int>> out;
  if (p.verify)
    for (const ir::SafeProperty& s : p.verify->safe) {
      std::set<int> vars;
      std::function<void(const ir::Expr&)> walk = [&](const ir::Expr& e) {
        if (e.op == ir::Op::Var) vars.insert(e.index);
        for (const ir::Expr& a : e.args) walk(a);
      };
      walk(s.predicate);
      std::vector<int> v(vars.begin(), vars.end());
      if (v.size() == 1) v.insert(v.begin(), n);  // against time
      if (v.size() >= 2) out.emplace_back(v[0], v[1]);
    }
  // a REACH property: the first variable over time (each turn of a loop shows)
  if (p.verify && !p.verify->reach.empty() && n >= 1) out.emplace_back(n, 0);
  if (out.empty() && n >= 2) out.emplace_back(0, 1);
  if (out.empty() && n == 1) out.emplace_back(n, 0);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

namespace {

// The plot's data ranges and their map to SVG pixels (y grows downwards).
struct PlotFrame {
  static constexpr double W = 640, H = 480, M = 60;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  double sx(double v) const { return M + (v - x0) / (x1 - x0) * (W - 2 * M); }
  double sy(double v) const { return H - M - (v - y0) / (y1 - y0) * (H - 2 * M); }
};

PlotFrame plot_frame(const ReachResult& r, int i, int j) {
  PlotFrame f;
  for (const Segment& s : r.segments) {
    f.x0 = std::min(f.x0, s.box.lo()[i]);
    f.x1 = std::max(f.x1, s.box.hi()[i]);
    f.y0 = std::min(f.y0, s.box.lo()[j]);
    f.y1 = std::max(f.y1, s.box.hi()[j]);
  }
  if (r.segments.empty()) f.x0 = f.y0 = 0, f.x1 = f.y1 = 1;
  if (f.x1 <= f.x0) f.x1 = f.x0 + 1;
  if (f.y1 <= f.y0) f.y1 = f.y0 + 1;
  return f;
}

// The violating region of SAFE property `safe_index`, sampled on a grid of cells over the plot
// (the other variables at the first segment's centre); one rectangle per run of bad cells.
void draw_bad_region(std::ostream& o, const ReachResult& r, const ir::Program& p, int i, int j,
                     int safe_index, const PlotFrame& f) {
  const int n = static_cast<int>(p.variables.size());
  const double W = f.W, H = f.H, M = f.M, x0 = f.x0, x1 = f.x1, y0 = f.y0, y1 = f.y1;
  const ir::CompiledExpr pred(p.verify->safe[static_cast<std::size_t>(safe_index)].predicate);
  const int g = 80;
  std::vector<double> x(static_cast<std::size_t>(n), 0.0);
  for (const Segment& s : r.segments) {
    for (int k = 0; k < n; ++k) x[static_cast<std::size_t>(k)] = s.box.center()[k];
    break;
  }
  for (int a = 0; a < g; ++a)
    for (int b = 0, run = 0; b <= g; ++b) {
      bool bad = false;
      if (b < g) {
        const double vx = x0 + (a + 0.5) / g * (x1 - x0), vy = y0 + (b + 0.5) / g * (y1 - y0);
        if (i < n) x[static_cast<std::size_t>(i)] = vx;
        if (j < n) x[static_cast<std::size_t>(j)] = vy;
        for (int node = 0; node < static_cast<int>(p.nodes.size()) && !bad; ++node)
          bad = !pred.holds(ir::EvalPoint{x, {}, node});
      }
      if (bad) {
        ++run;
        continue;
      }
      if (run > 0)
        o << "<rect x=\"" << f.sx(x0 + a * (x1 - x0) / g) << "\" y=\""
          << f.sy(y0 + b * (y1 - y0) / g) << "\" width=\"" << (W - 2 * M) / g + 0.5
          << "\" height=\"" << run * (H - 2 * M) / g + 0.5 << "\" fill=\"#f4b6b6\"/>\n";
      run = 0;
    }
}

}  // namespace

std::string render_svg(const ReachResult& r, const ir::Program& p, int i, int j, int safe_index) {
  const int n = static_cast<int>(p.variables.size());
  auto name = [&](int k) {
    return k == n ? std::string("t") : p.variables[static_cast<std::size_t>(k)].name;
  };
  const PlotFrame f = plot_frame(r, i, j);
  const double W = f.W, H = f.H, M = f.M;
  auto sx = [&](double v) { return f.sx(v); };
  auto sy = [&](double v) { return f.sy(v); };
  std::ostringstream o;
  o << R"(<svg xmlns="http://www.w3.org/2000/svg" width=")" << W << "\" height=\"" << H
    << "\" viewBox=\"0 0 " << W << " " << H
    << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (safe_index >= 0 && p.verify) draw_bad_region(o, r, p, i, j, safe_index, f);
  // The decimated hulls (projection_hulls), coordinates to 0.1 px.
  o << std::fixed << std::setprecision(1);
  for (const auto& [node, hull] : projection_hulls(r, i, j)) {
    o << R"(<polygon fill="#6a9fd8" fill-opacity="0.35" stroke="#2b5d99" stroke-width="0.4" )"
         "points=\"";
    for (const auto& v : hull) o << sx(v.x()) << "," << sy(v.y()) << " ";
    o << "\"/>\n";
  }
  o << std::defaultfloat << std::setprecision(6);
  for (const PropertyResult& pr : r.properties)
    if (pr.counterexample && pr.kind == "SAFE" && pr.index == safe_index) {
      o << R"(<polyline fill="none" stroke="#c0392b" stroke-width="1.5" points=")";
      for (const auto& [t, x] : pr.counterexample->samples)
        o << sx(i == n ? t : x[static_cast<std::size_t>(i)]) << ","
          << sy(j == n ? t : x[static_cast<std::size_t>(j)]) << " ";
      o << "\"/>\n";
    }
  o << "<rect x=\"" << M << "\" y=\"" << M << "\" width=\"" << W - 2 * M << "\" height=\""
    << H - 2 * M << "\" fill=\"none\" stroke=\"black\"/>\n";
  o << "<text x=\"" << W / 2 << "\" y=\"" << H - 15
    << R"(" text-anchor="middle" font-family="sans-serif" font-size="14">)" << name(i) << " ["
    << format_number(f.x0) << ", " << format_number(f.x1) << "]</text>\n";
  o << R"(<text x="18" y=")" << H / 2
    << R"(" text-anchor="middle" font-family="sans-serif" font-size="14" )"
       "transform=\"rotate(-90 18 "
    << H / 2 << ")\">" << name(j) << " [" << format_number(f.y0) << ", " << format_number(f.y1)
    << "]</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace mmca::analysis::reach
