#include "mmca/tools/door_plot.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "mmca/tools/frontend_options.hpp"

namespace mmca::tools {

namespace {
using sim::Vector2;

// World (m) to SVG (px) for the top view: x to the right, y up.
struct View {
  double x0, y0, scale, height;
  double px(double x) const { return 20.0 + (x - x0) * scale; }
  double py(double y) const { return height - 20.0 - (y - y0) * scale; }
};

std::string top_view(const runtime::TraceTable& tr, const sim::World& w, double radius,
                     const std::string& title) {
  const int cb = tr.column("base_x"), ce = tr.column("ee_x"), cd = tr.column("door_angle");
  double lo_x = w.door.hinge.x() - w.door.leaf_width, hi_x = w.door.hinge.x() + 0.3;
  double lo_y = w.door.hinge.y() - w.door.leaf_width, hi_y = w.door.hinge.y() + w.door.leaf_width;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    lo_x = std::min(lo_x, tr.value(i, cb, 0) - 0.5);
    hi_x = std::max(hi_x, tr.value(i, cb, 0) + 0.5);
    lo_y = std::min(lo_y, tr.value(i, cb, 1) - 0.5);
    hi_y = std::max(hi_y, tr.value(i, cb, 1) + 0.5);
  }
  const double scale = 700.0 / std::max(hi_x - lo_x, hi_y - lo_y);
  const View v{lo_x, lo_y, scale, (hi_y - lo_y) * scale + 70.0};
  const double width = (hi_x - lo_x) * scale + 40.0;
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
    << "width=\"" << width << "\" height=\"" << v.height << "\" font-family=\"Helvetica, Arial, "
    << "sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << R"(<text x="20" y="16" font-size="14">)" << title << "</text>\n";
  // Obstacles, clipped to the view.
  o << R"(<defs><clipPath id="c"><rect x="0" y="24" width=")" << width << "\" height=\""
    << v.height - 24 << "\"/></clipPath></defs>\n<g clip-path=\"url(#c)\">\n";
  for (const auto& p : w.obstacles) {
    o << R"(<polygon fill="#bbb" stroke="#555" points=")";
    for (const auto& q : p.vertices) o << v.px(q.x()) << "," << v.py(q.y()) << " ";
    o << "\"/>\n";
  }
  // Every second: the leaf, the base footprint, the arm's projection (base centre -> grasp point).
  const double every = 1.0;
  double next = 0.0;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    if (tr.time_s(i) + 1e-9 < next && i + 1 != tr.size()) continue;
    next += every;
    const double a = tr.value(i, cd);
    Vector2 p0, p1;
    sim::leaf_segment(w.door, a, p0, p1);
    o << "<line x1=\"" << v.px(p0.x()) << "\" y1=\"" << v.py(p0.y()) << "\" x2=\"" << v.px(p1.x())
      << "\" y2=\"" << v.py(p1.y()) << R"(" stroke="#8c564b" stroke-width=")"
      << std::max(2.0, w.door.leaf_thickness * scale) << "\" stroke-opacity=\"0.5\"/>\n";
    const double bx = tr.value(i, cb, 0), by = tr.value(i, cb, 1), th = tr.value(i, cb, 2);
    o << "<circle cx=\"" << v.px(bx) << "\" cy=\"" << v.py(by) << "\" r=\"" << radius * scale
      << "\" fill=\"none\" stroke=\"#1f77b4\" stroke-opacity=\"0.6\"/>\n"
      << "<line x1=\"" << v.px(bx) << "\" y1=\"" << v.py(by) << "\" x2=\""
      << v.px(bx + radius * std::cos(th)) << "\" y2=\"" << v.py(by + radius * std::sin(th))
      << "\" stroke=\"#1f77b4\"/>\n"
      << "<line x1=\"" << v.px(bx) << "\" y1=\"" << v.py(by) << "\" x2=\""
      << v.px(tr.value(i, ce, 0)) << "\" y2=\"" << v.py(tr.value(i, ce, 1))
      << "\" stroke=\"#2ca02c\" stroke-width=\"2\" stroke-opacity=\"0.7\"/>\n";
  }
  // The handle's path (from the door angle) and the grasp point's path.
  o << R"(<polyline fill="none" stroke="#d62728" stroke-width="2" points=")";
  for (std::size_t i = 0; i < tr.size(); i += 5) {
    const auto h = sim::handle_position(w.door, tr.value(i, cd));
    o << v.px(h.x()) << "," << v.py(h.y()) << " ";
  }
  o << "\"/>\n<polyline fill=\"none\" stroke=\"#2ca02c\" stroke-dasharray=\"4 3\" points=\"";
  for (std::size_t i = 0; i < tr.size(); i += 5)
    o << v.px(tr.value(i, ce, 0)) << "," << v.py(tr.value(i, ce, 1)) << " ";
  o << "\"/>\n</g>\n";
  const double ly = v.height - 6;
  o << R"(<text x="20" y=")" << ly << R"("><tspan fill="#1f77b4">base footprint (1 s)</tspan>)"
    << R"(  <tspan fill="#2ca02c">arm projection, grasp path</tspan>  <tspan fill="#8c564b">)"
    << "door leaf</tspan>  <tspan fill=\"#d62728\">handle path</tspan>  grid: 1 m = "
    << std::lround(scale) << " px</text>\n</svg>\n";
  return o.str();
}

