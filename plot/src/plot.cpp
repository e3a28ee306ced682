// SVG rendering of mmca::plot charts. Layout of one chart (px): a title band on top, the plot
// area, tick labels and the axis titles left of and below it, and a column on the right for the
// legend and the colour bar. Data coordinates map linearly onto the plot area (y upwards).
#include "mmca/plot/plot.hpp"

#include "mmca/ir/text.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

namespace mmca::plot {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLeft = 72.0, kTop = 34.0, kBottom = 46.0, kLegendW = 160.0, kRightBare = 20.0;

struct Range {
  double lo = kInf;
  double hi = -kInf;
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
  double span() const { return hi - lo; }
};

// A coordinate or value with `decimals` decimals; a negative zero prints as 0.
std::string num(double v, int decimals = 2) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.*f", decimals, v);
  std::string s(buf.data());
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

// A value for a tooltip: 4 significant digits.
std::string sig(double v) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.4g", v);
  return buf.data();
}

// Cell edges of ascending centres: halfway between neighbours, the outer ones mirrored.
std::vector<double> edges_of(const std::vector<double>& c) {
  if (c.empty()) return {};
  if (c.size() == 1) return {c[0] - 0.5, c[0] + 0.5};
  std::vector<double> e{c[0] - (c[1] - c[0]) / 2.0};
  for (std::size_t i = 0; i + 1 < c.size(); ++i) e.push_back((c[i] + c[i + 1]) / 2.0);
  e.push_back(c.back() + (c.back() - c[c.size() - 2]) / 2.0);
  return e;
}

std::string axis_title(const Axis& a) {
  if (a.unit.empty()) return a.label;
  return a.label.empty() ? "(" + a.unit + ")" : a.label + " (" + a.unit + ")";
}

// The data range of one axis (x: 0, y: 1), padded by 5 %, fixed ends applied.
Range axis_range(const Chart& c, int dim) {
  Range r;
  const Axis& axis = dim == 0 ? c.x : c.y;
  for (const auto& s : c.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) r.add(dim == 0 ? s.x[i] : s.y[i]);
    }
  }
  for (const auto& p : c.polygons)
    for (const auto& q : p.points) r.add(dim == 0 ? q.x : q.y);
  for (const auto& t : axis.ticks) r.add(t.value);
  bool pad = true;
  if (c.heatmap) {
    for (double e : edges_of(dim == 0 ? c.heatmap->x : c.heatmap->y)) r.add(e);
    pad = !c.series.empty() || !c.polygons.empty();
  }
  if (!r.valid()) r = {0.0, 1.0};
  if (!(r.span() > 0.0)) {
    r.lo -= 1.0;
    r.hi += 1.0;
  } else if (pad) {
    const double p = 0.05 * r.span();
    r.lo -= p;
    r.hi += p;
  }
  if (axis.min && std::isfinite(*axis.min)) r.lo = *axis.min;
  if (axis.max && std::isfinite(*axis.max)) r.hi = *axis.max;
  if (!(r.hi > r.lo)) r.hi = r.lo + 1.0;
  return r;
}

struct Frame {
  double left = 0, top = 0, w = 0, h = 0;
  Range xr, yr;
  double sx(double x) const { return left + (x - xr.lo) / xr.span() * w; }
  double sy(double y) const { return top + h - (y - yr.lo) / yr.span() * h; }
};

// Widens the shorter span about its centre so one unit has the same length on both axes.
void equalize(Frame& f) {
  const double kx = f.w / f.xr.span(), ky = f.h / f.yr.span();
  const double k = std::min(kx, ky);
  Range& r = kx > ky ? f.xr : f.yr;
  const double span = (kx > ky ? f.w : f.h) / k;
  const double c = (r.lo + r.hi) / 2.0;
  r = {c - span / 2.0, c + span / 2.0};
}

bool has_colorbar(const Chart& c) {
  return c.heatmap && c.heatmap->categories.empty();
}

bool has_legend(const Chart& c) {
  if (!c.legend) return false;
  for (const auto& s : c.series)
    if (!s.name.empty()) return true;
  for (const auto& p : c.polygons)
    if (!p.name.empty()) return true;
  return c.heatmap && !c.heatmap->categories.empty();
}

