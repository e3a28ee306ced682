// The reachability result as JSON (the schema of `mmca reach --format json`, docs/analysis.md)
// and as SVG pictures of 2-D projections of the flowpipe.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/analysis/reach/reach.hpp"

namespace mmca::analysis::reach {

/// With r.segments kept (analyze(..., true)) the document has `projections`
/// (projections_json).
nlohmann::json to_json(const ReachResult& r, const ir::Program& program,
                       const ReachSettings& settings);
/// The "nodes" member of to_json: per node name {"bounds": {var: [lo, hi], ..., "t": [lo, hi]}
/// ({} when not reached), "segments", "jumps"}.
nlohmann::json nodes_json(const ReachResult& r, const ir::Program& program);

/// The flowpipe's 2-D projections on plot_pairs(program): [{"x", "y", "x_unit", "y_unit",
/// "polygons": [{"node", "points": [[x, y], ...]}]}], each polygon the convex hull of the
/// projected zonotopes of a run of consecutive segments of one node (at most 1200 polygons per
/// pair): an over-approximation of the reach set's projection, never an under-approximation.
nlohmann::json projections_json(const ReachResult& r, const ir::Program& program);

/// An SVG of the projection of every segment on (variable i, variable j) (indices into
/// Program::variables, or n for the global time), the violating region of SAFE property
/// `safe_index` (if >= 0) shaded, and its counterexample's trajectory if any.
std::string render_svg(const ReachResult& r, const ir::Program& program, int i, int j,
                       int safe_index);

/// The pairs of variables worth a picture: for each SAFE property the first two variables it
/// mentions (with time when it mentions one), else the first two variables.
std::vector<std::pair<int, int>> plot_pairs(const ir::Program& program);

}  // namespace mmca::analysis::reach
