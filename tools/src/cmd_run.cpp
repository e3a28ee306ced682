// mmca run SPEC: runs a spec (or a compiled .ir.json) on the runtime engine against an interface
// backend (the simulated Puma560_XR4000 by default), in simulated time unless --realtime.
//
// Prints every transition with its time, the cycle statistics and, when the interface reports
// the end-effector (the sim's probe columns), its peak and RMS deviation from where it was at the
// first cycle: the seed paper's Figures 6 and 7. --trace writes a CSV of every cycle, --plot an
// SVG figure of the base motion and the end-effector deviation.
//
// Exit status: 0 the run ended (End reached or the duration elapsed), 1 errors in the spec or in
// binding it to the interface, 2 usage or I/O errors, 3 a runtime fault (the safe stop was taken:
// the reason is printed).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/ir/ir_json.hpp"
#include "mmca/runtime/engine.hpp"
#include "mmca/sim/register.hpp"
#include "mmca/sim/sim_interface.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"

namespace mmca::tools {
namespace {

constexpr int kExitFault = 3;

struct RunOptions {
  FrontendOptions front;
  std::string format = "text";
  std::string backend = "sim";
  double rate_hz = 0.0;
  double duration_s = 0.0;
  std::string scenario = "none";
  double speed = 0.0;
  double odometry_delay_s = 0.1;
  double odometry_rate_hz = 10.0;
  std::string estimator = "none";
  std::string trace;
  std::string plot;
  bool realtime = false;
  std::vector<std::string> init;
  std::vector<std::string> sim;
  std::vector<std::string> events;
  int substeps = 4;
};

// ---- small helpers --------------------------------------------------------------------------

bool split_pair(const std::string& s, char sep, std::string& key, std::string& value) {
  const auto pos = s.find(sep);
  if (pos == std::string::npos || pos == 0 || pos + 1 >= s.size()) return false;
  key = s.substr(0, pos);
  value = s.substr(pos + 1);
  return true;
}

bool parse_double(const std::string& s, double& out) {
  std::size_t used = 0;
  try {
    out = std::stod(s, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == s.size() && std::isfinite(out);
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(precision) << v;
  return o.str();
}

// ---- SVG plots (written by hand: axes, ticks, polylines, legend) -----------------------------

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

// ---- the run ----------------------------------------------------------------------------------

struct TransitionRow {
  double t = 0.0;
  int automaton = 0;
  std::string from, event, to, kind;
};

int column(const std::vector<std::string>& cols, const std::string& name) {
  auto it = std::find(cols.begin(), cols.end(), name);
  return it == cols.end() ? -1 : static_cast<int>(it - cols.begin());
}

int run(const RunOptions& opts) {
  const FrontendOptions& front = opts.front;
  const bool json = opts.format == "json";
  if (!spec_readable(front, "run")) return kExitUsage;

  // 1. The program: compiled in-process, or read from a .ir.json.
  std::shared_ptr<const ir::Program> program;
  int warnings = 0;
  const bool is_ir =
      front.spec.size() > 8 && front.spec.substr(front.spec.size() - 8) == ".ir.json";
  if (is_ir) {
    try {
      program = std::make_shared<const ir::Program>(ir::read_ir_file(front.spec));
    } catch (const std::exception& e) {
      std::cerr << "mmca run: error: " << front.spec << ": " << e.what() << "\n";
      return kExitErrors;
    }
  } else {
    compiler::CompileResult result = compile_spec(front);
    const int code = diagnostics_exit_code(result.diagnostics);
    for (const auto& d : result.diagnostics) warnings += d.severity != dsl::Severity::Error;
    if (code != kExitOk || !result.program) {
      FrontendOptions shown = front;
      shown.format = json ? OutputFormat::Json : OutputFormat::Text;
      print_diagnostics(shown, "run", result.diagnostics, result.sources);
      return kExitErrors;
    }
    if (!json) print_diagnostics(front, "run", result.diagnostics, result.sources);
    program = std::make_shared<const ir::Program>(std::move(*result.program));
  }

  // 2. The interface.
  sim::register_sim(runtime::global_primitives(), runtime::global_interfaces());
  runtime::InterfaceOptions iface_options;
  if (opts.backend == "sim") {
    iface_options["odometry_delay"] = fmt(opts.odometry_delay_s, 9);
    iface_options["odometry_rate"] = fmt(opts.odometry_rate_hz, 9);
    iface_options["scenario"] = opts.scenario;
    if (opts.speed > 0.0) iface_options["speed"] = fmt(opts.speed, 9);
  }
  for (const auto& kv : opts.sim) {
    std::string k, v;
    if (!split_pair(kv, '=', k, v)) {
      std::cerr << "mmca run: error: --sim " << kv << ": expected KEY=VALUE\n";
      return kExitUsage;
    }
    iface_options[k] = v;
  }
  const std::string iface_name =
      program->interface.name.empty() ? std::string("Puma560_XR4000") : program->interface.name;
  std::unique_ptr<runtime::Interface> iface;
  try {
    iface = runtime::global_interfaces().create(iface_name, opts.backend, iface_options);
  } catch (const runtime::BindError& e) {
    std::cerr << "mmca run: error: " << e.what() << "\n";
    return kExitErrors;
  } catch (const std::invalid_argument& e) {
    std::cerr << "mmca run: error: " << e.what() << "\n";
    return kExitUsage;
  }
  auto* simulated = dynamic_cast<sim::SimInterface*>(iface.get());

  // 3. The engine.
  runtime::EngineOptions eo;
  eo.mode = opts.realtime ? runtime::ClockMode::RealTime : runtime::ClockMode::Simulated;
  runtime::Engine engine(*iface, eo);
  runtime::AutomatonOptions ao;
  ao.name = std::filesystem::path(front.spec).filename().string();
  ao.rate_hz = opts.rate_hz;
  ao.model_substeps = opts.substeps;
  ao.primitive_options["estimator"] = opts.estimator;
  ao.primitive_options["estimator_latency"] = fmt(opts.odometry_delay_s, 9);
  // The odometry's noise, when the simulated one has some, is known to the filter as its
  // latency is (both are properties of the sensor, measured once).
  if (auto it = iface_options.find("odometry_noise_xy"); it != iface_options.end()) {
    ao.primitive_options["kalman_odometry_xy"] = it->second;
  }
  if (auto it = iface_options.find("odometry_noise_th"); it != iface_options.end()) {
    ao.primitive_options["kalman_odometry_th"] = it->second;
  }
  for (const auto& kv : opts.init) {
    std::string k, v;
    double value = 0.0;
    if (!split_pair(kv, '=', k, v) || !parse_double(v, value)) {
      std::cerr << "mmca run: error: --init " << kv << ": expected VAR=NUMBER (SI units)\n";
      return kExitUsage;
    }
    ao.initial_values[k] = value;
  }
  struct Injection {
    double t;
    std::string event;
  };
  std::vector<Injection> injections;
  for (const auto& ev : opts.events) {
    std::string name, at;
    double t = 0.0;
    if (!split_pair(ev, '@', name, at) || !parse_double(at, t) || t < 0.0) {
      std::cerr << "mmca run: error: --event " << ev << ": expected EVENT@SECONDS\n";
      return kExitUsage;
    }
    injections.push_back({t, name});
  }
  std::sort(injections.begin(), injections.end(),
            [](const Injection& a, const Injection& b) { return a.t < b.t; });
  try {
    engine.add(program, ao, runtime::global_primitives());
  } catch (const runtime::BindError& e) {
    std::cerr << "mmca run: error: " << e.what() << "\n";
    return kExitErrors;
  }

  double duration = opts.duration_s;
  if (duration <= 0.0) {
    duration = simulated != nullptr && opts.scenario != "none"
                   ? simulated->config().script.end_s() + 0.5
                   : 120.0;
  }

  std::vector<runtime::TraceRecord> records;
  records.reserve(static_cast<std::size_t>(std::min(duration * 1100.0, 4e6)));
  std::vector<TransitionRow> transitions;
  engine.set_trace_sink([&](const runtime::TraceRecord& r) {
    if (r.kind == runtime::TraceKind::Cycle) {
      records.push_back(r);
      return;
    }
    if (r.kind == runtime::TraceKind::Transition || r.kind == runtime::TraceKind::End ||
        r.kind == runtime::TraceKind::Ignored) {
      const ir::Program& p = *engine.program(r.automaton, r.generation);
      TransitionRow row;
      row.t = static_cast<double>(r.t_ns) * 1e-9;
      row.automaton = r.automaton;
      row.from = r.node >= 0 ? p.node_name(r.node) : "";
      if (r.node >= 0 && r.event >= 0) {
        row.event = p.nodes[static_cast<std::size_t>(r.node)]
                        .events[static_cast<std::size_t>(r.event)]
                        .name;
      }
      row.to = r.kind == runtime::TraceKind::Ignored ? "" : p.node_name(r.target);
      row.kind = runtime::trace_kind_name(r.kind);
      if (!json) {
        if (row.kind == "ignored") {
          std::cout << "t=" << fmt(row.t) << " s  " << row.from << ": event " << row.event
                    << " has no transition (ignored)\n";
        } else {
          std::cout << "t=" << fmt(row.t) << " s  " << row.from << " -> " << row.to << "  ["
                    << row.event << "]\n";
        }
      }
      transitions.push_back(std::move(row));
    }
  });

  // 4. Run (in chunks when events are injected at given times).
  runtime::RunResult result;
  double elapsed = 0.0;
  for (const auto& inj : injections) {
    if (inj.t >= duration) break;
    result = engine.run_for(inj.t - elapsed);
    elapsed = inj.t;
    if (result.reason != runtime::StopReason::Duration) break;
    engine.inject_event(0, inj.event);
  }
  if (result.reason == runtime::StopReason::Duration) result = engine.run_for(duration - elapsed);

  // 5. Deviation of the end-effector from its position at the first cycle.
  const auto cols = engine.trace_columns();
  const int c_ee = column(cols, "ee_x");
  const int c_base = column(cols, "base_x");
  const int c_q = column(cols, "arm[0]");
  const int c_qd = column(cols, "desired.arm[0]");
  const int c_odom = column(cols, "odom_x");
  const int c_vel = column(cols, "base_vx");
  double peak = 0.0, sum2 = 0.0;
  std::array<double, 3> peak_axis{0, 0, 0};
  double peak_t = 0.0;
  std::vector<std::array<double, 3>> dev(records.size(), {0.0, 0.0, 0.0});
  if (c_ee >= 0 && !records.empty()) {
    const auto& first = records.front().values;
    for (std::size_t i = 0; i < records.size(); ++i) {
      double d2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double d = (records[i].values[static_cast<std::size_t>(c_ee + a)] -
                          first[static_cast<std::size_t>(c_ee + a)]) *
                         1e3;
        dev[i][static_cast<std::size_t>(a)] = d;
        peak_axis[static_cast<std::size_t>(a)] =
            std::max(peak_axis[static_cast<std::size_t>(a)], std::abs(d));
        d2 += d * d;
      }
      sum2 += d2;
      if (std::sqrt(d2) > peak) {
        peak = std::sqrt(d2);
        peak_t = static_cast<double>(records[i].t_ns) * 1e-9;
      }
    }
  }
  const double rms = records.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(records.size()));

  // 6. Trace CSV and plots.
  std::vector<std::string> written;
  auto value = [&](const runtime::TraceRecord& r, int c, int k) {
    return c < 0 ? std::numeric_limits<double>::quiet_NaN()
                 : r.values[static_cast<std::size_t>(c + k)];
  };
  try {
    if (!opts.trace.empty()) {
      std::ostringstream csv;
      csv << std::setprecision(9);
      csv << "t,node,q1,q2,q3,q4,q5,q6,base_x,base_y,base_th,ee_x,ee_y,ee_z,dev_x_mm,dev_y_mm,"
             "dev_z_mm,dev_mm,qd1,qd2,qd3,qd4,qd5,qd6,odom_x,odom_y,odom_th,base_vx,base_vy,"
             "base_wz,latency_us,exec_us\n";
      for (std::size_t i = 0; i < records.size(); ++i) {
        const auto& r = records[i];
        const ir::Program& p = *engine.program(r.automaton, r.generation);
        csv << static_cast<double>(r.t_ns) * 1e-9 << ","
            << (r.node >= 0 ? p.node_name(r.node) : std::string("End"));
        for (int k = 0; k < 6; ++k) csv << "," << value(r, c_q, k);
        for (int k = 0; k < 3; ++k) csv << "," << value(r, c_base, k);
        for (int k = 0; k < 3; ++k) csv << "," << value(r, c_ee, k);
        for (int k = 0; k < 3; ++k) csv << "," << dev[i][static_cast<std::size_t>(k)];
        csv << "," << std::hypot(dev[i][0], dev[i][1], dev[i][2]);
        for (int k = 0; k < 6; ++k) csv << "," << value(r, c_qd, k);
        for (int k = 0; k < 3; ++k) csv << "," << value(r, c_odom, k);
        for (int k = 0; k < 3; ++k) csv << "," << value(r, c_vel, k);
        csv << "," << r.latency_ns * 1e-3 << "," << r.exec_ns * 1e-3 << "\n";
      }
      write_file_atomically(opts.trace, csv.str());
      written.push_back(opts.trace);
    }
    if (!opts.plot.empty() && c_base >= 0 && c_ee >= 0) {
      std::filesystem::create_directories(opts.plot);
      std::vector<double> t;
      for (const auto& r : records) t.push_back(static_cast<double>(r.t_ns) * 1e-9);
      auto series = [&](const std::string& name, const std::string& color, auto f) {
        Series s{name, color, t, {}};
        for (std::size_t i = 0; i < records.size(); ++i) s.y.push_back(f(i));
        return s;
      };
      const auto& r0 = records.front().values;
      Panel base;
      if (opts.scenario == "rotate") {
        base.title = "(a) Base rotation (deg)";
        base.y_label = "rotation (deg)";
        base.series.push_back(series("theta", "#1f77b4", [&](std::size_t i) {
          return (records[i].values[static_cast<std::size_t>(c_base + 2)] -
                  r0[static_cast<std::size_t>(c_base + 2)]) *
                 180.0 / M_PI;
        }));
      } else {
        base.title = "(a) Base translation (mm)";
        base.y_label = "translation (mm)";
        for (int a = 0; a < 2; ++a) {
          base.series.push_back(
              series(a == 0 ? "x" : "y", a == 0 ? "#1f77b4" : "#d62728", [&](std::size_t i) {
                return (records[i].values[static_cast<std::size_t>(c_base + a)] -
                        r0[static_cast<std::size_t>(c_base + a)]) *
                       1e3;
              }));
        }
      }
      Panel ee;
      ee.title = "(b) End-effector position (mm), centred on its initial position";
      ee.y_label = "deviation (mm)";
      const char* colors[3] = {"#1f77b4", "#d62728", "#2ca02c"};
      const char* names[3] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a) {
        ee.series.push_back(series(names[a], colors[a], [&](std::size_t i) {
          return dev[i][static_cast<std::size_t>(a)];
        }));
      }
      std::ostringstream title;
      title << std::filesystem::path(front.spec).filename().string() << ": scenario "
            << opts.scenario << ", odometry " << fmt(opts.odometry_rate_hz, 0) << " Hz / "
            << fmt(opts.odometry_delay_s * 1e3, 0) << " ms, estimator " << opts.estimator
            << "; peak " << fmt(peak, 1) << " mm";
      const auto dir = std::filesystem::path(opts.plot);
      write_file_atomically((dir / "base.svg").string(), svg_figure(title.str(), {base}));
      write_file_atomically((dir / "ee.svg").string(), svg_figure(title.str(), {ee}));
      write_file_atomically((dir / "figure.svg").string(), svg_figure(title.str(), {base, ee}));
      for (const char* f : {"base.svg", "ee.svg", "figure.svg"})
        written.push_back((dir / f).string());
    } else if (!opts.plot.empty()) {
      std::cerr << "mmca run: warning: --plot needs an interface that reports the base pose and "
                   "the end-effector (backend sim); no plot written\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "mmca run: error: " << e.what() << "\n";
    return kExitUsage;
  }

  // 7. Summary.
  const runtime::CycleStats st = engine.stats(0);
  const auto fault = result.fault;
  const int code = fault ? kExitFault : kExitOk;
  if (json) {
    nlohmann::json j;
    j["command"] = "run";
    j["file"] = front.spec;
    j["interface"] = iface_name;
    j["backend"] = opts.backend;
    j["mode"] = opts.realtime ? "realtime" : "simulated";
    j["rate_hz"] = 1e6 / st.period_us;
    j["duration_s"] = duration;
    j["end_time_s"] = result.t_end_s;
    j["stop_reason"] = runtime::stop_reason_name(result.reason);
    j["final_node"] = engine.status(0).node_name;
    j["cycles"] = st.cycles;
    j["overruns"] = st.overruns;
    j["missed_deadlines"] = st.missed_deadlines;
    j["jitter_us"] = {
        {"p50", st.jitter_us.p50}, {"p99", st.jitter_us.p99}, {"max", st.jitter_us.max}};
    j["exec_us"] = {{"p50", st.exec_us.p50}, {"p99", st.exec_us.p99}, {"max", st.exec_us.max}};
    j["period_us"] = {{"nominal", st.period_us},
                      {"mean", st.period_mean_us},
                      {"min", st.period_min_us},
                      {"max", st.period_max_us}};
    nlohmann::json tr = nlohmann::json::array();
    for (const auto& row : transitions) {
      tr.push_back({{"t", row.t},
                    {"from", row.from},
                    {"event", row.event},
                    {"to", row.to},
                    {"kind", row.kind}});
    }
    j["transitions"] = tr;
    if (c_ee >= 0) {
      j["peak_deviation_mm"] = peak;
      j["peak_deviation_t_s"] = peak_t;
      j["rms_deviation_mm"] = rms;
      j["peak_deviation_axis_mm"] = {{"x", peak_axis[0]}, {"y", peak_axis[1]}, {"z", peak_axis[2]}};
    } else {
      j["peak_deviation_mm"] = nullptr;
      j["rms_deviation_mm"] = nullptr;
    }
    j["scenario"] = opts.scenario;
    j["estimator"] = opts.estimator;
    j["odometry"] = {{"rate_hz", opts.odometry_rate_hz}, {"delay_s", opts.odometry_delay_s}};
    j["fault"] = fault ? nlohmann::json{{"kind", runtime::fault_kind_name(fault->kind)},
                                        {"t", fault->t_s},
                                        {"message", fault->message}}
                       : nlohmann::json(nullptr);
    if (opts.realtime) {
      const auto rt = engine.realtime_report();
      j["realtime"] = {{"fifo", rt.fifo},
                       {"priority", rt.priority},
                       {"memory_locked", rt.memory_locked},
                       {"note", rt.note}};
    }
    j["warnings"] = warnings;
    j["written"] = written;
    j["trace_dropped"] = engine.trace_dropped();
    std::cout << j.dump(2) << "\n";
  } else {
    if (opts.realtime) {
      const auto rt = engine.realtime_report();
      if (!rt.note.empty()) std::cerr << "mmca run: note: " << rt.note << "\n";
    }
    std::cout << "stopped: " << runtime::stop_reason_name(result.reason)
              << " at t=" << fmt(result.t_end_s) << " s in " << engine.status(0).node_name << "\n";
    std::cout << "cycles " << st.cycles << " at " << fmt(1e6 / st.period_us, 1) << " Hz, overruns "
              << st.overruns << ", jitter p50/p99/max " << fmt(st.jitter_us.p50, 1) << "/"
              << fmt(st.jitter_us.p99, 1) << "/" << fmt(st.jitter_us.max, 1) << " us"
              << (opts.realtime ? "" : " (simulated time)") << ", cycle compute p50/p99 "
              << fmt(st.exec_us.p50, 1) << "/" << fmt(st.exec_us.p99, 1) << " us\n";
    if (c_ee >= 0) {
      std::cout << "end-effector deviation: peak " << fmt(peak, 2) << " mm (at t=" << fmt(peak_t, 2)
                << " s), RMS " << fmt(rms, 2) << " mm\n";
    }
    for (const auto& f : written) std::cout << "wrote " << f << "\n";
  }
  if (fault) {
    std::cerr << "mmca run: fault at t=" << fmt(fault->t_s) << " s ("
              << runtime::fault_kind_name(fault->kind) << "): " << fault->message
              << "; safe stop taken (arm held, base velocity zero)\n";
  }
  return code;
}

CommandAction setup(CLI::App& app) {
  auto opts = std::make_shared<RunOptions>();
  add_frontend_options(app, opts->front, false);
  app.add_option("--format", opts->format, "output: text (default) or json")
      ->check(CLI::IsMember({"text", "json"}))
      ->type_name("text|json");
  app.add_option("--backend", opts->backend, "interface backend (default sim)")->type_name("NAME");
  app.add_option("--rate", opts->rate_hz,
                 "control rate in Hz (default: the spec's fastest channel)")
      ->check(CLI::Range(0.001, 100000.0))
      ->type_name("HZ");
  app.add_option(
         "--duration", opts->duration_s,
         "engine time to run, s (default: the scenario plus 0.5 s, else 120 s or until End)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("S");
  app.add_option("--scenario", opts->scenario, "scripted base disturbance: none, translate, rotate")
      ->check(CLI::IsMember({"none", "translate", "rotate"}));
  app.add_option(
         "--speed", opts->speed,
         "base speed of the scenario: m/s for translate (default 0.2), rad/s for rotate (0.4)")
      ->check(CLI::PositiveNumber)
      ->type_name("V");
  app.add_option("--odometry-delay", opts->odometry_delay_s, "odometry latency, s (default 0.1)")
      ->check(CLI::Range(0.0, 60.0))
      ->type_name("S");
  app.add_option("--odometry-rate", opts->odometry_rate_hz, "odometry rate, Hz (default 10)")
      ->check(CLI::Range(0.01, 100000.0))
      ->type_name("HZ");
  app.add_option("--estimator", opts->estimator,
                 "base pose estimator of Stay: none, predict, kalman")
      ->check(CLI::IsMember({"none", "predict", "kalman"}));
  app.add_option("--trace", opts->trace, "write a CSV row per cycle")->type_name("FILE");
  app.add_option("--plot", opts->plot, "write SVG plots (base.svg, ee.svg, figure.svg) into DIR")
      ->type_name("DIR");
  app.add_flag("--realtime", opts->realtime,
               "run against the wall clock (absolute-deadline sleeps, SCHED_FIFO when permitted)");
  app.add_option("--init", opts->init, "initial value of a model variable, SI (repeatable)")
      ->type_name("VAR=VALUE");
  app.add_option("--event", opts->events, "inject a sensor-driven event at a time (repeatable)")
      ->type_name("EVENT@S");
  app.add_option("--sim", opts->sim,
                 "an interface option of the backend (repeatable; see docs/runtime.md)")
      ->type_name("KEY=VALUE");
  app.add_option("--substeps", opts->substeps,
                 "RK4 steps per cycle of model primitives (default 4)")
      ->check(CLI::Range(1, 1000));
  app.footer(
      "Exit status: 0 the run ended (End or duration), 1 errors in the spec or binding, 2 usage "
      "or I/O error, 3 a runtime fault (safe stop taken).");
  return [opts] { return run(*opts); };
}

const bool registered = register_command(
    {"run", "Run a spec on the runtime engine against the simulated (or a real) interface", setup});

}  // namespace
}  // namespace mmca::tools