Frame frame_of(const Chart& c) {
  Frame f;
  f.left = kLeft;
  f.top = c.title.empty() ? 14.0 : kTop;
  const bool column = has_legend(c) || has_colorbar(c);
  f.w = std::max(40.0, c.width - kLeft - (column ? kLegendW : kRightBare));
  f.h = std::max(40.0, c.height - f.top - kBottom);
  f.xr = axis_range(c, 0);
  f.yr = axis_range(c, 1);
  if (c.equal_aspect) equalize(f);
  return f;
}

std::vector<Tick> ticks_of(const Axis& a, const Range& r, int target) {
  if (!a.ticks.empty()) {
    std::vector<Tick> t;
    for (const auto& k : a.ticks)
      if (k.value >= r.lo && k.value <= r.hi) t.push_back(k);
    return t;
  }
  const double step = nice_step(r.span(), target);
  std::vector<Tick> t;
  for (double v : nice_ticks(r.lo, r.hi, target)) t.push_back({v, tick_label(v, step)});
  return t;
}

int x_target(const Frame& f) {
  return std::max(2, static_cast<int>(f.w / 80.0));
}
int y_target(const Frame& f) {
  return std::max(2, static_cast<int>(f.h / 50.0));
}

// Grid lines (under the data; none over a heat map) and the tick labels.
void draw_grid(std::ostream& o, const Chart& c, const Frame& f) {
  if (c.heatmap) return;
  o << "<g class=\"grid\" stroke=\"#e8e8e8\">\n";
  for (const auto& t : ticks_of(c.x, f.xr, x_target(f))) {
    o << "<line x1=\"" << num(f.sx(t.value)) << "\" y1=\"" << num(f.top) << "\" x2=\""
      << num(f.sx(t.value)) << "\" y2=\"" << num(f.top + f.h) << "\"/>\n";
  }
  for (const auto& t : ticks_of(c.y, f.yr, y_target(f))) {
    o << "<line x1=\"" << num(f.left) << "\" y1=\"" << num(f.sy(t.value)) << "\" x2=\""
      << num(f.left + f.w) << "\" y2=\"" << num(f.sy(t.value)) << "\"/>\n";
  }
  o << "</g>\n";
}

void draw_axes(std::ostream& o, const Chart& c, const Frame& f) {
  o << R"(<rect class="plot-area" x=")" << num(f.left) << "\" y=\"" << num(f.top) << "\" width=\""
    << num(f.w) << "\" height=\"" << num(f.h) << "\" fill=\"none\" stroke=\"#333\"/>\n";
  for (const auto& t : ticks_of(c.x, f.xr, x_target(f))) {
    const double x = f.sx(t.value);
    o << R"(<g class="tick x-tick" data-value=")" << sig(t.value) << "\"><line x1=\"" << num(x)
      << "\" y1=\"" << num(f.top + f.h) << "\" x2=\"" << num(x) << "\" y2=\""
      << num(f.top + f.h + 4) << R"(" stroke="#333"/><text x=")" << num(x) << "\" y=\""
      << num(f.top + f.h + 16) << R"(" text-anchor="middle">)" << ir::xml_escape(t.label)
      << "</text></g>\n";
  }
  for (const auto& t : ticks_of(c.y, f.yr, y_target(f))) {
    const double y = f.sy(t.value);
    o << R"(<g class="tick y-tick" data-value=")" << sig(t.value) << "\"><line x1=\""
      << num(f.left - 4) << "\" y1=\"" << num(y) << "\" x2=\"" << num(f.left) << "\" y2=\""
      << num(y) << R"(" stroke="#333"/><text x=")" << num(f.left - 6) << "\" y=\"" << num(y + 4)
      << R"(" text-anchor="end">)" << ir::xml_escape(t.label) << "</text></g>\n";
  }
  o << R"(<text class="x-title" x=")" << num(f.left + f.w / 2) << "\" y=\"" << num(f.top + f.h + 34)
    << R"(" text-anchor="middle">)" << ir::xml_escape(axis_title(c.x))
    << "</text>\n<text class=\"y-title\" transform=\"translate(16," << num(f.top + f.h / 2)
    << ") rotate(-90)\" text-anchor=\"middle\">" << ir::xml_escape(axis_title(c.y)) << "</text>\n";
}

std::string category_color(const HeatMap& m, std::size_t k) {
  return k < m.colors.size() && !m.colors[k].empty() ? m.colors[k] : palette(k);
}

