// mmca::plot: ticks by hand-worked examples and by their defining properties, viridis against
// matplotlib's published colour map, and every chart kind parsed back as XML with its data
// recovered through the rendered ticks (the tick labels are the oracle of the mapping).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <sstream>

#include "mmca/plot/plot.hpp"
#include "xml.hpp"

namespace {

using mmca::plot::Chart;
using mmca::plot::Figure;
using mmca::plot::HeatMap;
using mmca::plot::Polygon;
using mmca::plot::Series;

std::vector<mmca::plot::Point> parse_points(const std::string& s) {
  std::vector<mmca::plot::Point> out;
  std::istringstream in(s);
  std::string pair;
  while (in >> pair) {
    const auto comma = pair.find(',');
    out.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
  }
  return out;
}

// pixel = a + b * value, fitted through the first and last rendered tick of one axis.
struct Map {
  double a = 0, b = 1;
  double value(double px) const { return (px - a) / b; }
};

Map axis_map(const xmltest::Element& root, const std::string& cls, bool x) {
  const auto ticks = root.by_class(cls);
  REQUIRE(ticks.size() >= 2);
  auto pos = [&](const xmltest::Element* t) {
    const auto lines = t->by_name("line");
    REQUIRE(lines.size() == 1);
    return std::stod(lines[0]->attr(x ? "x1" : "y1"));
  };
  const double v0 = std::stod(ticks.front()->attr("data-value"));
  const double v1 = std::stod(ticks.back()->attr("data-value"));
  const double p0 = pos(ticks.front()), p1 = pos(ticks.back());
  Map m;
  m.b = (p1 - p0) / (v1 - v0);
  m.a = p0 - m.b * v0;
  return m;
}

std::string squeeze(std::string s) {
  std::erase_if(s, [](char c) { return c == '\n' || c == ' '; });
  return s;
}

int channel(const std::string& hex, int c) {
  return std::stoi(hex.substr(1 + 2 * c, 2), nullptr, 16);
}

}  // namespace

TEST_CASE("nice_ticks: hand-worked ranges", "[plot]") {
  using mmca::plot::nice_ticks;
  CHECK(nice_ticks(0, 10, 5) == std::vector<double>{0, 2, 4, 6, 8, 10});
  CHECK(nice_ticks(0, 1, 4) == std::vector<double>{0, 0.25, 0.5, 0.75, 1});
  CHECK(nice_ticks(-3, 3, 6) == std::vector<double>{-3, -2, -1, 0, 1, 2, 3});
  CHECK(nice_ticks(0.13, 0.91, 4) == std::vector<double>{0.2, 0.4, 0.6, 0.8});
  CHECK(nice_ticks(1, 1, 5).empty());
  CHECK(nice_ticks(0, NAN, 5).empty());
  CHECK(mmca::plot::tick_label(0.25, 0.25) == "0.25");
  CHECK(mmca::plot::tick_label(2.5, 2.5) == "2.5");
  CHECK(mmca::plot::tick_label(-1e-17, 0.1) == "0.0");
  CHECK(mmca::plot::tick_label(1500, 500) == "1500");
}

