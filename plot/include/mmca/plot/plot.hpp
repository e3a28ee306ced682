// mmca::plot — small SVG charts: line plots, scatter, filled 2-D polygons (reach-set
// projections, top views, Gantt bars), heat maps (sweep / stability maps), with axes, "nice"
// ticks, units, legends and titles. Standard library only.
//
// Usage:
//   plot::Chart c;
//   c.title = "Base translation";
//   c.x = plot::axis("time", "s");
//   c.y = plot::axis("translation", "mm");
//   c.series.push_back(plot::line("x", t, bx));                  // a polyline
//   c.series.push_back(plot::scatter("probe", px, py));          // dots with hover values
//   c.polygons.push_back(plot::polygon("reach set", {{0, 0}, {1, 0}, {1, 1}}));
//   std::string svg = plot::to_svg(c);                      // a standalone <svg> element
//   std::string fig = plot::to_svg(plot::Figure{"Run", {c, c2}});  // panels stacked
//
// Output is one <svg xmlns=...> element (no XML prolog), so the same text is a valid .svg file
// and can be inlined into HTML. Every drawn element carries a class (mmca-plot, series,
// polygon, heat-cell, legend, tick) and series/polygons a data-name, so pages and tests can
// find them; scatter markers, polygons and heat cells carry a <title> (hover tooltip).
//
// Ranges: an axis without fixed min/max spans the data padded by 5 %; a degenerate span (all
// values equal) is widened by ±1. Non-finite values are skipped (a NaN y breaks a line). With
// equal_aspect, one data unit is the same length on both axes (the shorter span is widened
// about its centre). Colours are CSS strings; empty means palette(index of the series).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mmca::plot {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

struct Tick {
  double value = 0.0;
  std::string label;
};

struct Axis {
  std::string label;               // the quantity, e.g. "time"
  std::string unit;                // shown as "label (unit)"; empty: no unit
  std::optional<double> min, max;  // fixed range ends (default: the data's, padded)
  std::vector<Tick> ticks;         // explicit ticks (e.g. Gantt rows); empty: nice_ticks()
};

struct Series {
  std::string name;          // legend entry; empty: not in the legend
  std::vector<double> x, y;  // equal lengths (extra values of the longer one are ignored)
  std::string color;         // empty: palette(i)
  bool line = true;          // a polyline through the points
  double marker = 0.0;       // radius (px) of a dot at every point; 0: none
  bool dashed = false;
  double width = 1.5;  // line width, px
};

struct Polygon {
  std::string name;           // legend entry (once per distinct name); empty: none
  std::vector<Point> points;  // the boundary, closed implicitly; fewer than 3 are skipped
  std::string fill;           // empty: palette(i)
  std::string stroke;         // empty: the fill colour
  double opacity = 0.35;      // of the fill
  std::string tooltip;        // hover text; empty: the name
  std::string label;          // text drawn at the centroid (e.g. a Gantt bar's node)
  std::vector<std::pair<std::string, std::string>> data;  // written as data-KEY="VALUE"
};

/// A grid of cells coloured by value. Cell (i, j) is centred at (x[i], y[j]); its edges lie
/// halfway to the neighbouring centres (the outer cells are symmetric).
struct HeatMap {
  std::vector<double> x, y;    // ascending centres, nx and ny values
  std::vector<double> values;  // ny*nx, row-major: values[j*nx + i]; non-finite: "no data"
  std::string label;           // the colour bar's quantity with its unit, e.g. "peak error (mm)"
  std::optional<double> min, max;  // colour range (default: the finite data's)
  // Categorical maps (e.g. stable / unstable / unknown): values are indices into categories,
  // drawn with colors (default palette) and a legend instead of the viridis colour bar.
  std::vector<std::string> categories;
  std::vector<std::string> colors;
};

struct Chart {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  std::vector<Polygon> polygons;   // drawn under the series
  std::optional<HeatMap> heatmap;  // drawn under everything
  bool equal_aspect = false;       // same length per data unit on both axes
  bool legend = true;              // legend right of the plot area
  double width = 720.0;            // px, the whole chart with margins
  double height = 380.0;
  std::string id;  // the <svg> id attribute (optional)
};

/// Panels stacked vertically, each with its own axes, under one title.
struct Figure {
  std::string title;
  std::vector<Chart> panels;
  std::string id;
};

// Builders (the structs are plain aggregates; these spare callers the field lists that
// -Wmissing-field-initializers asks for).
Axis axis(std::string label, std::string unit = "");
Series line(std::string name, std::vector<double> x, std::vector<double> y, std::string color = "");
Series scatter(std::string name, std::vector<double> x, std::vector<double> y,
               std::string color = "", double radius = 3.0);
Polygon polygon(std::string name, std::vector<Point> points, std::string fill = "");

/// One bar of a Gantt chart: `row` was active from t0 to t1.
struct Span {
  std::string row;
  double t0 = 0.0, t1 = 0.0;
};

/// A Gantt chart ("which node was active when"): one named row per entry of `rows` (top
/// down), a bar per span (spans of rows not listed are skipped), time on x in s. Bars carry
/// data-t0/data-t1 (s) and the tooltip "ROW: T0 s to T1 s".
Chart gantt(const std::string& title, const std::vector<Span>& spans,
            const std::vector<std::string>& rows);

std::string to_svg(const Chart& chart);
std::string to_svg(const Figure& figure);

// ---- helpers (also used by the pages that embed the charts) --------------------------------

/// Ticks covering [lo, hi]: multiples of a step 1, 2, 2.5 or 5 × 10^k, the smallest such step
/// that gives at most `target` + 1 ticks, or a finer one if that gives fewer than 2. Every
/// value lies in [lo, hi] (to 1e-6 of a step). Empty if lo >= hi or either is not finite.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
/// The step nice_ticks(lo, lo + span, target) starts from.
double nice_step(double span, int target = 6);
/// A tick label: `v` with as many decimals as `step` needs ("-0" printed as "0").
std::string tick_label(double v, double step);
/// The i-th colour of the Tableau 10 palette (cycling).
std::string palette(std::size_t i);
/// Matplotlib's viridis colour map at t in [0, 1] (clamped), as "#rrggbb".
std::string viridis(double t);

}  // namespace mmca::plot