// The colour of a heat-map value; empty for "no data".
std::string heat_color(const HeatMap& m, double v, const Range& vr) {
  if (!std::isfinite(v)) return "";
  if (!m.categories.empty()) {
    const double k = std::round(v);
    if (k < 0 || k >= static_cast<double>(m.categories.size())) return "";
    return category_color(m, static_cast<std::size_t>(k));
  }
  return viridis(vr.span() > 0.0 ? (v - vr.lo) / vr.span() : 0.5);
}

Range value_range(const HeatMap& m) {
  Range vr;
  for (double v : m.values) vr.add(v);
  if (m.min) vr.lo = *m.min;
  if (m.max) vr.hi = *m.max;
  if (!vr.valid()) vr = {0.0, 1.0};
  return vr;
}

void draw_heatmap(std::ostream& o, const HeatMap& m, const Frame& f) {
  const auto ex = edges_of(m.x), ey = edges_of(m.y);
  const std::size_t nx = m.x.size(), ny = m.y.size();
  const Range vr = value_range(m);
  o << "<g class=\"heatmap\">\n";
  for (std::size_t j = 0; j < ny; ++j) {
    for (std::size_t i = 0; i < nx; ++i) {
      const double v = j * nx + i < m.values.size() ? m.values[j * nx + i] : NAN;
      std::string color = heat_color(m, v, vr);
      const double x0 = f.sx(ex[i]), x1 = f.sx(ex[i + 1]), y0 = f.sy(ey[j + 1]), y1 = f.sy(ey[j]);
      std::string shown = !std::isfinite(v) ? "no data"
                          : m.categories.empty()
                              ? sig(v)
                              : (color.empty() ? sig(v) : m.categories[std::lround(v)]);
      o << R"(<rect class="heat-cell" data-value=")" << (std::isfinite(v) ? sig(v) : "nan")
        << "\" x=\"" << num(x0) << "\" y=\"" << num(y0) << "\" width=\"" << num(x1 - x0)
        << "\" height=\"" << num(y1 - y0) << "\" fill=\"" << (color.empty() ? "#f4f4f4" : color)
        << "\" stroke=\"" << (color.empty() ? "#ccc" : "none") << "\"><title>" << sig(m.x[i])
        << ", " << sig(m.y[j]) << ": " << ir::xml_escape(shown) << "</title></rect>\n";
    }
  }
  o << "</g>\n";
}

void draw_colorbar(std::ostream& o, const HeatMap& m, const Frame& f) {
  const Range vr = value_range(m);
  const double x = f.left + f.w + 14, w = 14;
  constexpr int kSteps = 48;
  o << "<g class=\"colorbar\">\n";
  for (int k = 0; k < kSteps; ++k) {
    const double y = f.top + f.h * (1.0 - static_cast<double>(k + 1) / kSteps);
    o << "<rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(w) << "\" height=\""
      << num(f.h / kSteps + 0.5) << "\" fill=\"" << viridis((k + 0.5) / kSteps) << "\"/>\n";
  }
  const double step = nice_step(vr.span(), 5);
  for (double v : nice_ticks(vr.lo, vr.hi, 5)) {
    const double y = f.top + f.h * (1.0 - (v - vr.lo) / vr.span());
    o << R"(<text class="tick" x=")" << num(x + w + 4) << "\" y=\"" << num(y + 4) << "\">"
      << tick_label(v, step) << "</text>\n";
  }
  o << "<text transform=\"translate(" << num(x + w + 58) << "," << num(f.top + f.h / 2)
    << ") rotate(-90)\" text-anchor=\"middle\">" << ir::xml_escape(m.label) << "</text>\n</g>\n";
}

void draw_polygons(std::ostream& o, const Chart& c, const Frame& f) {
  for (std::size_t k = 0; k < c.polygons.size(); ++k) {
    const Polygon& p = c.polygons[k];
    if (p.points.size() < 3) continue;
    const std::string fill = p.fill.empty() ? palette(k) : p.fill;
    const std::string tip = p.tooltip.empty() ? p.name : p.tooltip;
    o << R"(<polygon class="polygon" data-name=")" << ir::xml_escape(p.name) << "\" fill=\"" << fill
      << "\" fill-opacity=\"" << num(p.opacity, 3) << "\" stroke=\""
      << (p.stroke.empty() ? fill : p.stroke) << "\"";
    for (const auto& [key, value] : p.data)
      o << " data-" << ir::xml_escape(key) << "=\"" << ir::xml_escape(value) << "\"";
    o << " points=\"";
    double cx = 0, cy = 0;
    for (const auto& q : p.points) {
      o << num(f.sx(q.x)) << "," << num(f.sy(q.y)) << " ";
      cx += q.x;
      cy += q.y;
    }
    o << "\">";
    if (!tip.empty()) o << "<title>" << ir::xml_escape(tip) << "</title>";
    o << "</polygon>\n";
    if (!p.label.empty()) {
      const auto n = static_cast<double>(p.points.size());
      o << R"(<text class="polygon-label" x=")" << num(f.sx(cx / n)) << "\" y=\""
        << num(f.sy(cy / n) + 4) << R"(" text-anchor="middle" font-size="11">)"
        << ir::xml_escape(p.label) << "</text>\n";
    }
  }
}

