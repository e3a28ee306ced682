// The figures of `mmca run --plot DIR` on an interface that reports the base pose and the
// end-effector: base motion and end-effector deviation (the seed paper's Figures 6 and 7).
#pragma once

#include <string>
#include <vector>

#include "mmca/plot/plot.hpp"
#include "mmca/runtime/session.hpp"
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

/// Writes nodes.svg (a Gantt bar of the active node from the run's transitions) and, when the
/// program has model variables, model.svg (each "model.NAME" column over time) into `dir`;
/// any interface. Returns their paths; throws std::runtime_error on a write error.
std::vector<std::string> write_timeline_plots(const std::string& dir,
                                              const runtime::TraceTable& trace,
                                              const ir::Program& program,
                                              const std::vector<runtime::TransitionRow>& rows,
                                              const std::string& title);

/// The node intervals of a run: the initial node from the first record's time, each
/// transition (and End) closing one; the last open one ends at the last record.
std::vector<plot::Span> node_spans(const runtime::TraceTable& trace, const ir::Program& program,
                                   const std::vector<runtime::TransitionRow>& rows);

}  // namespace mmca::tools