TEST_CASE("nice_ticks: steps of 1 - 2 - 2.5 - 5 x 10^k - inside the range - about target many",
          "[plot]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> centre(-1e3, 1e3), logspan(-6, 6);
  for (int k = 0; k < 2000; ++k) {
    const double span = std::pow(10.0, logspan(rng)), lo = centre(rng), hi = lo + span;
    const int target = 3 + k % 8;
    const auto t = mmca::plot::nice_ticks(lo, hi, target);
    INFO("[" << lo << ", " << hi << "] target " << target);
    REQUIRE(t.size() >= 2);
    CHECK(static_cast<int>(t.size()) <= 2 * target + 1);  // a finer step only when < 2 fit
    CHECK(static_cast<int>(t.size()) >= target / 3);
    // The measured step, snapped to the nearest 1, 2, 2.5, 5 x 10^k (a difference of two large
    // ticks carries their rounding), then checked to be within 1e-6 of it.
    const double measured = t[1] - t[0];
    const double mag = std::pow(10.0, std::floor(std::log10(measured)));
    double step = 0.0;
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
      if (step == 0.0 || std::abs(m * mag - measured) < std::abs(step - measured)) step = m * mag;
    const bool nice = std::abs(measured - step) < 1e-6 * step;
    CHECK(nice);
    for (std::size_t i = 0; i < t.size(); ++i) {
      CHECK(t[i] >= lo - step * 1e-6);  // a tick on an end may round across it
      CHECK(t[i] <= hi + step * 1e-6);
      if (i) CHECK(std::abs(t[i] - t[i - 1] - step) < step * 1e-6);
      const double q = t[i] / step;  // a multiple of the step (to the ticks' own rounding)
      CHECK(std::abs(q - std::round(q)) < 1e-6 + 1e-12 * std::abs(q));
    }
    // No room for one more tick on either side.
    CHECK(t.front() - step < lo);
    CHECK(t.back() + step > hi);
  }
}

TEST_CASE("viridis matches matplotlib's published colour map", "[plot]") {
  using mmca::plot::viridis;
  CHECK(viridis(0.0) == "#440154");
  CHECK(viridis(1.0) == "#fde725");
  CHECK(viridis(0.5) == "#21918c");
  CHECK(viridis(-3.0) == "#440154");
  CHECK(viridis(7.0) == "#fde725");
  // matplotlib.cm.viridis at points between the samples (256-entry table), within 3/255.
  const std::vector<std::pair<double, std::string>> ref = {
      {0.05, "#471365"}, {0.3, "#355f8d"}, {0.77, "#69cd5b"}, {0.95, "#dfe318"}};
  for (const auto& [t, hex] : ref) {
    const std::string got = viridis(t);
    INFO(t << ": " << got << " vs " << hex);
    for (int c = 0; c < 3; ++c) CHECK(std::abs(channel(got, c) - channel(hex, c)) <= 3);
  }
}

TEST_CASE("a line chart: well formed - data recovered through the ticks - NaN breaks", "[plot]") {
  Chart c;
  c.title = "y = x^2 & <friends>";
  c.x = mmca::plot::axis("time", "s");
  c.y = mmca::plot::axis("height", "m");
  Series s = mmca::plot::line("x\"sq\"", {}, {});
  for (int i = 0; i <= 30; ++i) {
    s.x.push_back(i * 0.1);
    s.y.push_back(i == 15 ? NAN : (i * 0.1) * (i * 0.1));
  }
  c.series.push_back(s);
  c.series.push_back(mmca::plot::scatter("dots", {0.5, 2.0}, {4.0, 1.0}));
  const std::string svg = mmca::plot::to_svg(c);
  const auto root = xmltest::parse(svg);
  CHECK(root->name == "svg");
  CHECK(root->attr("xmlns") == "http://www.w3.org/2000/svg");
  CHECK(root->has_class("mmca-plot"));
  CHECK(root->by_class("title").at(0)->all_text() == "y = x^2 & <friends>");
  CHECK(root->by_class("x-title").at(0)->all_text() == "time (s)");
  CHECK(root->by_class("y-title").at(0)->all_text() == "height (m)");
  const auto series = root->by_class("series");
  REQUIRE(series.size() == 2);
  CHECK(series[0]->attr("data-name") == "x\"sq\"");
  const auto lines = series[0]->by_name("polyline");
  REQUIRE(lines.size() == 2);  // broken at the NaN
  const Map mx = axis_map(*root, "x-tick", true), my = axis_map(*root, "y-tick", false);
  std::vector<mmca::plot::Point> pts;
  for (const auto* l : lines)
    for (const auto& p : parse_points(l->attr("points"))) pts.push_back(p);
  REQUIRE(pts.size() == 30);
  std::size_t k = 0;
  for (int i = 0; i <= 30; ++i) {
    if (i == 15) continue;
    CHECK_THAT(mx.value(pts[k].x), Catch::Matchers::WithinAbs(i * 0.1, 1e-3));
    CHECK_THAT(my.value(pts[k].y), Catch::Matchers::WithinAbs(i * 0.1 * i * 0.1, 1e-3));
    ++k;
  }
  const auto dots = series[1]->by_name("circle");
  REQUIRE(dots.size() == 2);
  CHECK_THAT(mx.value(std::stod(dots[1]->attr("cx"))), Catch::Matchers::WithinAbs(2.0, 1e-3));
  CHECK_THAT(my.value(std::stod(dots[1]->attr("cy"))), Catch::Matchers::WithinAbs(1.0, 1e-3));
  CHECK(dots[1]->by_name("title").at(0)->text == "dots: 2, 1");
  // The y range covers the data (0..9) with the 5 % padding: ticks span at least 0..8.
  const auto yt = root->by_class("y-tick");
  CHECK(std::stod(yt.front()->attr("data-value")) <= 0.0);
  CHECK(std::stod(yt.back()->attr("data-value")) >= 8.0);
  const auto legend = root->by_class("legend");
  REQUIRE(legend.size() == 1);
  CHECK(squeeze(legend[0]->all_text()) == "x\"sq\"dots");
}

