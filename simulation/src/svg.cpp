#include "mmca/simulation/svg.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "mmca/ir/text.hpp"

namespace mmca::simulation::svg {

namespace {
std::string num(double v) {
  std::ostringstream o;
  o << std::setprecision(6) << v;
  return o.str();
}

double nice_step(double range, int ticks) {
  if (!(range > 0.0)) return 1.0;
  const double raw = range / ticks;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10.0 * mag;
}

struct Span {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void widen() {
    if (!(hi > lo)) {
      const double c = std::isfinite(lo) ? lo : 0.0;
      lo = c - 0.5;
      hi = c + 0.5;
    }
  }
};

void header(std::ostringstream& o, double w, double h, const std::string& title) {
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
    << "width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 " << w << " " << h
    << "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"" << w / 2
    << R"(" y="24" text-anchor="middle" font-size="15">)" << ir::xml_escape(title) << "</text>\n";
}

// Ticks and labels of one axis; `horizontal` along x at y = pos, else along y at x = pos.
void axis_ticks(std::ostringstream& o, Span s, bool horizontal, double pos, double from,
                double to) {
  const double step = nice_step(s.hi - s.lo, horizontal ? 8 : 6);
  for (double v = std::ceil(s.lo / step) * step; v <= s.hi + 1e-12 * (s.hi - s.lo); v += step) {
    const double f = (v - s.lo) / (s.hi - s.lo);
    const double c = horizontal ? from + f * (to - from) : to - f * (to - from);
    const std::string label = num(std::abs(v) < step * 1e-9 ? 0.0 : v);
    if (horizontal)
      o << "<text x=\"" << c << "\" y=\"" << pos + 16 << R"(" text-anchor="middle">)" << label
        << "</text>\n";
    else
      o << "<text x=\"" << pos - 6 << "\" y=\"" << c + 4 << R"(" text-anchor="end">)" << label
        << "</text>\n";
  }
}
}  // namespace

std::string time_series(const std::string& title, const std::string& x_label,
                        const std::vector<Panel>& panels, const std::vector<double>& markers) {
  const double w = 760, ph = 200, left = 80, right = 140, top = 50, gap = 50, bottom = 50;
  const double h = top + panels.size() * (ph + gap) - gap + bottom;
  const double pw = w - left - right;
  std::ostringstream o;
  header(o, w, h, title);
  Span xs;
  for (const auto& p : panels)
    for (const auto& s : p.series)
      for (double x : s.x) xs.add(x);
  xs.widen();
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const double y0 = top + k * (ph + gap);
    Span ys;
    for (const auto& s : panels[k].series)
      for (double v : s.y) ys.add(v);
    ys.widen();
    const double pad = 0.05 * (ys.hi - ys.lo);
    ys.lo -= pad;
    ys.hi += pad;
    auto sx = [&](double x) { return left + (x - xs.lo) / (xs.hi - xs.lo) * pw; };
    auto sy = [&](double v) { return y0 + ph - (v - ys.lo) / (ys.hi - ys.lo) * ph; };
    o << "<text x=\"" << left << "\" y=\"" << y0 - 8 << "\">" << ir::xml_escape(panels[k].title)
      << "</text>\n<rect x=\"" << left << "\" y=\"" << y0 << "\" width=\"" << pw << "\" height=\""
      << ph << "\" fill=\"none\" stroke=\"#333\"/>\n";
    for (double m : markers)
      o << "<line x1=\"" << sx(m) << "\" y1=\"" << y0 << "\" x2=\"" << sx(m) << "\" y2=\""
        << y0 + ph << "\" stroke=\"#bbb\" stroke-dasharray=\"3,3\"/>\n";
    axis_ticks(o, ys, false, left, y0, y0 + ph);
    if (k + 1 == panels.size()) axis_ticks(o, xs, true, y0 + ph, left, left + pw);
    for (std::size_t si = 0; si < panels[k].series.size(); ++si) {
      const auto& s = panels[k].series[si];
      o << R"(<polyline fill="none" stroke=")" << s.color << R"(" stroke-width="1.5" points=")";
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        if (std::isfinite(s.y[i])) o << num(sx(s.x[i])) << "," << num(sy(s.y[i])) << " ";
      o << "\"/>\n<text x=\"" << left + pw + 10 << "\" y=\"" << y0 + 16 + 16 * si << "\" fill=\""
        << s.color << "\">" << ir::xml_escape(s.name) << "</text>\n";
    }
  }
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << h - 12 << R"(" text-anchor="middle">)"
    << ir::xml_escape(x_label) << "</text>\n</svg>\n";
  return o.str();
}

