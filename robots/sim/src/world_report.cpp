#include "mmca/sim/world_report.hpp"

#include <string>

namespace mmca::sim {

std::vector<runtime::CsvColumn> world_csv_columns(const runtime::TraceTable& trace) {
  std::vector<runtime::CsvColumn> cols;
  if (trace.column("door_angle") < 0) return cols;
  runtime::add_channel_columns(cols, trace, "door_angle",
                               {"door_angle", "gripper", "handle_force"});
  for (const char* b : {"automaton", "avoid_obstacles", "move_to_goal", "teleop"}) {
    const std::string n(b);
    runtime::add_channel_columns(cols, trace, n + ".vx", {n + "_vx", n + "_vy", n + "_wz"});
  }
  runtime::add_channel_columns(cols, trace, "base_cmd[0]", {"cmd_vx", "cmd_vy", "cmd_wz"});
  return cols;
}

}  // namespace mmca::sim
