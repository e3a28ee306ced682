// The door sample on the simulated robot, for the door tests: compiles
// examples/door_opening/door.mmca in-process, builds the sim with a world and the C++ door
// primitives, runs the engine in simulated time and collects what the tests check.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "mmca/runtime/engine.hpp"
#include "mmca/sim/sim_interface.hpp"

namespace mmca::sim::test {

struct DoorRun {
  runtime::RunResult result;
  std::vector<std::string> path;  // nodes entered, in order, then "End"
  std::vector<double> times;      // of each transition (path[i + 1])
  double door_angle_deg = 0.0;
  WorldStats stats;
  int grip_losses = 0;
  double max_radial_force = 0.0;
  double base_travel_m = 0.0;
  std::string final_node;
  std::string last_event;  // the last event the automaton reported
  /// Follow_Arc's exposed model state after each of its cycles: (t_node, phi), read from the
  /// automaton's model variables by a recording wrapper around the primitive.
  std::vector<std::array<double, 2>> pull_phi;
  double pull_speed = 0.0;  // the Pull node's Speed, Min_Speed and Grace (SI)
  double pull_min_speed = 0.0;
  double pull_grace = 0.0;
  /// Visual_Servo's exposed model state after each of its cycles, every Approach entry in turn:
  /// (t_node, ex, ey, ez, e0), recorded the same way (ex, ey, ez: the error's magnitudes).
  std::vector<std::array<double, 5>> approach;
  double servo_min_approach = 0.0;  // the Approach node's Min_Approach, Grace, Tolerance (SI)
  double servo_grace = 0.0;
  double servo_tolerance = 0.0;
};

/// The source tree (MMCA_SOURCE_DIR).
std::string source_dir();
/// A world loaded from examples/door_opening/world.json, then edited by the caller.
World default_world();
/// Runs `spec_text` (default: door.mmca as shipped) on `world` for at most `duration_s`.
DoorRun run_door(const World& world, const runtime::InterfaceOptions& sim_options = {},
                 double duration_s = 40.0, const std::string& spec_file = "",
                 const runtime::AutomatonOptions& automaton = {});

}  // namespace mmca::sim::test
