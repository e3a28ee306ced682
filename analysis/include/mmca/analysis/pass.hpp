// The pass interface: a pass reads the IR and yields findings, and verdicts on the VERIFY
// properties it can decide.
//
//   class MyPass : public Pass { ... PassResult run(const AnalysisContext&) const override; };
//
// default_passes() lists every pass that exists, in the order `mmca verify` runs them; a new
// analysis adds itself there. Passes are stateless: everything they compute goes in PassResult.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/analysis/finding.hpp"
#include "mmca/analysis/model.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::analysis {

struct AnalysisOptions {
  /// Sample rate of the runtime for sample_skip (Hz); unset: Interface::max_rate_hz().
  std::optional<double> rate_hz;
  ModelOptions model;
  /// Interval branch-and-prune budget per nonlinear question (boxes examined).
  int max_boxes = 4000;
  /// Ipopt starts per nonlinear question (0 disables the witness search).
  int ipopt_starts = 4;
  /// Zeno: simple cycles examined per strongly connected component.
  int max_cycles = 64;
};

/// Everything a pass reads: the program and its analysis model (built once, shared).
struct AnalysisContext {
  const ir::Program& program;
  const ProgramModel& model;
  const AnalysisOptions& options;
};

enum class PropertyKind : std::uint8_t { Safe, Reach, Sweep };
const char* property_kind_name(PropertyKind kind);  // "SAFE", "REACH", "SWEEP"

enum class PropertyStatus : std::uint8_t { Passed, Failed, NotChecked };
const char* property_status_name(PropertyStatus status);  // "passed", "failed", "not_checked"

/// One pass's verdict on one VERIFY property (index into Verify::safe/reach/sweeps).
struct PropertyVerdict {
  PropertyKind kind = PropertyKind::Safe;
  int index = 0;
  PropertyStatus status = PropertyStatus::NotChecked;
  std::string reason;                 // how it was decided, or why not
  std::vector<WitnessValue> witness;  // a counterexample state for a failed SAFE
  std::string node;                   // ... and its node
};

struct PassResult {
  std::string pass;
  std::vector<Finding> findings;
  std::vector<PropertyVerdict> properties;
  /// Pass-specific details for JSON output (the discrete pass: reachability table).
  nlohmann::json details;
  /// Pass-specific lines for text output (printed after the findings).
  std::vector<std::string> summary;
};

class Pass {
 public:
  virtual ~Pass() = default;
  virtual std::string_view name() const = 0;
  virtual std::string_view description() const = 0;
  virtual PassResult run(const AnalysisContext& context) const = 0;
};

/// Every pass that exists, in run order: discrete, guards, reach.
std::vector<std::unique_ptr<Pass>> default_passes();

}  // namespace mmca::analysis