void draw_series(std::ostream& o, const Series& s, const std::string& color, const Frame& f) {
  o << R"(<g class="series" data-name=")" << ir::xml_escape(s.name) << "\">\n";
  const std::size_t n = std::min(s.x.size(), s.y.size());
  if (s.line) {
    bool open = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        if (open) o << "\"/>\n";
        open = false;
        continue;
      }
      if (!open) {
        o << R"(<polyline fill="none" stroke=")" << color << "\" stroke-width=\"" << num(s.width)
          << "\"" << (s.dashed ? " stroke-dasharray=\"6 4\"" : "") << " points=\"";
        open = true;
      }
      o << num(f.sx(s.x[i])) << "," << num(f.sy(s.y[i])) << " ";
    }
    if (open) o << "\"/>\n";
  }
  if (s.marker > 0.0) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      o << "<circle cx=\"" << num(f.sx(s.x[i])) << "\" cy=\"" << num(f.sy(s.y[i])) << "\" r=\""
        << num(s.marker) << "\" fill=\"" << color << "\"><title>" << ir::xml_escape(s.name)
        << (s.name.empty() ? "" : ": ") << sig(s.x[i]) << ", " << sig(s.y[i])
        << "</title></circle>\n";
    }
  }
  o << "</g>\n";
}

enum class Swatch { Line, Box, Dot };

void legend_entry(std::ostream& o, double x, double y, const std::string& name,
                  const std::string& color, Swatch kind) {
  if (kind == Swatch::Dot) {
    o << "<circle cx=\"" << num(x + 11) << "\" cy=\"" << num(y - 4) << R"(" r="3" fill=")" << color
      << "\"/>";
  } else if (kind == Swatch::Box) {
    o << "<rect x=\"" << num(x) << "\" y=\"" << num(y - 9) << R"(" width="22" height="10" fill=")"
      << color << R"(" fill-opacity="0.6" stroke=")" << color << "\"/>";
  } else {
    o << "<line x1=\"" << num(x) << "\" y1=\"" << num(y - 4) << "\" x2=\"" << num(x + 22)
      << "\" y2=\"" << num(y - 4) << "\" stroke=\"" << color << R"(" stroke-width="2"/>)";
  }
  o << "<text x=\"" << num(x + 28) << "\" y=\"" << num(y) << "\">" << ir::xml_escape(name)
    << "</text>\n";
}

void draw_legend(std::ostream& o, const Chart& c, const Frame& f) {
  double x = f.left + f.w + 12, y = f.top + 12;
  if (has_colorbar(c)) x += 80;
  o << "<g class=\"legend\">\n";
  for (std::size_t k = 0; k < c.series.size(); ++k) {
    const Series& s = c.series[k];
    if (s.name.empty()) continue;
    legend_entry(o, x, y, s.name, s.color.empty() ? palette(k) : s.color,
                 s.line ? Swatch::Line : Swatch::Dot);
    y += 18;
  }
  std::set<std::string> seen;
  for (std::size_t k = 0; k < c.polygons.size(); ++k) {
    const Polygon& p = c.polygons[k];
    if (p.name.empty() || !seen.insert(p.name).second) continue;
    legend_entry(o, x, y, p.name, p.fill.empty() ? palette(k) : p.fill, Swatch::Box);
    y += 18;
  }
  if (c.heatmap) {
    for (std::size_t k = 0; k < c.heatmap->categories.size(); ++k) {
      legend_entry(o, x, y, c.heatmap->categories[k], category_color(*c.heatmap, k), Swatch::Box);
      y += 18;
    }
  }
  o << "</g>\n";
}