TEST_CASE("equal aspect: a unit square is drawn square - fixed ranges are kept", "[plot]") {
  Chart c;
  c.equal_aspect = true;
  c.width = 700;
  c.height = 300;
  c.polygons.push_back(mmca::plot::polygon("cell", {{0, 0}, {1, 0}, {1, 1}, {0, 1}}));
  c.series.push_back(mmca::plot::line("", {-5, 5}, {0, 0.5}));
  const auto root = xmltest::parse(mmca::plot::to_svg(c));
  const auto polys = root->by_class("polygon");
  REQUIRE(polys.size() == 1);
  const auto p = parse_points(polys[0]->attr("points"));
  REQUIRE(p.size() == 4);
  const double w = p[1].x - p[0].x, h = p[1].y - p[2].y;
  CHECK(w > 10);
  CHECK_THAT(w, Catch::Matchers::WithinAbs(h, 0.02));
  CHECK(polys[0]->by_name("title").at(0)->text == "cell");

  Chart f;
  f.x.min = 0;
  f.x.max = 100;
  f.series.push_back(mmca::plot::line("a", {10, 20}, {1, 2}));
  const auto r2 = xmltest::parse(mmca::plot::to_svg(f));
  const auto xt = r2->by_class("x-tick");
  CHECK(std::stod(xt.front()->attr("data-value")) == 0.0);
  CHECK(std::stod(xt.back()->attr("data-value")) == 100.0);
}

