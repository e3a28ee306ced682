#include "mmca/sim/run_setup.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <system_error>

#include "mmca/sim/base_behaviors.hpp"
#include "mmca/sim/sim_interface.hpp"
#include "mmca/sim/world.hpp"

namespace mmca::sim {
namespace {

std::string exact(double v) {
  std::ostringstream o;
  o << std::setprecision(17) << v;
  return o.str();
}

}  // namespace

runtime::InterfaceOptions interface_options(const RunScenario& s,
                                            const runtime::InterfaceOptions& extra) {
  runtime::InterfaceOptions o;
  o["odometry_delay"] = exact(s.odometry_delay_s);
  o["odometry_rate"] = exact(s.odometry_rate_hz);
  o["scenario"] = s.scenario;
  if (s.speed > 0.0) o["speed"] = exact(s.speed);
  for (const auto& [k, v] : extra) o[k] = v;
  return o;
}

void add_estimator_options(runtime::AutomatonOptions& automaton, const RunScenario& s,
                           const runtime::InterfaceOptions& iface_options) {
  automaton.primitive_options["estimator"] = s.estimator;
  automaton.primitive_options["compensation"] = s.compensation;
  automaton.primitive_options["estimator_latency"] = exact(s.odometry_delay_s);
  if (auto it = iface_options.find("odometry_noise_xy"); it != iface_options.end())
    automaton.primitive_options["kalman_odometry_xy"] = it->second;
  if (auto it = iface_options.find("odometry_noise_th"); it != iface_options.end())
    automaton.primitive_options["kalman_odometry_th"] = it->second;
}

double default_duration_s(runtime::Interface& iface, const RunScenario& s) {
  const auto* simulated = dynamic_cast<const SimInterface*>(&iface);
  if (simulated != nullptr && s.scenario != "none") return simulated->config().script.end_s() + 0.5;
  return 120.0;
}

Deviation end_effector_deviation(const runtime::TraceTable& trace) {
  Deviation d;
  const int c_ee = trace.column("ee_x");
  d.per_cycle_mm.assign(trace.size(), {0.0, 0.0, 0.0});
  if (c_ee < 0 || trace.empty()) return d;
  d.available = true;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < trace.size(); ++i) {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double v = (trace.value(i, c_ee, a) - trace.value(0, c_ee, a)) * 1e3;
      const auto k = static_cast<std::size_t>(a);
      d.per_cycle_mm[i][k] = v;
      d.peak_axis_mm[k] = std::max(d.peak_axis_mm[k], std::abs(v));
      d2 += v * v;
    }
    sum2 += d2;
    if (std::sqrt(d2) > d.peak_mm) {
      d.peak_mm = std::sqrt(d2);
      d.peak_t_s = trace.time_s(i);
    }
  }
  d.rms_mm = std::sqrt(sum2 / static_cast<double>(trace.size()));
  return d;
}

std::vector<runtime::CsvColumn> trace_csv_columns(const runtime::TraceTable& trace,
                                                  const Deviation& deviation) {
  std::vector<runtime::CsvColumn> cols;
  runtime::add_channel_columns(cols, trace, "arm[0]", {"q1", "q2", "q3", "q4", "q5", "q6"});
  runtime::add_channel_columns(cols, trace, "base_x", {"base_x", "base_y", "base_th"});
  runtime::add_channel_columns(cols, trace, "ee_x", {"ee_x", "ee_y", "ee_z"});
  const auto* dev = &deviation.per_cycle_mm;
  for (std::size_t a = 0; a < 3; ++a) {
    const char* names[3] = {"dev_x_mm", "dev_y_mm", "dev_z_mm"};
    cols.push_back({names[a], [dev, a](std::size_t i) { return (*dev)[i][a]; }});
  }
  cols.push_back({"dev_mm", [dev](std::size_t i) {
                    return std::hypot((*dev)[i][0], (*dev)[i][1], (*dev)[i][2]);
                  }});
  runtime::add_channel_columns(cols, trace, "desired.arm[0]",
                               {"qd1", "qd2", "qd3", "qd4", "qd5", "qd6"});
  runtime::add_channel_columns(cols, trace, "odom_x", {"odom_x", "odom_y", "odom_th"});
  runtime::add_channel_columns(cols, trace, "base_vx", {"base_vx", "base_vy", "base_wz"});
  const auto* t = &trace;
  cols.push_back({"latency_us", [t](std::size_t i) { return t->record(i).latency_ns * 1e-3; }});
  cols.push_back({"exec_us", [t](std::size_t i) { return t->record(i).exec_ns * 1e-3; }});
  return cols;
}

std::unique_ptr<WorldRegistries> configure_world(const RunWorld& w,
                                                 runtime::InterfaceOptions& options) {
  using Kind = RunSetupError::Kind;
  const std::string world_path = w.backend == "sim" ? world_path_for(w.spec, w.world) : "";
  std::unique_ptr<WorldRegistries> registries;
  if (!world_path.empty()) {
    try {
      (void)load_world(world_path);
    } catch (const std::invalid_argument& e) {
      std::error_code ec;  // a file that is there but wrong is bad input; a missing one is I/O
      throw RunSetupError(
          std::filesystem::is_regular_file(world_path, ec) ? Kind::Input : Kind::Usage, e.what());
    }
    options["world"] = world_path;
    registries = make_world_registries();
  }
  if (w.behaviors.empty()) return registries;
  if (world_path.empty())
    throw RunSetupError(Kind::Usage,
                        "--behaviors needs a world (--world FILE, or world.json beside the spec)");
  try {
    (void)load_behaviors_file(w.behaviors);
  } catch (const std::invalid_argument& e) {
    throw RunSetupError(Kind::Input, e.what());
  } catch (const std::runtime_error& e) {
    throw RunSetupError(Kind::Usage, e.what());
  }
  options["behaviors"] = w.behaviors;
  return registries;
}

}  // namespace mmca::sim
