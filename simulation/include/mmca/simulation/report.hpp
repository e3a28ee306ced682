// Output forms of a simulation: the JSON document of `mmca simulate` (docs/simulation.md), the
// trace CSV, and compiling a spec with parameter settings.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/compiler/compiler.hpp"
#include "mmca/simulation/simulator.hpp"

namespace mmca::simulation {

/// {"result", "message", "t_end", "events", "final", "stats", "zeno_cycle", "violation", "safe"}.
/// `safe_labels` name the monitors (one per Options::monitors; empty label: "SAFE #k").
nlohmann::json to_json(const ir::Program& program, const Result& result,
                       const std::vector<std::string>& safe_labels = {});

/// One row per trace point: t,node,<variables...>. Numbers with 12 significant digits.
std::string trace_csv(const ir::Program& program, const Result& result);

/// The SAFE properties of the spec as monitors, with their labels.
std::pair<std::vector<ir::Expr>, std::vector<std::string>> safe_monitors(const ir::Program& p);

/// Compiles `path` with `params` (Node.Param = SI value) applied: a first compile gives the IR to
/// check each setting against (check_param), a second lowers with the values. Throws
/// std::invalid_argument for a bad setting; a spec with errors comes back with its diagnostics
/// (program unset).
compiler::CompileResult compile_with_params(
    const std::string& path, compiler::Options options,
    const std::vector<std::pair<std::string, double>>& params);

}  // namespace mmca::simulation
