// The top view of a run in the door world (`mmca run --plot DIR` with a world): walls and
// obstacles, the door leaf and the base footprint with the arm's projection at intervals, the
// handle's path; and the door angle, handle force and gripper over time. Kept in one file so
// that the plotting module can take it over.
#pragma once

#include <string>
#include <vector>

#include "mmca/runtime/trace_table.hpp"
#include "mmca/sim/world.hpp"

namespace mmca::tools {

/// Writes top.svg and door.svg into `dir`; returns their paths. Throws on a write error.
std::vector<std::string> write_door_plots(const std::string& dir, const runtime::TraceTable& trace,
                                          const sim::World& world, double base_radius_m,
                                          const std::string& title);

}  // namespace mmca::tools