// One chart as a group translated to (0, dy) of the enclosing <svg>.
void draw_chart(std::ostream& o, const Chart& c, double dy) {
  const Frame f = frame_of(c);
  o << R"(<g class="chart" transform="translate(0,)" << num(dy) << ")\""
    << (c.id.empty() ? "" : " id=\"" + ir::xml_escape(c.id) + "-chart\"") << ">\n";
  if (!c.title.empty()) {
    o << R"(<text class="title" x=")" << num(f.left + f.w / 2) << R"(" y="20" )"
      << R"(text-anchor="middle" font-size="14">)" << ir::xml_escape(c.title) << "</text>\n";
  }
  o << "<svg x=\"" << num(f.left) << "\" y=\"" << num(f.top) << "\" width=\"" << num(f.w)
    << "\" height=\"" << num(f.h) << "\" viewBox=\"" << num(f.left) << " " << num(f.top) << " "
    << num(f.w) << " " << num(f.h) << "\" overflow=\"hidden\" class=\"clip\">\n";
  draw_grid(o, c, f);
  if (c.heatmap) draw_heatmap(o, *c.heatmap, f);
  draw_polygons(o, c, f);
  for (std::size_t k = 0; k < c.series.size(); ++k) {
    const Series& s = c.series[k];
    draw_series(o, s, s.color.empty() ? palette(k) : s.color, f);
  }
  o << "</svg>\n";
  draw_axes(o, c, f);
  if (has_colorbar(c)) draw_colorbar(o, *c.heatmap, f);
  if (has_legend(c)) draw_legend(o, c, f);
  o << "</g>\n";
}

void svg_open(std::ostream& o, double w, double h, const std::string& id) {
  o << R"(<svg xmlns="http://www.w3.org/2000/svg" class="mmca-plot")"
    << (id.empty() ? "" : " id=\"" + ir::xml_escape(id) + "\"") << " width=\"" << num(w, 0)
    << "\" height=\"" << num(h, 0) << "\" viewBox=\"0 0 " << num(w, 0) << " " << num(h, 0)
    << "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

}  // namespace

Axis axis(std::string label, std::string unit) {
  Axis a;
  a.label = std::move(label);
  a.unit = std::move(unit);
  return a;
}

Series line(std::string name, std::vector<double> x, std::vector<double> y, std::string color) {
  Series s;
  s.name = std::move(name);
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = std::move(color);
  return s;
}

Series scatter(std::string name, std::vector<double> x, std::vector<double> y, std::string color,
               double radius) {
  Series s = line(std::move(name), std::move(x), std::move(y), std::move(color));
  s.line = false;
  s.marker = radius;
  return s;
}

Polygon polygon(std::string name, std::vector<Point> points, std::string fill) {
  Polygon p;
  p.name = std::move(name);
  p.points = std::move(points);
  p.fill = std::move(fill);
  return p;
}

Chart gantt(const std::string& title, const std::vector<Span>& spans,
            const std::vector<std::string>& rows) {
  Chart c;
  c.title = title;
  c.x = axis("time", "s");
  c.height = 60.0 + 34.0 * static_cast<double>(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r)
    c.y.ticks.push_back({static_cast<double>(rows.size() - 1 - r), rows[r]});
  c.legend = false;
  for (const Span& s : spans) {
    const auto it = std::find(rows.begin(), rows.end(), s.row);
    if (it == rows.end()) continue;
    const auto r = static_cast<std::size_t>(it - rows.begin());
    const auto y = static_cast<double>(rows.size() - 1 - r);
    const double t1 = std::max(s.t1, s.t0 + 1e-6);  // a zero-length stay stays visible
    Polygon p = polygon(s.row, {{s.t0, y - 0.35}, {t1, y - 0.35}, {t1, y + 0.35}, {s.t0, y + 0.35}},
                        palette(r));
    p.opacity = 0.7;
    std::ostringstream t0, t1s;
    t0 << std::setprecision(9) << s.t0;
    t1s << std::setprecision(9) << s.t1;
    p.tooltip = s.row + ": " + t0.str() + " s to " + t1s.str() + " s";
    p.data = {{"t0", t0.str()}, {"t1", t1s.str()}};
    c.polygons.push_back(std::move(p));
  }
  return c;
}

std::string to_svg(const Chart& chart) {
  std::ostringstream o;
  svg_open(o, chart.width, chart.height, chart.id);
  draw_chart(o, chart, 0.0);
  o << "</svg>\n";
  return o.str();
}

