// What `mmca run` (and anything else that runs a spec on the simulated Puma560_XR4000) needs
// beside the engine: the interface and Stay options of a scripted run, its default duration,
// the end-effector deviation statistics of the seed paper's Figures 6-7, and the trace's CSV
// columns for this interface.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mmca/runtime/automaton.hpp"
#include "mmca/runtime/interface.hpp"
#include "mmca/runtime/session.hpp"
#include "mmca/runtime/trace_table.hpp"

namespace mmca::sim {

/// The scripted-experiment settings of a run (options of `mmca run`).
struct RunScenario {
  std::string scenario = "none";  // none, translate, rotate (base_script.hpp)
  double speed = 0.0;             // m/s (translate) or rad/s (rotate); 0: the script's default
  double odometry_delay_s = 0.1;
  double odometry_rate_hz = 10.0;
  std::string estimator = "none";   // Stay's base-pose estimator: none, predict, kalman
  std::string compensation = "ik";  // Stay's and the door primitives': ik, null_space
};

/// Interface options of backend `sim` for the scenario (merged under `extra`, the user's
/// `--sim KEY=VALUE` options, which win).
runtime::InterfaceOptions interface_options(const RunScenario& s,
                                            const runtime::InterfaceOptions& extra);

/// Stay's options: the compensation (ik or null_space, also the door primitives'), the estimator,
/// its latency (the odometry delay) and, when the simulated odometry is noisy, the noise the Kalman
/// filter is told (both properties of the sensor).
void add_estimator_options(runtime::AutomatonOptions& automaton, const RunScenario& s,
                           const runtime::InterfaceOptions& iface_options);

/// The duration of a run when none is given: the scripted motion plus 0.5 s on the simulated
/// interface with a scenario, else 120 s (or until End).
double default_duration_s(runtime::Interface& iface, const RunScenario& s);

/// End-effector deviation from its position at the first cycle (mm), from the probe columns
/// ee_x/ee_y/ee_z; `available` is false when the interface does not report them.
struct Deviation {
  bool available = false;
  double peak_mm = 0.0;
  double peak_t_s = 0.0;
  double rms_mm = 0.0;
  std::array<double, 3> peak_axis_mm{0.0, 0.0, 0.0};
  std::vector<std::array<double, 3>> per_cycle_mm;  // x, y, z per cycle record
};
Deviation end_effector_deviation(const runtime::TraceTable& trace);

/// The trace CSV columns of a run on this interface: q1..q6, base pose, end-effector, its
/// deviation, the desired joints, odometry, base twist, wake-up latency and cycle compute time.
std::vector<runtime::CsvColumn> trace_csv_columns(const runtime::TraceTable& trace,
                                                  const Deviation& deviation);

}  // namespace mmca::sim
