// Robot sweeps: `mmca sweep SPEC --axis run.speed=0.05:0.4:8 --axis run.estimator=none,kalman`.
// Each point is one closed-loop run of `mmca run` on the simulated Puma560/XR4000
// (runtime::Session with sim::RunScenario), and records the end-effector's peak and RMS
// deviation (sim::end_effector_deviation): the seed paper's Figures 6-7 over a grid. The runs
// share simulation::parallel_for's thread pool; the output does not depend on --jobs.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/ir/ir.hpp"

namespace mmca::tools {

/// One axis of a robot sweep: run.speed (m/s, or rad/s with the rotate scenario),
/// run.odometry_delay (s), run.odometry_rate (Hz) as lo:hi:n; run.estimator (none, predict,
/// kalman) and run.scenario (translate, rotate) as comma-separated levels.
struct RobotAxis {
  std::string name;                 // "run.speed"
  std::vector<double> values;       // numeric axes
  std::vector<std::string> levels;  // categorical axes
  std::string unit;                 // numeric axes: "m/s" (set "rad/s" for run.speed when rotating)
  bool categorical() const { return !levels.empty(); }
  std::size_t size() const { return categorical() ? levels.size() : values.size(); }
};

/// Whether an --axis text names a robot axis ("run." prefix).
bool is_robot_axis(const std::string& text);
/// Parses and checks one robot axis. Throws std::invalid_argument with the reason.
RobotAxis parse_robot_axis(const std::string& text);

struct RobotSweepOptions {
  std::string spec;                    // for the automaton's name
  std::string scenario = "translate";  // unless an axis sweeps it
  double duration_s = 0.0;             // 0: the scripted motion plus 0.5 s
  int jobs = 1;
  std::function<void(std::size_t, std::size_t)> progress;
  /// As simulation::SweepOptions::stop: once true no further run starts; the records of the
  /// runs not done are null.
  std::function<bool()> stop;
};

/// Runs the grid (the product of the axes, the last fastest), the points with index ≡ rank
/// (mod ranks); returns their records in index order: index, point, stop_reason, end_time_s,
/// final_node, peak_deviation_mm, peak_deviation_t_s, rms_deviation_mm. Throws
/// std::invalid_argument when the program does not bind to the simulated robot.
nlohmann::json run_robot_sweep(std::shared_ptr<const ir::Program> program,
                               const std::vector<RobotAxis>& axes, const RobotSweepOptions& options,
                               int rank = 0, int ranks = 1);

/// runs, worst (the run with the largest peak deviation), and per level of every categorical
/// axis the worst peak.
nlohmann::json robot_summary(const std::vector<RobotAxis>& axes, const nlohmann::json& runs);

/// The map: one heat-map panel (peak deviation over the first two numeric axes) per combination
/// of the other axes' values, each with its own colour range (the estimators' deviations are
/// 1-2 % of the uncompensated ones) and the range in its title; the worst run marked.
std::string robot_map_svg(const std::string& title, const std::vector<RobotAxis>& axes,
                          const nlohmann::json& runs);

}  // namespace mmca::tools