std::string to_svg(const Figure& figure) {
  double w = 0.0, h = figure.title.empty() ? 0.0 : 30.0;
  for (const auto& p : figure.panels) {
    w = std::max(w, p.width);
    h += p.height;
  }
  std::ostringstream o;
  svg_open(o, std::max(w, 200.0), std::max(h, 40.0), figure.id);
  double y = 0.0;
  if (!figure.title.empty()) {
    o << R"(<text class="figure-title" x=")" << num(std::max(w, 200.0) / 2)
      << R"(" y="22" text-anchor="middle" font-size="15">)" << ir::xml_escape(figure.title)
      << "</text>\n";
    y = 30.0;
  }
  for (const auto& p : figure.panels) {
    draw_chart(o, p, y);
    y += p.height;
  }
  o << "</svg>\n";
  return o.str();
}

namespace {

// The step as mantissa m (1, 2, 2.5 or 5) times 10^e.
void nice_step_parts(double span, int target, double& m, int& e) {
  m = 1.0;
  e = 0;
  if (!(span > 0.0) || !std::isfinite(span)) return;
  const double raw = span / std::max(1, target);
  e = static_cast<int>(std::floor(std::log10(raw)));
  const double mag = std::pow(10.0, e);
  for (double c : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (c * mag >= raw * (1.0 - 1e-9)) {
      m = c;
      break;
    }
  }
  if (m == 10.0) {
    m = 1.0;
    ++e;
  }
}

// k * m * 10^e, computed so that decimal steps come out as the nearest double (0.6, not
// 0.6000000000000001): dividing by an exact power of ten rounds once.
double tick_value(double k, double m, int e) {
  return e < 0 ? (k * m) / std::pow(10.0, -e) : k * m * std::pow(10.0, e);
}

}  // namespace

double nice_step(double span, int target) {
  double m = 1.0;
  int e = 0;
  nice_step_parts(span, target, m, e);
  return tick_value(1.0, m, e);
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) return out;
  // A span just over one step can hold a single tick: then halve the step size target.
  for (int t = std::max(1, target); out.size() < 2 && t <= 4 * std::max(1, target); t *= 2) {
    out.clear();
    double m = 1.0;
    int e = 0;
    nice_step_parts(hi - lo, t, m, e);
    const double step = tick_value(1.0, m, e);
    const double eps = step * 1e-6;
    for (double k = std::ceil((lo - eps) / step); out.size() < 1000; k += 1.0) {
      const double v = tick_value(k, m, e);
      if (v > hi + eps) break;
      out.push_back(k == 0.0 ? 0.0 : v);
    }
  }
  return out;
}

std::string tick_label(double v, double step) {
  // Enough decimals to tell two ticks apart (2.5 x 10^k needs one more than 10^k).
  int decimals = 0;
  if (step > 0.0 && std::isfinite(step)) {
    decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
    const double scaled = step * std::pow(10.0, decimals);
    if (std::abs(scaled - std::round(scaled)) > 1e-6 * scaled) ++decimals;
  }
  if (std::abs(v) < std::abs(step) * 1e-6) v = 0.0;
  return num(v, std::min(decimals, 9));
}

std::string palette(std::size_t i) {
  static constexpr std::array<const char*, 10> kTableau = {
      "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
      "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kTableau[i % kTableau.size()];
}

std::string viridis(double t) {
  // Matplotlib's viridis sampled at k/16 (k = 0..16), linearly interpolated between samples.
  static constexpr std::array<unsigned, 17> kAnchors = {
      0x440154, 0x48186a, 0x472d7b, 0x424086, 0x3b528b, 0x33638d, 0x2c728e, 0x26828e, 0x21918c,
      0x1fa088, 0x28ae80, 0x3fbc73, 0x5ec962, 0x84d44b, 0xaddc30, 0xd8e219, 0xfde725};
  if (!std::isfinite(t)) t = 0.0;
  const double u = std::clamp(t, 0.0, 1.0) * 16.0;
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(u), 15);
  const double a = u - static_cast<double>(k);
  std::array<char, 8> buf{};
  int rgb[3];
  for (int c = 0; c < 3; ++c) {
    const int shift = 16 - 8 * c;
    const double lo = (kAnchors[k] >> shift) & 0xff, hi = (kAnchors[k + 1] >> shift) & 0xff;
    rgb[c] = static_cast<int>(std::lround(lo + a * (hi - lo)));
  }
  std::snprintf(buf.data(), buf.size(), "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buf.data();
}

}  // namespace mmca::plot
