#include "mmca/tools/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>

#include "mmca/tools/frontend_options.hpp"

namespace mmca::tools {
namespace {

std::string fmt(double v, int precision = 3) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(precision) << v;
  return o.str();
}

// SVG written by hand: axes, ticks, polylines, legend.

struct Series {
  std::string name;
  std::string color;
  std::vector<double> x, y;
};

struct Panel {
  std::string title;
  std::string y_label;
  std::vector<Series> series;
};

double nice_step(double range, int target_ticks) {
  if (!(range > 0.0)) return 1.0;
  const double raw = range / target_ticks;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * mag >= raw) return m * mag;
  }
  return 10.0 * mag;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string tick_label(double v, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  if (std::abs(v) < step * 1e-6) v = 0.0;
  return fmt(v, std::min(decimals, 6));
}

/// One figure of stacked panels sharing the time axis (s).
std::string svg_figure(const std::string& title, const std::vector<Panel>& panels) {
  const double width = 760.0;
  const double panel_h = 260.0;
  const double left = 80.0, right = 150.0, top = 50.0, gap = 70.0, bottom = 50.0;
  const double height = top + panels.size() * panel_h + (panels.size() - 1) * gap + bottom;
  double t_min = std::numeric_limits<double>::infinity();
  double t_max = -t_min;
  for (const auto& p : panels) {
    for (const auto& s : p.series) {
      for (double t : s.x) {
        t_min = std::min(t_min, t);
        t_max = std::max(t_max, t);
      }
    }
  }
  if (!(t_max > t_min)) {
    t_min = 0.0;
    t_max = 1.0;
  }
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height
    << "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << width / 2 << "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">"
    << xml_escape(title) << "</text>\n";
  const double plot_w = width - left - right;
  const double t_step = nice_step(t_max - t_min, 8);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const Panel& p = panels[k];
    const double y0 = top + k * (panel_h + gap);
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (const auto& s : p.series) {
      for (double v : s.y) {
        if (!std::isfinite(v)) continue;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    if (!(hi > lo)) {
      const double c = std::isfinite(lo) ? lo : 0.0;
      lo = c - 1.0;
      hi = c + 1.0;
    }
    const double pad = 0.06 * (hi - lo);
    lo -= pad;
    hi += pad;
    const double y_step = nice_step(hi - lo, 6);
    auto sx = [&](double t) { return left + (t - t_min) / (t_max - t_min) * plot_w; };
    auto sy = [&](double v) { return y0 + panel_h - (v - lo) / (hi - lo) * panel_h; };
    o << "<text x=\"" << left << "\" y=\"" << y0 - 10 << "\" font-size=\"13\">"
      << xml_escape(p.title) << "</text>\n";
    o << "<rect x=\"" << left << "\" y=\"" << y0 << "\" width=\"" << plot_w << "\" height=\""
      << panel_h << "\" fill=\"none\" stroke=\"#333\"/>\n";
    for (double v = std::ceil(lo / y_step) * y_step; v <= hi + 1e-12; v += y_step) {
      const double y = sy(v);
      o << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + plot_w << "\" y2=\""
        << y << "\" stroke=\"#ddd\"/>\n"
        << "<text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">"
        << tick_label(v, y_step) << "</text>\n";
    }
    for (double t = std::ceil(t_min / t_step) * t_step; t <= t_max + 1e-12; t += t_step) {
      const double x = sx(t);
      o << "<line x1=\"" << x << "\" y1=\"" << y0 << "\" x2=\"" << x << "\" y2=\"" << y0 + panel_h
        << "\" stroke=\"#eee\"/>\n"
        << "<text x=\"" << x << "\" y=\"" << y0 + panel_h + 16 << "\" text-anchor=\"middle\">"
        << tick_label(t, t_step) << "</text>\n";
    }
    o << "<text x=\"" << left + plot_w / 2 << "\" y=\"" << y0 + panel_h + 34
      << "\" text-anchor=\"middle\">time (s)</text>\n"
      << "<text transform=\"translate(" << 22 << "," << y0 + panel_h / 2
      << ") rotate(-90)\" text-anchor=\"middle\">" << xml_escape(p.y_label) << "</text>\n";
    for (std::size_t si = 0; si < p.series.size(); ++si) {
      const Series& s = p.series[si];
      o << "<polyline fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"1.5\" points=\"";
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.y[i])) continue;
        o << fmt(sx(s.x[i]), 1) << "," << fmt(sy(s.y[i]), 1) << " ";
      }
      o << "\"/>\n";
      const double ly = y0 + 18 + 18 * static_cast<double>(si);
      o << "<line x1=\"" << left + plot_w + 12 << "\" y1=\"" << ly - 4 << "\" x2=\""
        << left + plot_w + 36 << "\" y2=\"" << ly - 4 << "\" stroke=\"" << s.color
        << "\" stroke-width=\"2\"/>\n"
        << "<text x=\"" << left + plot_w + 42 << "\" y=\"" << ly << "\">" << xml_escape(s.name)
        << "</text>\n";
    }
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace

bool run_plots_available(const runtime::TraceTable& trace) {
  return trace.column("base_x") >= 0 && trace.column("ee_x") >= 0 && !trace.empty();
}

std::vector<std::string> write_run_plots(const std::string& dir, const runtime::TraceTable& trace,
                                         const sim::Deviation& deviation, const std::string& title,
                                         bool rotation) {
  const int c_base = trace.column("base_x");
  std::filesystem::create_directories(dir);
  std::vector<double> t;
  for (std::size_t i = 0; i < trace.size(); ++i) t.push_back(trace.time_s(i));
  auto series = [&](const std::string& name, const std::string& color, auto f) {
    Series s{name, color, t, {}};
    for (std::size_t i = 0; i < trace.size(); ++i) s.y.push_back(f(i));
    return s;
  };
  auto base_offset = [&](std::size_t i, int k) {
    return trace.value(i, c_base, k) - trace.value(0, c_base, k);
  };
  Panel base;
  if (rotation) {
    base.title = "(a) Base rotation (deg)";
    base.y_label = "rotation (deg)";
    base.series.push_back(series("theta", "#1f77b4",
                                 [&](std::size_t i) { return base_offset(i, 2) * 180.0 / M_PI; }));
  } else {
    base.title = "(a) Base translation (mm)";
    base.y_label = "translation (mm)";
    for (int a = 0; a < 2; ++a) {
      base.series.push_back(series(a == 0 ? "x" : "y", a == 0 ? "#1f77b4" : "#d62728",
                                   [&](std::size_t i) { return base_offset(i, a) * 1e3; }));
    }
  }
  Panel ee;
  ee.title = "(b) End-effector position (mm), centred on its initial position";
  ee.y_label = "deviation (mm)";
  const char* colors[3] = {"#1f77b4", "#d62728", "#2ca02c"};
  const char* names[3] = {"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a) {
    ee.series.push_back(
        series(names[a], colors[a], [&](std::size_t i) { return deviation.per_cycle_mm[i][a]; }));
  }
  const auto d = std::filesystem::path(dir);
  std::vector<std::string> written;
  write_file_atomically((d / "base.svg").string(), svg_figure(title, {base}));
  write_file_atomically((d / "ee.svg").string(), svg_figure(title, {ee}));
  write_file_atomically((d / "figure.svg").string(), svg_figure(title, {base, ee}));
  for (const char* f : {"base.svg", "ee.svg", "figure.svg"}) written.push_back((d / f).string());
  return written;
}

}  // namespace mmca::tools
