// The validated option layer of every command: a number option is finite and in its documented
// range (ir::Bounds), a path option is not empty. CLI11 reports a refusal as
// "--duration: 1e+10 is outside (0, 1e+06] s" and the driver exits 2.
//
//   app.add_option("--duration", o.duration_s, "...")->check(in_range({0, 1e6, "s", true}));
#pragma once

#include <CLI/CLI.hpp>

#include "mmca/ir/bounds.hpp"

namespace mmca::tools {

/// Finite and inside `b` (the range is shown in the help as the option's type).
CLI::Validator in_range(ir::Bounds b);
/// A path that is not the empty string.
CLI::Validator non_empty_path();

/// The integrators' --rtol and --atol (simulate, sweep), in their ranges.
void add_tolerance_options(CLI::App& app, double& rtol, double& atol);

}  // namespace mmca::tools