TEST_CASE("heat maps: one cell per value - edges tile the area - colours by value", "[plot]") {
  HeatMap m;
  m.x = {0.2, 0.4, 0.6, 0.8, 1.0};
  m.y = {1, 2, 3};
  m.label = "peak error (mm)";
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 5; ++i) m.values.push_back(j * 5 + i);
  m.values[7] = NAN;
  Chart c;
  c.heatmap = m;
  c.x = mmca::plot::axis("Pull.Speed", "rad/s");
  c.y = mmca::plot::axis("gain");
  const auto root = xmltest::parse(mmca::plot::to_svg(c));
  const auto cells = root->by_class("heat-cell");
  REQUIRE(cells.size() == 15);
  const Map mx = axis_map(*root, "x-tick", true);
  // Cell (i, j): the left edge halfway between centres; adjacent cells share their edges.
  for (std::size_t k = 0; k < 15; ++k) {
    const double x0 = mx.value(std::stod(cells[k]->attr("x")));
    const double x1 = mx.value(std::stod(cells[k]->attr("x")) + std::stod(cells[k]->attr("width")));
    CHECK_THAT(x0, Catch::Matchers::WithinAbs(0.1 + 0.2 * static_cast<double>(k % 5), 1e-3));
    CHECK_THAT(x1, Catch::Matchers::WithinAbs(0.3 + 0.2 * static_cast<double>(k % 5), 1e-3));
  }
  CHECK(cells[0]->attr("fill") == mmca::plot::viridis(0.0));
  CHECK(cells[14]->attr("fill") == mmca::plot::viridis(1.0));
  CHECK(cells[7]->attr("data-value") == "nan");
  CHECK(cells[7]->by_name("title").at(0)->text == "0.6, 2: no data");
  REQUIRE(root->by_class("colorbar").size() == 1);
  CHECK(root->by_class("colorbar")[0]->all_text().find("peak error (mm)") != std::string::npos);

  HeatMap cat;
  cat.x = {1, 2};
  cat.y = {1};
  cat.values = {0, 1};
  cat.categories = {"stable", "unstable"};
  cat.colors = {"#2ca02c", "#d62728"};
  Chart cc;
  cc.heatmap = cat;
  const auto r2 = xmltest::parse(mmca::plot::to_svg(cc));
  CHECK(r2->by_class("colorbar").empty());
  const auto c2 = r2->by_class("heat-cell");
  REQUIRE(c2.size() == 2);
  CHECK(c2[1]->attr("fill") == "#d62728");
  CHECK(c2[1]->by_name("title").at(0)->text == "2, 1: unstable");
  CHECK(squeeze(r2->by_class("legend").at(0)->all_text()) == "stableunstable");
}

TEST_CASE("figures stack panels - explicit ticks label Gantt rows", "[plot]") {
  Chart a;
  a.title = "(a)";
  a.height = 200;
  a.series.push_back(mmca::plot::line("x", {0, 1}, {0, 1}));
  Chart g;
  g.title = "(b) nodes";
  g.height = 150;
  g.y.ticks = {{0.0, "Approach"}, {1.0, "Grasp"}};
  g.polygons.push_back(mmca::plot::polygon("Approach", {{0, -0.4}, {2, -0.4}, {2, 0.4}, {0, 0.4}}));
  g.polygons.back().label = "Approach";
  g.polygons.push_back(mmca::plot::polygon("Grasp", {{2, 0.6}, {3, 0.6}, {3, 1.4}, {2, 1.4}}));
  const auto root = xmltest::parse(mmca::plot::to_svg(Figure{"run", {a, g}, "fig"}));
  CHECK(root->attr("id") == "fig");
  CHECK(root->attr("height") == "380");  // 30 title + 200 + 150
  CHECK(root->by_class("chart").size() == 2);
  const auto rows = root->by_class("y-tick");
  std::vector<std::string> labels;
  for (const auto* r : rows)
    if (r->parent && r->parent->parent && r->all_text() != "" &&
        (r->all_text() == "Approach" || r->all_text() == "Grasp"))
      labels.push_back(r->all_text());
  CHECK(labels == std::vector<std::string>{"Approach", "Grasp"});
  CHECK(root->by_class("polygon-label").at(0)->all_text() == "Approach");
}

TEST_CASE("degenerate input draws an empty but valid chart", "[plot]") {
  Chart c;
  c.series.push_back(mmca::plot::line("nan", {NAN, 1}, {2, INFINITY}));
  c.polygons.push_back(mmca::plot::polygon("two points", {{0, 0}, {1, 1}}));
  c.heatmap = HeatMap{};
  const auto root = xmltest::parse(mmca::plot::to_svg(c));
  CHECK(root->by_name("polyline").empty());
  CHECK(root->by_class("polygon").empty());
  CHECK(root->by_class("x-tick").size() >= 2);
  Chart flat;
  flat.series.push_back(mmca::plot::line("", {1, 1}, {3, 3}));
  const auto r2 = xmltest::parse(mmca::plot::to_svg(flat));
  CHECK(r2->by_name("polyline").size() == 1);
}
