// Minimal SVG figures of simulations and sweeps (hand-written: axes, ticks, polylines, cells).
// A stop-gap until a shared plotting module exists; self-contained so that it can move there.
#pragma once

#include <string>
#include <vector>

namespace mmca::simulation::svg {

struct Series {
  std::string name;
  std::string color;
  std::vector<double> x, y;
};

/// Stacked panels sharing the x axis; `markers` are x positions drawn as dashed lines (events).
struct Panel {
  std::string title;
  std::vector<Series> series;
};
std::string time_series(const std::string& title, const std::string& x_label,
                        const std::vector<Panel>& panels, const std::vector<double>& markers = {});

/// One sweep point of a map: coordinates on each axis, a class index, a label for hovering.
struct Point {
  std::vector<double> coords;
  int cls = 0;
  std::string label;
};
struct Map {
  std::string title;
  std::vector<std::string> axes;          // axis names (1 or more)
  std::vector<std::string> class_names;   // legend
  std::vector<std::string> class_colors;  // one per class
  std::vector<Point> points;
  int worst = -1;  // index of the point to mark (the worst case), -1: none
};
/// 1 axis: a strip of cells; 2 axes: a heat map of cells (nearest point per cell);
/// more: parallel coordinates, one polyline per point.
std::string stability_map(const Map& map);

}  // namespace mmca::simulation::svg
