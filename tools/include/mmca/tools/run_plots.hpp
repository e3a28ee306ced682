// The figures of `mmca run --plot DIR` on an interface that reports the base pose and the
// end-effector: base motion and end-effector deviation (the seed paper's Figures 6 and 7).
#pragma once

#include <string>
#include <vector>

#include "mmca/runtime/trace_table.hpp"
#include "mmca/sim/run_setup.hpp"

namespace mmca::tools {

/// True when the trace has the columns the figures need (base_x.., ee_x..).
bool run_plots_available(const runtime::TraceTable& trace);

/// Writes base.svg, ee.svg and figure.svg into `dir` (created if needed); returns their paths.
/// Throws std::runtime_error naming the file on a write error.
std::vector<std::string> write_run_plots(const std::string& dir, const runtime::TraceTable& trace,
                                         const sim::Deviation& deviation, const std::string& title,
                                         bool rotation);

}  // namespace mmca::tools
