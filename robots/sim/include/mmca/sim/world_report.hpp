// What a run in the door world reports besides the engine's trace: the trace CSV's world columns
// (door angle, gripper, handle force, each base behavior's suggestion and the arbitrated twist).
#pragma once

#include <vector>

#include "mmca/runtime/trace_table.hpp"

namespace mmca::sim {

/// door_angle (rad), gripper (closure), handle_force (N), the behaviors' suggested twists
/// <behavior>_vx/_vy/_wz (base frame) and the arbitrated twist cmd_vx/cmd_vy/cmd_wz; empty when
/// the trace has no world probe columns.
std::vector<runtime::CsvColumn> world_csv_columns(const runtime::TraceTable& trace);

}  // namespace mmca::sim
