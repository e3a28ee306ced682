// What `mmca run` (and anything else that runs a spec on the simulated Puma560_XR4000) needs
// beside the engine: the interface and Stay options of a scripted run, its default duration,
// the end-effector deviation statistics of the seed paper's Figures 6-7, the trace's CSV
// columns for this interface, and the world a run takes place in.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mmca/runtime/automaton.hpp"
#include "mmca/runtime/interface.hpp"
#include "mmca/runtime/session.hpp"
#include "mmca/runtime/trace_table.hpp"
#include "mmca/sim/door_primitives.hpp"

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

/// A world set-up refused: what() is the message; kind() says whether the content is bad
/// (Input: exit status 1) or the request or a file cannot be used (Usage: exit status 2).
class RunSetupError : public std::runtime_error {
 public:
  enum class Kind : std::uint8_t { Input, Usage };
  RunSetupError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// Where a run takes place: the world file (`world`: FILE, "none", or "" for world.json beside
/// `spec`; only on backend sim) and the base arbiter's file (`behaviors`, "" for the world's own).
struct RunWorld {
  std::string backend = "sim";
  std::string spec;
  std::string world;
  std::string behaviors;
};

/// Loads and checks the world and the behaviors file of `w`, sets them as the interface options
/// "world" and "behaviors", and returns the registries of a run in that world (the door world,
/// the behavior-based base, Stay and the C++ door primitives; make_world_registries), or null
/// when there is no world. Throws RunSetupError: a malformed world or behaviors file (Input), a
/// world file that is not there, an unreadable behaviors file, or --behaviors without a world
/// (Usage).
std::unique_ptr<WorldRegistries> configure_world(const RunWorld& w,
                                                 runtime::InterfaceOptions& options);

}  // namespace mmca::sim
