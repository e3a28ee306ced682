// The figures of `mmca run --plot DIR`, drawn with mmca::plot (plot/include/mmca/plot/plot.hpp).
#include "mmca/tools/run_plots.hpp"

#include <cmath>
#include <filesystem>

#include "mmca/ir/units.hpp"
#include "mmca/plot/plot.hpp"
#include "mmca/tools/frontend_options.hpp"

namespace mmca::tools {
namespace {
// Standalone .svg files carry the XML declaration (inline SVG in HTML must not).
const std::string kProlog = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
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
    std::vector<double> y;
    for (std::size_t i = 0; i < trace.size(); ++i) y.push_back(f(i));
    return plot::line(name, t, std::move(y), color);
  };
  auto base_offset = [&](std::size_t i, int k) {
    return trace.value(i, c_base, k) - trace.value(0, c_base, k);
  };
  plot::Chart base;
  base.x = plot::axis("time", "s");
  base.height = 340;
  if (rotation) {
    base.title = "(a) Base rotation";
    base.y = plot::axis("rotation", "deg");
    base.series.push_back(series("theta", "#1f77b4",
                                 [&](std::size_t i) { return base_offset(i, 2) * 180.0 / M_PI; }));
  } else {
    base.title = "(a) Base translation";
    base.y = plot::axis("translation", "mm");
    for (int a = 0; a < 2; ++a) {
      base.series.push_back(series(a == 0 ? "x" : "y", a == 0 ? "#1f77b4" : "#d62728",
                                   [&](std::size_t i) { return base_offset(i, a) * 1e3; }));
    }
  }
  plot::Chart ee;
  ee.title = "(b) End-effector position, centred on its initial position";
  ee.x = plot::axis("time", "s");
  ee.y = plot::axis("deviation", "mm");
  ee.height = 340;
  const char* colors[3] = {"#1f77b4", "#d62728", "#2ca02c"};
  const char* names[3] = {"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a) {
    ee.series.push_back(
        series(names[a], colors[a], [&](std::size_t i) { return deviation.per_cycle_mm[i][a]; }));
  }
  const auto d = std::filesystem::path(dir);
  std::vector<std::string> written;
  write_file_atomically((d / "base.svg").string(),
                        kProlog + plot::to_svg(plot::Figure{title, {base}, ""}));
  write_file_atomically((d / "ee.svg").string(),
                        kProlog + plot::to_svg(plot::Figure{title, {ee}, ""}));
  write_file_atomically((d / "figure.svg").string(),
                        kProlog + plot::to_svg(plot::Figure{title, {base, ee}, ""}));
  for (const char* f : {"base.svg", "ee.svg", "figure.svg"}) written.push_back((d / f).string());
  return written;
}

std::vector<plot::Span> node_spans(const runtime::TraceTable& trace, const ir::Program& program,
                                   const std::vector<runtime::TransitionRow>& rows) {
  std::vector<plot::Span> spans;
  if (trace.empty()) return spans;
  const double t_end = trace.time_s(trace.size() - 1);
  std::string node = program.node_name(program.initial_node);
  double t0 = trace.time_s(0);
  for (const auto& r : rows) {
    if (r.kind == "ignored" || r.automaton != 0) continue;
    spans.push_back({r.from, t0, r.t_s});
    node = r.to;
    t0 = r.t_s;
  }
  if (node != "End") spans.push_back({node, t0, std::max(t0, t_end)});
  return spans;
}

std::vector<std::string> write_timeline_plots(const std::string& dir,
                                              const runtime::TraceTable& trace,
                                              const ir::Program& program,
                                              const std::vector<runtime::TransitionRow>& rows,
                                              const std::string& title) {
  std::filesystem::create_directories(dir);
  const auto d = std::filesystem::path(dir);
  std::vector<std::string> rows_names;
  for (const auto& n : program.nodes) rows_names.push_back(n.name);
  rows_names.emplace_back("End");
  std::vector<std::string> written;
  const std::string nodes = (d / "nodes.svg").string();
  write_file_atomically(
      nodes,
      kProlog + plot::to_svg(plot::Figure{
                    title,
                    {plot::gantt("Active node", node_spans(trace, program, rows), rows_names)},
                    ""}));
  written.push_back(nodes);
  plot::Chart model;
  model.title = "Model variables (the state at the end of each cycle's step)";
  model.x = plot::axis("time", "s");
  model.y = plot::axis("value", "SI");
  model.height = 340;
  std::vector<double> t;
  for (std::size_t i = 0; i < trace.size(); ++i) t.push_back(trace.time_s(i));
  for (const auto& v : program.variables) {
    const int c = trace.column("model." + v.name);
    if (v.builtin || c < 0) continue;
    std::vector<double> y;
    for (std::size_t i = 0; i < trace.size(); ++i) y.push_back(trace.value(i, c));
    model.series.push_back(plot::line(v.name + " (" + ir::to_string(v.dim) + ")", t, y));
  }
  if (!model.series.empty()) {
    const std::string f = (d / "model.svg").string();
    write_file_atomically(f, kProlog + plot::to_svg(plot::Figure{title, {model}, ""}));
    written.push_back(f);
  }
  return written;
}

}  // namespace mmca::tools
