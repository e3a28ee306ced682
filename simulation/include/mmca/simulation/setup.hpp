// Setting up a simulation from the command line's words: `VAR=V` initial values and
// `Node.Param=V` parameter values, checked against the program (names, kinds, declared ranges),
// and the spec compiled with those parameters.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "mmca/compiler/compiler.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::simulation {

/// The whole of `s` as a finite number. Throws std::invalid_argument "WHAT: 'S' is not a finite
/// number".
double parse_number(const std::string& s, const std::string& what);

/// The cycle period a `--rate HZ` option asks for: a negative rate (the option's default) the
/// runtime's (runtime_period_s: the fastest channel, else the default 100 Hz), 0 continuous time,
/// else 1 / rate in whole nanoseconds. Throws std::invalid_argument outside [0.001, 100000] Hz.
double cycle_for_rate(const ir::Program& program, double rate_hz);

/// "NAME=VALUE" with VALUE a finite number (SI). Throws std::invalid_argument with the reason.
std::pair<std::string, double> parse_assignment(const std::string& text);

/// Sets x[VAR] = V for each setting. Throws std::invalid_argument for an unknown variable
/// (with the known names).
void apply_inits(const ir::Program& program, std::vector<double>& x,
                 const std::vector<std::pair<std::string, double>>& settings);

/// Checks "Node.Param" = value: the node exists, the parameter is a quantity, INT or BOOL of its
/// type, the value is inside the declared range. Throws std::invalid_argument with the reason.
compiler::ParamOverride check_param(const ir::Program& program, const std::string& node_param,
                                    double value);

/// The current SI value of Node.Param in the program (after check_param succeeded).
double param_value(const ir::Program& program, const std::string& node, const std::string& param);

}  // namespace mmca::simulation