namespace {
// The stability map's plot area (pixels) and its class colours.
struct MapFrame {
  double w = 760, h = 560, left = 90, right = 170, top = 50, bottom = 70;
  double pw = w - left - right, ph = h - top - bottom;
  const Map& m;
  std::string color(int c) const {
    return c >= 0 && c < static_cast<int>(m.class_colors.size())
               ? m.class_colors[static_cast<std::size_t>(c)]
               : std::string("#888");
  }
};

// One or two axes: cells centred on the distinct coordinates of each axis.
void map_cells(std::ostringstream& o, const MapFrame& f) {
  const Map& m = f.m;
  const std::size_t na = m.axes.size();
  const double left = f.left, top = f.top, pw = f.pw, ph = f.ph;
  std::vector<std::vector<double>> vals(2);
  for (const auto& p : m.points)
    for (std::size_t a = 0; a < na; ++a) vals[a].push_back(p.coords[a]);
  if (na == 1) vals[1] = {0.0};
  for (auto& v : vals) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  const double cw = pw / static_cast<double>(vals[0].size());
  const double ch = (na == 1 ? ph / 3 : ph / static_cast<double>(vals[1].size()));
  auto index = [](const std::vector<double>& v, double x) {
    return static_cast<double>(std::lower_bound(v.begin(), v.end(), x) - v.begin());
  };
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const auto& p = m.points[i];
    const double cx = left + index(vals[0], p.coords[0]) * cw;
    const double cy = top + ph - (na == 1 ? ch : (index(vals[1], p.coords[1]) + 1) * ch);
    o << "<rect x=\"" << num(cx) << "\" y=\"" << num(cy) << "\" width=\"" << num(cw)
      << "\" height=\"" << num(ch) << "\" fill=\"" << f.color(p.cls) << "\"";
    if (static_cast<int>(i) == m.worst) o << R"( stroke="black" stroke-width="3")";
    o << "><title>" << ir::xml_escape(p.label) << "</title></rect>\n";
  }
  Span sx{vals[0].front(), vals[0].back()};
  sx.widen();
  axis_ticks(o, sx, true, top + ph, left + cw / 2, left + pw - cw / 2);
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << top + ph + 40 << R"(" text-anchor="middle">)"
    << ir::xml_escape(m.axes[0]) << "</text>\n";
  if (na == 2) {
    Span sy{vals[1].front(), vals[1].back()};
    sy.widen();
    axis_ticks(o, sy, false, left, top + ch / 2, top + ph - ch / 2);
    o << R"(<text x="20" y=")" << top + ph / 2 << "\" transform=\"rotate(-90 20 " << top + ph / 2
      << ")\" text-anchor=\"middle\">" << ir::xml_escape(m.axes[1]) << "</text>\n";
  }
}

// Three axes or more: parallel coordinates, one vertical axis per sweep axis, one polyline per
// point.
void map_parallel(std::ostringstream& o, const MapFrame& f) {
  const Map& m = f.m;
  const std::size_t na = m.axes.size();
  const double left = f.left, top = f.top, pw = f.pw, ph = f.ph;
  std::vector<Span> spans(na);
  for (const auto& p : m.points)
    for (std::size_t a = 0; a < na && a < p.coords.size(); ++a) spans[a].add(p.coords[a]);
  for (auto& s : spans) s.widen();
  auto ax = [&](std::size_t a) { return left + pw * static_cast<double>(a) / (na - 1); };
  for (std::size_t a = 0; a < na; ++a) {
    o << "<line x1=\"" << ax(a) << "\" y1=\"" << top << "\" x2=\"" << ax(a) << "\" y2=\""
      << top + ph << "\" stroke=\"#333\"/>\n<text x=\"" << ax(a) << "\" y=\"" << top + ph + 20
      << R"(" text-anchor="middle">)" << ir::xml_escape(m.axes[a]) << "</text>\n<text x=\"" << ax(a)
      << "\" y=\"" << top - 6 << R"(" text-anchor="middle">)" << num(spans[a].hi)
      << "</text>\n<text x=\"" << ax(a) << "\" y=\"" << top + ph + 36
      << R"(" text-anchor="middle">)" << num(spans[a].lo) << "</text>\n";
  }
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const auto& p = m.points[i];
    const bool worst = static_cast<int>(i) == m.worst;
    o << R"(<polyline fill="none" stroke=")" << (worst ? "black" : f.color(p.cls))
      << "\" stroke-width=\"" << (worst ? 3 : 1) << "\" opacity=\"" << (worst ? 1 : 0.6)
      << "\" points=\"";
    for (std::size_t a = 0; a < na; ++a) {
      const double fa = (p.coords[a] - spans[a].lo) / (spans[a].hi - spans[a].lo);
      o << num(ax(a)) << "," << num(top + ph - fa * ph) << " ";
    }
    o << "\"><title>" << ir::xml_escape(p.label) << "</title></polyline>\n";
  }
}
}  // namespace

std::string stability_map(const Map& m) {
  const MapFrame f{.m = m};
  std::ostringstream o;
  header(o, f.w, f.h, m.title);
  if (m.axes.size() <= 2)
    map_cells(o, f);
  else
    map_parallel(o, f);
  const double x = f.left + f.pw, top = f.top;
  for (std::size_t c = 0; c < m.class_names.size(); ++c)
    o << "<rect x=\"" << x + 20 << "\" y=\"" << top + 20 * c << R"(" width="14" )"
      << R"(height="14" fill=")" << f.color(static_cast<int>(c)) << "\"/><text x=\"" << x + 40
      << "\" y=\"" << top + 20 * c + 12 << "\">" << ir::xml_escape(m.class_names[c]) << "</text>\n";
  if (m.worst >= 0)
    o << "<text x=\"" << x + 20 << "\" y=\"" << top + 20 * m.class_names.size() + 20
      << "\">bold outline: worst case</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace mmca::simulation::svg