// Door angle (deg), handle force (N) and gripper closure (x 100) over time, one panel.
std::string door_series(const runtime::TraceTable& tr, const std::string& title) {
  const int cd = tr.column("door_angle");
  const double w = 760, h = 320, left = 60, top = 40, pw = 560, ph = 240;
  const double t_max = tr.empty() ? 1.0 : std::max(tr.time_s(tr.size() - 1), 1e-3);
  double y_max = 100.0;
  for (std::size_t i = 0; i < tr.size(); ++i) y_max = std::max(y_max, tr.value(i, cd, 2));
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
    << "width=\"" << w << "\" height=\"" << h << R"(" font-family="Helvetica, Arial, sans-serif" )"
    << "font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\""
    << left << R"(" y="20" font-size="14">)" << title << "</text>\n<rect x=\"" << left << "\" y=\""
    << top << "\" width=\"" << pw << "\" height=\"" << ph << "\" fill=\"none\" stroke=\"#333\"/>\n";
  auto sx = [&](double t) { return left + t / t_max * pw; };
  auto sy = [&](double y) { return top + ph - y / y_max * ph; };
  for (double y = 0; y <= y_max + 1e-9; y += 20) {
    o << "<line x1=\"" << left << "\" y1=\"" << sy(y) << "\" x2=\"" << left + pw << "\" y2=\""
      << sy(y) << R"(" stroke="#ddd"/><text x=")" << left - 6 << "\" y=\"" << sy(y) + 4
      << R"(" text-anchor="end">)" << y << "</text>\n";
  }
  for (double t = 0; t <= t_max + 1e-9; t += 1) {
    o << "<text x=\"" << sx(t) << "\" y=\"" << top + ph + 16 << R"(" text-anchor="middle">)" << t
      << "</text>\n";
  }
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << top + ph + 34
    << "\" text-anchor=\"middle\">time (s)</text>\n";
  const char* names[3] = {"door angle (deg)", "gripper closure (%)", "handle force (N)"};
  const char* colors[3] = {"#8c564b", "#9467bd", "#d62728"};
  const double factor[3] = {180.0 / M_PI, 100.0, 1.0};
  for (int k = 0; k < 3; ++k) {
    o << R"(<polyline fill="none" stroke=")" << colors[k] << R"(" stroke-width="1.5" points=")";
    for (std::size_t i = 0; i < tr.size(); i += 2)
      o << sx(tr.time_s(i)) << "," << sy(factor[k] * tr.value(i, cd, k)) << " ";
    o << "\"/>\n<text x=\"" << left + pw + 12 << "\" y=\"" << top + 16 + 18 * k << "\" fill=\""
      << colors[k] << "\">" << names[k] << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}
}  // namespace

std::vector<std::string> write_door_plots(const std::string& dir, const runtime::TraceTable& trace,
                                          const sim::World& world, double base_radius_m,
                                          const std::string& title) {
  std::filesystem::create_directories(dir);
  const auto d = std::filesystem::path(dir);
  const std::string top = (d / "top.svg").string(), door = (d / "door.svg").string();
  write_file_atomically(top, top_view(trace, world, base_radius_m, title));
  write_file_atomically(door, door_series(trace, title));
  return {top, door};
}

}  // namespace mmca::tools
