// The time line of a run (`mmca run` JSON and its --trace CSV) or a simulation (`mmca
// simulate` JSON and its --trace CSV): a Gantt bar of the active node and the state plots.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mmca/plot/plot.hpp"
#include "page_parts.hpp"

namespace mmca::report {

int Trace::column(const std::string& name) const {
  auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

Trace parse_trace_csv(const std::string& text) {
  Trace t;
  std::istringstream in(text);
  std::string line;
  int node_col = -1, n = 0;
  auto fields = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream s(l);
    std::string x;
    while (std::getline(s, x, ',')) f.push_back(x);
    if (!l.empty() && l.back() == ',') f.emplace_back();
    return f;
  };
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto f = fields(line);
    if (n == 1) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] == "node")
          node_col = static_cast<int>(i);
        else
          t.columns.push_back(f[i]);
      }
      if (t.column("t") < 0) throw std::runtime_error("line 1: no column 't' in the header");
      continue;
    }
    if (f.size() != t.columns.size() + (node_col >= 0 ? 1 : 0))
      throw std::runtime_error("line " + std::to_string(n) + ": " + std::to_string(f.size()) +
                               " fields, the header has " +
                               std::to_string(t.columns.size() + (node_col >= 0)));
    std::vector<double> row;
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (static_cast<int>(i) == node_col) {
        t.node.push_back(f[i]);
        continue;
      }
      std::size_t used = 0;
      double v = NAN;
      try {
        v = std::stod(f[i], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != f[i].size() && f[i] != "nan")
        throw std::runtime_error("line " + std::to_string(n) + ": '" + f[i] + "' is not a number");
      row.push_back(v);
    }
    if (node_col < 0) t.node.emplace_back();
    t.values.push_back(std::move(row));
  }
  if (t.columns.empty()) throw std::runtime_error("line 1: empty trace (no header)");
  return t;
}

namespace {

using Interval = plot::Span;  // row = the node

// Node intervals from a run's transitions or a simulation's events (each names its `from`).
std::vector<Interval> intervals(const nlohmann::json& list, const char* time_key, double t_end) {
  std::vector<Interval> out;
  double t0 = 0.0;
  for (const auto& e : list) {
    if (e.value("kind", "") == "ignored" || e.value("ignored", false)) continue;
    const double t = e.value(time_key, t0);
    out.push_back({str(e, "from", "?"), t0, t});
    t0 = t;
    const std::string to = str(e, "to", "");
    if (!to.empty() && to != "End" && &e == &list.back()) out.push_back({to, t0, t_end});
  }
  return out;
}

std::vector<Interval> intervals_of_trace(const Trace& tr) {
  std::vector<Interval> out;
  const int ct = tr.column("t");
  for (std::size_t i = 0; i < tr.values.size(); ++i) {
    const double t = tr.values[i][static_cast<std::size_t>(ct)];
    if (out.empty() || out.back().row != tr.node[i])
      out.push_back({tr.node[i], t, t});
    else
      out.back().t1 = t;
  }
  for (std::size_t k = 0; k + 1 < out.size(); ++k) out[k].t1 = out[k + 1].t0;
  return out;
}

std::string gantt(const std::vector<Interval>& iv, const std::vector<std::string>& nodes) {
  std::vector<std::string> rows = nodes;
  rows.emplace_back("End");
  return figure(plot::to_svg(plot::gantt("Active node", iv, rows)));
}

// One chart of trace columns against t (every `stride`-th row: at most ~2000 points).
std::string trace_chart(const Trace& tr, const std::string& title, const std::string& unit,
                        const std::vector<std::string>& cols) {
  plot::Chart c;
  c.title = title;
  c.x = plot::axis("time", "s");
  c.y = plot::axis("", unit);
  c.height = 300;
  const int ct = tr.column("t");
  const std::size_t stride = std::max<std::size_t>(1, tr.values.size() / 2000);
  for (const auto& name : cols) {
    const int k = tr.column(name);
    if (k < 0) continue;
    std::vector<double> x, y;
    for (std::size_t i = 0; i < tr.values.size(); i += stride) {
      x.push_back(tr.values[i][static_cast<std::size_t>(ct)]);
      y.push_back(tr.values[i][static_cast<std::size_t>(k)]);
    }
    c.series.push_back(plot::line(name, std::move(x), std::move(y)));
  }
  return c.series.empty() ? "" : figure(plot::to_svg(c));
}

std::string trace_plots(const Trace& tr) {
  if (tr.column("q1") >= 0) {  // an `mmca run --trace` file: robot columns, model.* variables
    std::vector<std::string> model;
    for (const auto& c : tr.columns)
      if (c.rfind("model.", 0) == 0) model.push_back(c);
    return trace_chart(tr, "Joint angles", "rad", {"q1", "q2", "q3", "q4", "q5", "q6"}) +
           trace_chart(tr, "Base pose", "m, rad", {"base_x", "base_y", "base_th"}) +
           trace_chart(tr, "End-effector deviation from its start", "mm",
                       {"dev_x_mm", "dev_y_mm", "dev_z_mm"}) +
           trace_chart(tr, "Model variables (at the end of each cycle's step)", "SI", model);
  }
  std::vector<std::string> vars;  // an `mmca simulate --trace` file: the model variables
  for (const auto& c : tr.columns)
    if (c != "t") vars.push_back(c);
  return trace_chart(tr, "Model variables", "SI", vars);
}

}  // namespace

std::string section_timeline(const PageInput& in) {
  std::ostringstream o;
  o << "<section id=\"timeline\"><h2>Time line</h2>\n";
  std::vector<Interval> iv;
  if (in.run) {
    iv = intervals(array_of(*in.run, "transitions"), "t", in.run->value("end_time_s", 0.0));
    o << "<p>From <code>mmca run</code>: " << esc(str(*in.run, "mode", "")) << " time, "
      << esc(str(*in.run, "cycles", "?")) << " cycles at " << esc(str(*in.run, "rate_hz", "?"))
      << " Hz, stopped: " << esc(str(*in.run, "stop_reason", "?")) << ".</p>\n";
  } else if (in.simulate) {
    iv = intervals(array_of(*in.simulate, "events"), "time",
                   object_of(*in.simulate, "final").value("time", 0.0));
    o << "<p>From <code>mmca simulate</code>: " << esc(str(*in.simulate, "result", ""))
      << ".</p>\n";
  } else if (in.trace) {
    iv = intervals_of_trace(*in.trace);
  }
  if (iv.empty() && !in.trace) {
    o << missing("a run or a simulation.",
                 "Run " +
                     code("mmca run " + in.spec + " --format json --trace trace.csv > run.json") +
                     " and pass " + code("--from run.json,trace.csv") + ", or " +
                     code("mmca report " + in.spec + " --run") + ".");
    o << "</section>\n";
    return o.str();
  }
  if (!iv.empty()) o << gantt(iv, in.nodes);
  if (in.trace)
    o << trace_plots(*in.trace);
  else
    o << missing("the state plots.",
                 "Pass the run's " + code("--trace") + " CSV with " + code("--from") + ".");
  o << "</section>\n";
  return o.str();
}

}  // namespace mmca::report
